//! Disk cache of capillary bridge tables.
//!
//! A table is stored in a versioned little-endian binary file named after a 64-bit FNV-1a
//! hash of everything that determines its content (format version, solver tolerance and
//! every field of [`TableSpec`]), so a changed parameter never reads a stale table. Files
//! are written to a temporary name in the same folder and renamed into place, so a reader
//! never sees a partial file.
//!
//! Layout: magic `PNDLTBL\0`, format version (u32), then the spec (theta, ratio lo/hi,
//! suction lo/hi as f64; nodes as 3 u64; target error f64; check points u64; seed u64),
//! the error report (NQ + 1 f64, points u64), the two arrays (u64 length + f64 values),
//! and last the CRC-32C of everything before it (u32). A file that fails any check
//! (checksum, length, trailing bytes, values the table constructor refuses) is not
//! trusted: the table is rebuilt and the file replaced.

use crate::capillary::laplace_young::LaplaceYoung;
use crate::capillary::table::{BridgeTable, ErrorReport, TableSpec, NQ};
use crate::InvalidInput;
use std::io::Read;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"PNDLTBL\0";
/// Bumped whenever the file layout or the meaning of the stored values changes.
pub const FORMAT_VERSION: u32 = 3;

fn io_err(path: &Path, e: std::io::Error) -> InvalidInput {
    InvalidInput::new(
        "cache_dir",
        format!("cannot use table cache file {}: {e}", path.display()),
    )
}

fn spec_bytes(spec: &TableSpec) -> Vec<u8> {
    let mut b = Vec::new();
    for v in [
        spec.theta,
        spec.ratio.0,
        spec.ratio.1,
        spec.suction_star.0,
        spec.suction_star.1,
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

/// Cache key of a spec: hex FNV-1a hash of the format version, the solver tolerance and
/// the spec (the requested spec, before any refinement the build does).
pub fn cache_key(spec: &TableSpec) -> String {
    solver_key(FORMAT_VERSION, &spec_bytes(spec))
}

/// Hex FNV-1a hash of a cache format `version`, the exact solver's tolerances and a
/// spec's bytes: the key of every table cache (a changed parameter never reads a stale
/// table).
pub(crate) fn solver_key(version: u32, spec: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let solver = LaplaceYoung::default();
    let mut bytes = version.to_le_bytes().to_vec();
    bytes.extend_from_slice(&solver.tol.to_le_bytes());
    bytes.extend_from_slice(&solver.distance_tol.to_le_bytes());
    bytes.extend_from_slice(spec);
    for x in bytes {
        h ^= x as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The file a spec is cached in, under `dir`.
pub fn cache_path(dir: &Path, spec: &TableSpec) -> PathBuf {
    dir.join(format!(
        "bridge-table-v{FORMAT_VERSION}-{}.bin",
        cache_key(spec)
    ))
}

/// Default cache folder: `$PENDULAR_CACHE_DIR`, else `$XDG_CACHE_HOME/pendular`, else
/// `$HOME/.cache/pendular`, else the system temporary folder.
pub fn default_cache_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("PENDULAR_CACHE_DIR") {
        return PathBuf::from(d);
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME") {
        return PathBuf::from(d).join("pendular");
    }
    if let Some(d) = std::env::var_os("HOME") {
        return PathBuf::from(d).join(".cache").join("pendular");
    }
    std::env::temp_dir().join("pendular")
}

/// Append `v` as its length (u64) then its values (f64, little-endian).
pub(crate) fn put_f64s(b: &mut Vec<u8>, v: &[f64]) {
    b.extend_from_slice(&(v.len() as u64).to_le_bytes());
    for x in v {
        b.extend_from_slice(&x.to_le_bytes());
    }
}

/// Write `table` (built from `requested`) to `path` atomically.
pub fn save(path: &Path, requested: &TableSpec, table: &BridgeTable) -> Result<(), InvalidInput> {
    let mut b = MAGIC.to_vec();
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend(spec_bytes(requested));
    b.extend(spec_bytes(&table.spec));
    let e = &table.max_relative_error;
    for v in e.max.iter().chain(std::iter::once(&e.rupture_distance)) {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&(e.points as u64).to_le_bytes());
    put_f64s(&mut b, &table.rupture);
    put_f64s(&mut b, &table.data);
    let crc = super::crc32c(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| io_err(parent, e))?;
    }
    super::write_atomic(path, &b)
        .map_err(|e| InvalidInput::new("cache_dir", format!("cannot write the table cache: {e}")))
}

struct Reader<'a>(&'a [u8]);
impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        if self.0.len() < n {
            return None;
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Some(a)
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn spec(&mut self) -> Option<TableSpec> {
        let v: Vec<f64> = (0..5).map(|_| self.f64()).collect::<Option<_>>()?;
        let n: Vec<u64> = (0..3).map(|_| self.u64()).collect::<Option<_>>()?;
        Some(TableSpec {
            theta: v[0],
            ratio: (v[1], v[2]),
            suction_star: (v[3], v[4]),
            nodes: (n[0] as usize, n[1] as usize, n[2] as usize),
            target_error: self.f64()?,
            check_points: self.u64()? as usize,
            seed: self.u64()?,
        })
    }
    fn f64s(&mut self) -> Option<Vec<f64>> {
        let n = self.u64()? as usize;
        let raw = self.take(n.checked_mul(8)?)?;
        Some(
            raw.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
        )
    }
}

/// Read a cached table; `Ok(None)` when the file is absent, of another version, built
/// from a different requested spec, or corrupt (the caller then rebuilds it).
pub fn load(path: &Path, requested: &TableSpec) -> Result<Option<BridgeTable>, InvalidInput> {
    let mut buf = Vec::new();
    match std::fs::File::open(path) {
        Ok(mut f) => f.read_to_end(&mut buf).map_err(|e| io_err(path, e))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_err(path, e)),
    };
    if buf.len() < 4 {
        return Ok(None);
    }
    let (content, crc) = buf.split_at(buf.len() - 4);
    if super::crc32c(content).to_le_bytes() != crc {
        return Ok(None);
    }
    let mut r = Reader(content);
    let parsed = (|| {
        if r.take(8)? != MAGIC || u32::from_le_bytes(r.take(4)?.try_into().ok()?) != FORMAT_VERSION
        {
            return None;
        }
        let req = r.spec()?;
        let spec = r.spec()?;
        let mut max = [0.0; NQ];
        for m in max.iter_mut() {
            *m = r.f64()?;
        }
        let rupture_distance = r.f64()?;
        let points = r.u64()? as usize;
        let rupture = r.f64s()?;
        let data = r.f64s()?;
        if !r.0.is_empty() {
            return None;
        }
        Some((
            req,
            spec,
            ErrorReport {
                max,
                rupture_distance,
                points,
            },
            rupture,
            data,
        ))
    })();
    let Some((req, spec, err, rupture, data)) = parsed else {
        return Ok(None);
    };
    if spec_bytes(&req) != spec_bytes(requested) {
        return Ok(None);
    }
    Ok(BridgeTable::from_parts(spec, err, rupture, data).ok())
}

/// Load the table for `spec` from `dir` (default: [`default_cache_dir`]) or build it and
/// store it there. Returns the table and whether it came from the cache.
pub fn load_or_build(
    spec: TableSpec,
    dir: Option<&Path>,
) -> Result<(BridgeTable, bool), InvalidInput> {
    spec.validate()?;
    let dir = dir.map(Path::to_path_buf).unwrap_or_else(default_cache_dir);
    let path = cache_path(&dir, &spec);
    if let Some(t) = load(&path, &spec)? {
        return Ok((t, true));
    }
    let t = BridgeTable::build(spec)?;
    save(&path, &spec, &t)?;
    Ok((t, false))
}
