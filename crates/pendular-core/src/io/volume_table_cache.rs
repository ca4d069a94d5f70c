//! Disk cache of constant-volume bridge tables ([`VolumeTable`]), as
//! [`super::table_cache`] does for the suction tables: a versioned little-endian file named
//! after a 64-bit FNV-1a hash of the format version, the solver's tolerances and the
//! requested [`VolumeTableSpec`], written to a temporary name and renamed, CRC-32C last.
//! A file failing any check is not trusted: the table is rebuilt and the file replaced.
//!
//! Layout: magic `PNDLVTB\0`, format version (u32), the requested spec then the built one
//! (theta, ratio lo/hi, volume lo/hi as f64; nodes as 3 u64; target error f64; check
//! points u64; seed u64), the error report (force, suction, rupture distance as f64,
//! points u64), the three arrays (u64 length + f64 values), CRC-32C (u32).

use crate::capillary::volume_table::{VolumeErrorReport, VolumeTable, VolumeTableSpec};
use crate::InvalidInput;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"PNDLVTB\0";
/// Bumped whenever the file layout or the meaning of the stored values changes.
pub const FORMAT_VERSION: u32 = 1;

fn spec_bytes(spec: &VolumeTableSpec) -> Vec<u8> {
    let mut b = Vec::new();
    for v in [
        spec.theta,
        spec.ratio.0,
        spec.ratio.1,
        spec.volume_star.0,
        spec.volume_star.1,
    ] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for v in [spec.nodes.0, spec.nodes.1, spec.nodes.2] {
        b.extend_from_slice(&(v as u64).to_le_bytes());
    }
    b.extend_from_slice(&spec.target_error.to_le_bytes());
    b.extend_from_slice(&(spec.check_points as u64).to_le_bytes());
    b.extend_from_slice(&spec.seed.to_le_bytes());
    b
}

/// The file a spec is cached in, under `dir`.
pub fn cache_path(dir: &Path, spec: &VolumeTableSpec) -> PathBuf {
    let key = super::table_cache::solver_key(FORMAT_VERSION, &spec_bytes(spec));
    dir.join(format!("volume-table-v{FORMAT_VERSION}-{key}.bin"))
}

/// Write `table` (built from `requested`) to `path` atomically.
pub fn save(
    path: &Path,
    requested: &VolumeTableSpec,
    table: &VolumeTable,
) -> Result<(), InvalidInput> {
    let mut b = MAGIC.to_vec();
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend(spec_bytes(requested));
    b.extend(spec_bytes(&table.spec));
    let e = &table.max_relative_error;
    for v in [e.force, e.suction, e.rupture_distance] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&(e.points as u64).to_le_bytes());
    let (rupture, force, suction) = table.arrays();
    for a in [rupture, force, suction] {
        super::table_cache::put_f64s(&mut b, a);
    }
    let crc = super::crc32c(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| {
            InvalidInput::new(
                "cache_dir",
                format!("cannot create {}: {e}", parent.display()),
            )
        })?;
    }
    super::write_atomic(path, &b).map_err(|e| {
        InvalidInput::new(
            "cache_dir",
            format!("cannot write the volume table cache: {e}"),
        )
    })
}

/// Read a cached table; `None` when the file is absent, unreadable, of another version,
/// built from a different requested spec, or corrupt (the caller rebuilds it).
pub fn load(path: &Path, requested: &VolumeTableSpec) -> Option<VolumeTable> {
    let buf = std::fs::read(path).ok()?;
    if buf.len() < 4 {
        return None;
    }
    let (content, crc) = buf.split_at(buf.len() - 4);
    if super::crc32c(content).to_le_bytes() != crc {
        return None;
    }
    let mut at = 0usize;
    let mut take = |n: usize| -> Option<&[u8]> {
        let s = content.get(at..at.checked_add(n)?)?;
        at += n;
        Some(s)
    };
    if take(8)? != MAGIC || u32::from_le_bytes(take(4)?.try_into().ok()?) != FORMAT_VERSION {
        return None;
    }
    let n = spec_bytes(requested).len();
    if take(n)? != spec_bytes(requested).as_slice() {
        return None;
    }
    let built = take(n)?.to_vec();
    let f = |b: &[u8], k: usize| f64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap());
    let u = |b: &[u8], k: usize| u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap());
    let spec = VolumeTableSpec {
        theta: f(&built, 0),
        ratio: (f(&built, 1), f(&built, 2)),
        volume_star: (f(&built, 3), f(&built, 4)),
        nodes: (
            u(&built, 5) as usize,
            u(&built, 6) as usize,
            u(&built, 7) as usize,
        ),
        target_error: f(&built, 8),
        check_points: u(&built, 9) as usize,
        seed: u(&built, 10),
    };
    let e = take(32)?.to_vec();
    let errors = VolumeErrorReport {
        force: f(&e, 0),
        suction: f(&e, 1),
        rupture_distance: f(&e, 2),
        points: u(&e, 3) as usize,
    };
    let mut arrays = Vec::with_capacity(3);
    for _ in 0..3 {
        let len = u64::from_le_bytes(take(8)?.try_into().ok()?) as usize;
        let raw = take(len.checked_mul(8)?)?;
        arrays.push(
            raw.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect::<Vec<f64>>(),
        );
    }
    if at != content.len() {
        return None;
    }
    let suction = arrays.pop()?;
    let force = arrays.pop()?;
    let rupture = arrays.pop()?;
    VolumeTable::from_parts(spec, errors, rupture, force, suction).ok()
}

/// Load the table for `spec` from `dir` (default: [`super::table_cache::default_cache_dir`])
/// or build it and store it there. Returns the table and whether it came from the cache.
pub fn load_or_build(
    spec: VolumeTableSpec,
    dir: Option<&Path>,
) -> Result<(VolumeTable, bool), InvalidInput> {
    spec.validate()?;
    let dir = dir
        .map(Path::to_path_buf)
        .unwrap_or_else(super::table_cache::default_cache_dir);
    let path = cache_path(&dir, &spec);
    if let Some(t) = load(&path, &spec) {
        return Ok((t, true));
    }
    let t = VolumeTable::build(spec)?;
    save(&path, &spec, &t)?;
    Ok((t, false))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> VolumeTableSpec {
        VolumeTableSpec {
            nodes: (5, 5, 9),
            // A coarse table (no refinement: the point is the file, not the accuracy).
            target_error: 0.09,
            check_points: 4,
            ..VolumeTableSpec::new(0.17, (1.0, 1.1), (1e-3, 1e-2))
        }
    }

    #[test]
    fn a_cached_table_comes_back_whole_and_a_corrupt_one_is_rebuilt() {
        let dir = std::env::temp_dir().join(format!("pendular-vtc-{}", std::process::id()));
        let spec = small();
        let (built, cached) = load_or_build(spec, Some(&dir)).unwrap();
        assert!(!cached);
        let (again, cached) = load_or_build(spec, Some(&dir)).unwrap();
        assert!(cached);
        assert_eq!(again.arrays(), built.arrays());
        assert_eq!(again.spec, built.spec);
        assert_eq!(again.max_relative_error, built.max_relative_error);
        // One flipped bit anywhere: the checksum refuses it, the build replaces it.
        let path = cache_path(&dir, &spec);
        let mut b = std::fs::read(&path).unwrap();
        let k = b.len() / 2;
        b[k] ^= 0x10;
        std::fs::write(&path, &b).unwrap();
        assert!(load(&path, &spec).is_none());
        let (rebuilt, cached) = load_or_build(spec, Some(&dir)).unwrap();
        assert!(!cached && rebuilt.arrays() == built.arrays());
        // Another requested spec never reads this file.
        let other = VolumeTableSpec { seed: 7, ..spec };
        assert!(load(&path, &other).is_none());
        std::fs::remove_dir_all(&dir).ok();
    }
}
