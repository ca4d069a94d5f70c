//! Files: packings (plain CSV) and whole simulation states (versioned binary). This is
//! the only module that touches the file system; every write is atomic (a temporary
//! file in the same directory, then a rename).
//!
//! # Packing file, `pendular-packing v1`
//! ```text
//! # pendular-packing v1
//! # cell <Lx> <Ly> <Lz>
//! x_m,y_m,z_m,radius_m
//! <x>,<y>,<z>,<R>
//! ...
//! ```
//! Lines starting with `#` are comments; the first line must be `# pendular-packing v1`
//! (a UTF-8 byte-order mark before it is skipped); `# cell` gives the periodic box
//! edges in m (box from 0 to L on each axis), exactly once; `# n N` (which pendular
//! writes) gives the sphere count, and a file whose rows do not match it is refused
//! (a truncated file); other `# key value` lines are ignored. One sphere a line: centre
//! in m, radius in m, printed with `%.17g` (exact round trip). Blank lines are ignored.
//! Every error names the file and the line.
//!
//! # State file, `pendular-state` version 2
//! Little-endian binary: the 16-byte magic `PENDULAR-STATE\n\0`, a `u32` version (2), a
//! `u64` body length and the `u32` CRC-32C of the body, then the body. Version 1 files
//! (magic, version 1, body; no length or checksum) are still read. A file whose checksum,
//! length or trailing bytes do not match is refused, and every field of the body goes
//! through the checks of the API's constructors (material, options, time step,
//! controller, ids a permutation, finite positions and velocities, masses that follow
//! from radii and density, pairs `i < j` in range, sorted and unique, finite
//! histories), so a state file cannot hold what the API would refuse. The body, in
//! order: counts (`u64` particles, pairs, laws); cell edges (3 `f64`, m); the
//! material (kn/D Pa, kt/kn, friction deg, density kg/m³); engine options (damping,
//! dt safety, imposed dt flag `u8` + `f64` s, density scaling, skin m, search gap m,
//! search fraction); dt s, step `u64`, time s; the controller (per axis a `u8` kind,
//! 0 = strain rate, 1 = stress, and its `f64` value; max strain rate 1/s, relaxation
//! steps, current rates 1/s, integral parts 1/s); the particles in internal order (ids `u32`, radius, mass,
//! inertia, then reduced positions, velocities, angular velocities, forces, torques as
//! `f64` triples); the neighbour list (skin, max cutoff, builds `u64`, reference edges,
//! reference reduced positions, then the pairs as `u32 i, u32 j, 3 i32 shift`); then
//! per pair law (contact first): name (`u32` length + UTF-8), parameters (`u64` count +
//! `f64`s), values per history (`u64`) and the histories, the last pass's per-pair
//! results (force on 2 N, torque on 1 and 2 N m recomputed from the force and the
//! geometry, informational: a load does not read them back; stiffness N/m, `u8` active), the
//! law's stress part (9 `f64`, Pa) and stiffness (3 `f64`, Pa); finally `END\n`.
//!
//! # Version 3 (the general cell)
//! The header as version 2 (with version 3); the body as version 2 with these changes:
//! after the cell edges (then the diagonal of `H`), the cell matrix `H` (9 `f64`, m, row
//! by row); the controller has six components (xx, yy, zz, yz, zx, xy: kind and value
//! each), then the spin (3 `f64`, 1/s), max strain rate, relaxation steps, six rates and
//! six integral parts, then the flips (`u8` enabled, `u64` count); after the neighbour
//! list's reference edges, its reference cell matrix (9 `f64`); each law's stiffness
//! has six components (3 normal, 3 shear, Pa). A version 1 or 2 file loads as an
//! orthorhombic cell with the shear components at a fixed zero strain rate.
//!
//! Saving everything the next step reads makes a resumed run bit-identical.

pub mod table_cache;
pub mod volume_table_cache;
use crate::contact::{Material, PairForce};
use crate::control::AxisControl;
use crate::error::Error;
use crate::geometry::Vec3;
use crate::neighbor::Pair;
use crate::packing::Packing;
use crate::simulation::{PairPart, SimOptions, Simulation};
use crate::InvalidInput;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Magic first line of a packing file.
pub const PACKING_MAGIC: &str = "# pendular-packing v1";
/// Column line of a packing file.
pub const PACKING_COLUMNS: &str = "x_m,y_m,z_m,radius_m";
const STATE_MAGIC: &[u8; 16] = b"PENDULAR-STATE\n\0";
/// Version of the state file format written by this build. Version 1 files (no
/// checksum) and version 2 files (orthorhombic cell, three-axis controller) are still
/// read, and checked field by field like version 3 ones.
pub const STATE_VERSION: u32 = 3;
/// Bytes before the body of a version 2 state file: magic, version, body length, CRC.
const STATE_HEADER_V2: usize = 16 + 4 + 8 + 4;

/// Prefix of the temporary files of [`write_atomic`] (`.<name>.tmp-<pid>`): what
/// [`remove_orphan_temporaries`] looks for.
pub const TMP_MARKER: &str = ".tmp-";

const CRC32C_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0x82F6_3B78
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// CRC-32C (Castagnoli polynomial, reflected, as iSCSI and ext4 use): detects every
/// burst of up to 32 flipped bits and all but 2^-32 of random corruptions.
pub fn crc32c(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c = CRC32C_TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

/// Write `bytes` to `path` atomically: a temporary file beside it, then a rename. The
/// file gets the process's usual permissions (umask).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| {
        Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
        )
    })?;
    if path.is_dir() {
        return Err(Error::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a directory; give a file name",
            ),
        ));
    }
    let tmp = dir.join(format!(
        ".{}{TMP_MARKER}{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let res = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// Remove the temporary files that interrupted atomic writes left in `dir` (not its
/// subfolders): `.<name>.tmp-<pid>` where no process `<pid>` runs any more (on systems
/// without `/proc`, any such file). Returns the files removed.
pub fn remove_orphan_temporaries(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let mut removed = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(Error::io(dir, e)),
    };
    let have_proc = Path::new("/proc/self").exists();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix('.')
            .and_then(|n| n.rsplit_once(TMP_MARKER))
            .and_then(|(_, pid)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        let alive =
            pid == std::process::id() || (have_proc && Path::new(&format!("/proc/{pid}")).exists());
        if !alive {
            let p = entry.path();
            std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
            removed.push(p);
        }
    }
    Ok(removed)
}
/// `v` formatted as C's `%.17g` (17 significant digits, shortest of fixed/exponent).
pub fn fmt_g17(v: f64) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let e = format!("{:.16e}", v);
    let (mant, exp) = e.split_once('e').unwrap();
    let x: i32 = exp.parse().unwrap();
    let strip = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if !(-4..17).contains(&x) {
        format!(
            "{}e{}{:02}",
            strip(mant),
            if x < 0 { '-' } else { '+' },
            x.abs()
        )
    } else {
        strip(&format!("{:.*}", (16 - x) as usize, v))
    }
}

/// The packing as the text of a `pendular-packing v1` file.
pub fn packing_to_string(p: &Packing) -> String {
    let mut s = String::with_capacity(80 * (p.len() + 4));
    s.push_str(PACKING_MAGIC);
    s.push('\n');
    s.push_str(&format!(
        "# cell {} {} {}\n",
        fmt_g17(p.cell[0]),
        fmt_g17(p.cell[1]),
        fmt_g17(p.cell[2])
    ));
    s.push_str(&format!("# n {}\n", p.len()));
    s.push_str(PACKING_COLUMNS);
    s.push('\n');
    for (c, r) in p.centers.iter().zip(&p.radii) {
        s.push_str(&format!(
            "{},{},{},{}\n",
            fmt_g17(c[0]),
            fmt_g17(c[1]),
            fmt_g17(c[2]),
            fmt_g17(*r)
        ));
    }
    s
}

/// Save a packing to `path` (atomically).
pub fn save_packing(p: &Packing, path: &Path) -> Result<(), Error> {
    write_atomic(path, packing_to_string(p).as_bytes())
}

/// Parse the text of a packing file and validate the packing (overlap tolerance as in
/// [`Packing::from_arrays`]). `what` names the source in error messages, which give the
/// line. A leading UTF-8 byte-order mark is skipped; `# cell` must appear once; when a
/// `# n N` line is present (pendular writes one) the file must hold exactly `N` rows and
/// end with a line break.
pub fn packing_from_str(text: &str, what: &str, overlap_tolerance: f64) -> Result<Packing, Error> {
    let src = PathBuf::from(what);
    let bad = |line: usize, msg: String| Error::corrupt(&src, format!("line {line}: {msg}"));
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l)) if l.trim() == PACKING_MAGIC => {}
        Some((_, l)) => {
            let shown: String = l.chars().take(60).collect();
            return Err(bad(
                1,
                format!("first line is '{shown}'; expected '{PACKING_MAGIC}'"),
            ));
        }
        None => return Err(bad(1, "empty file".into())),
    }
    let mut cell: Option<(Vec3, usize)> = None;
    let mut count: Option<(usize, usize)> = None;
    let mut columns = false;
    let mut centers = Vec::new();
    let mut radii = Vec::new();
    let mut row_lines = Vec::new();
    for (k, raw) in lines {
        let line = raw.trim();
        let no = k + 1;
        if line.is_empty() {
            continue;
        }
        if let Some(c) = line.strip_prefix('#') {
            let mut it = c.split_whitespace();
            match it.next() {
                Some("cell") => {
                    if let Some((_, first)) = cell {
                        return Err(bad(
                            no,
                            format!("second '# cell' line (the first is line {first})"),
                        ));
                    }
                    let v: Vec<f64> = it
                        .map(|t| t.parse::<f64>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| bad(no, format!("cell: {e}")))?;
                    if v.len() != 3 {
                        return Err(bad(
                            no,
                            format!("'# cell' needs 3 lengths in m, found {}", v.len()),
                        ));
                    }
                    if let Some(l) = v.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
                        return Err(bad(no, format!("cell edge {l} m; valid range > 0, finite")));
                    }
                    cell = Some(([v[0], v[1], v[2]], no));
                }
                Some("n") => {
                    if let Some((_, first)) = count {
                        return Err(bad(
                            no,
                            format!("second '# n' line (the first is line {first})"),
                        ));
                    }
                    let v: Vec<&str> = it.collect();
                    let n = match v.as_slice() {
                        [t] => t
                            .parse::<usize>()
                            .map_err(|e| bad(no, format!("'# n {t}': {e}")))?,
                        _ => return Err(bad(no, "'# n' needs one sphere count".into())),
                    };
                    count = Some((n, no));
                }
                _ => {}
            }
            continue;
        }
        if !columns {
            if line.replace(' ', "") != PACKING_COLUMNS {
                let shown: String = line.chars().take(60).collect();
                return Err(bad(
                    no,
                    format!("expected the column line '{PACKING_COLUMNS}', found '{shown}'"),
                ));
            }
            columns = true;
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|t| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|e| bad(no, format!("'{}': {e}", t.trim())))
            })
            .collect::<Result<_, _>>()?;
        if v.len() != 4 {
            return Err(bad(
                no,
                format!("expected 4 values x,y,z,radius, found {}", v.len()),
            ));
        }
        if let Some(x) = v[..3].iter().find(|x| !x.is_finite()) {
            return Err(bad(no, format!("centre coordinate {x} m; must be finite")));
        }
        if !(v[3].is_finite() && v[3] > 0.0) {
            return Err(bad(
                no,
                format!("radius {} m; valid range > 0, finite", v[3]),
            ));
        }
        centers.push([v[0], v[1], v[2]]);
        radii.push(v[3]);
        row_lines.push(no);
    }
    let (cell, _) = cell.ok_or_else(|| Error::corrupt(&src, "no '# cell Lx Ly Lz' line"))?;
    if let Some((n, no)) = count {
        if n != radii.len() {
            return Err(bad(
                no,
                format!(
                    "'# n {n}' but the file holds {} sphere rows (truncated or edited?)",
                    radii.len()
                ),
            ));
        }
        // Files with a count end with a line break: without it the last number may be cut.
        if n > 0 && !text.ends_with('\n') {
            let last = row_lines.last().copied().unwrap_or(no);
            return Err(bad(
                last,
                "the last row has no line break: the file is truncated".into(),
            ));
        }
    }
    Packing::from_arrays(centers, radii, cell, overlap_tolerance).map_err(|e| {
        // Sphere indices in the message are rows: name their lines too.
        let lines: Vec<String> = e
            .message
            .split(|c: char| !c.is_ascii_digit())
            .filter_map(|t| t.parse::<usize>().ok())
            .filter_map(|k| row_lines.get(k))
            .take(2)
            .map(|l| l.to_string())
            .collect();
        let at = if e.message.starts_with("spheres") && lines.len() == 2 {
            format!(" (lines {} and {})", lines[0], lines[1])
        } else {
            String::new()
        };
        Error::corrupt(&src, format!("{}: {}{at}", e.parameter, e.message))
    })
}

/// Load a packing file.
pub fn load_packing(path: &Path, overlap_tolerance: f64) -> Result<Packing, Error> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        Error::corrupt(
            path,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.valid_up_to()
            ),
        )
    })?;
    packing_from_str(text, &path.display().to_string(), overlap_tolerance)
}

struct W(Vec<u8>);
impl W {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn fs(&mut self, v: &[f64]) {
        for x in v {
            self.f(*x);
        }
    }
    fn v3s(&mut self, v: &[Vec3]) {
        for x in v {
            self.fs(x);
        }
    }
}

struct R<'a> {
    b: &'a [u8],
    at: usize,
}
impl<'a> R<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.at.saturating_add(n) > self.b.len() {
            return Err(format!(
                "truncated: {} bytes needed at offset {}, the body has {}",
                n,
                self.at,
                self.b.len()
            ));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// A count whose items take at least `per_item` bytes each: refused (before any
    /// allocation) when the rest of the file cannot hold them.
    fn count(&mut self, what: &str, per_item: usize) -> Result<usize, String> {
        let n = self.u64()?;
        let left = (self.b.len() - self.at) as u64;
        if n.saturating_mul(per_item.max(1) as u64) > left {
            return Err(format!(
                "{what} count {n} does not fit in the {left} bytes left"
            ));
        }
        Ok(n as usize)
    }
    fn fs(&mut self, n: usize) -> Result<Vec<f64>, String> {
        (0..n).map(|_| self.f()).collect()
    }
    fn v3(&mut self) -> Result<Vec3, String> {
        Ok([self.f()?, self.f()?, self.f()?])
    }
    fn mat3(&mut self) -> Result<crate::geometry::Mat3, String> {
        Ok([self.v3()?, self.v3()?, self.v3()?])
    }
    fn v3s(&mut self, n: usize) -> Result<Vec<Vec3>, String> {
        (0..n).map(|_| self.v3()).collect()
    }
}

fn all_finite(what: &str, v: impl IntoIterator<Item = f64>) -> Result<(), String> {
    for (k, x) in v.into_iter().enumerate() {
        if !x.is_finite() {
            return Err(format!("{what}: value {k} is {x}; must be finite"));
        }
    }
    Ok(())
}

fn write_part(
    w: &mut W,
    part: &dyn PairPart,
    ctx: &crate::simulation::PassContext<'_>,
    version: u32,
) {
    let name = part.name().as_bytes();
    w.u32(name.len() as u32);
    w.0.extend_from_slice(name);
    let params = part.params_to_f64();
    w.u64(params.len() as u64);
    w.fs(&params);
    w.u64(part.history_len() as u64);
    w.fs(&part.histories_to_f64());
    for f in part.forces(ctx) {
        w.fs(&f.force);
        w.fs(&f.torque1);
        w.fs(&f.torque2);
        w.f(f.stiffness);
        w.u8(f.active as u8);
    }
    for row in part.stress() {
        w.fs(&row);
    }
    let k = part.stiffness();
    w.fs(if version >= 3 { &k[..] } else { &k[..3] });
}

/// The whole simulation state as bytes (format in the module doc).
pub fn state_to_bytes(sim: &Simulation) -> Vec<u8> {
    state_to_bytes_version(sim, STATE_VERSION).expect("the current version holds any state")
}

/// The state as bytes in format `version` (1, 2 or 3): an older version holds only an
/// orthorhombic cell whose shear components are at a fixed zero strain rate, with no
/// spin (an error otherwise). For files older builds read, and for the tests of the
/// loading of old files.
pub fn state_to_bytes_version(sim: &Simulation, version: u32) -> Result<Vec<u8>, InvalidInput> {
    if !(1..=STATE_VERSION).contains(&version) {
        return Err(InvalidInput::new(
            "version",
            format!("is {version}; valid range 1..={STATE_VERSION}"),
        ));
    }
    if version < 3 {
        let c = sim.cell_control();
        let sheared = c.components[3..]
            .iter()
            .any(|a| *a != AxisControl::StrainRate(0.0))
            || c.spin != [0.0; 3];
        if !sim.cell_is_orthorhombic() || sheared {
            return Err(InvalidInput::new(
                "version",
                format!("is {version}; versions before 3 hold only an orthorhombic cell with no shear control"),
            ));
        }
    }
    let body = state_body(sim, version);
    if version == 1 {
        let mut out = STATE_MAGIC.to_vec();
        out.extend_from_slice(&1u32.to_le_bytes());
        out.extend_from_slice(&body);
        return Ok(out);
    }
    let mut out = Vec::with_capacity(STATE_HEADER_V2 + body.len());
    out.extend_from_slice(STATE_MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32c(&body).to_le_bytes());
    out.extend_from_slice(&body);
    Ok(out)
}

/// Everything after the header (versions 1 and 2 have the same body).
fn state_body(sim: &Simulation, version: u32) -> Vec<u8> {
    let v3 = version >= 3;
    let mut w = W(Vec::new());
    let n = sim.p.radius.len();
    w.u64(n as u64);
    w.u64(sim.nl.pairs.len() as u64);
    w.u64(1 + sim.extras.len() as u64);
    w.fs(&sim.cell.lengths());
    if v3 {
        for row in sim.cell.h {
            w.fs(&row);
        }
    }
    let m = sim.material;
    w.fs(&[m.kn_over_d, m.kt_over_kn, m.friction_deg, m.density]);
    let o = sim.opts;
    w.fs(&[o.damping, o.dt_safety]);
    w.u8(o.dt.is_some() as u8);
    w.f(o.dt.unwrap_or(0.0));
    w.fs(&[
        o.density_scaling,
        sim.nl.skin,
        o.search_gap,
        o.search_fraction,
    ]);
    w.f(sim.dt);
    w.u64(sim.step);
    w.f(sim.time);
    for a in &sim.control.components[..if v3 { 6 } else { 3 }] {
        match a {
            AxisControl::StrainRate(r) => {
                w.u8(0);
                w.f(*r)
            }
            AxisControl::Stress(s) => {
                w.u8(1);
                w.f(*s)
            }
        }
    }
    let nc = if v3 { 6 } else { 3 };
    if v3 {
        w.fs(&sim.control.spin);
    }
    w.fs(&[sim.control.max_strain_rate, sim.control.relaxation_steps]);
    w.fs(&sim.control.rates[..nc]);
    w.fs(&sim.control.integral[..nc]);
    if v3 {
        w.u8(sim.flips.enabled as u8);
        w.u64(sim.flips.count);
    }
    for &id in &sim.p.ids {
        w.u32(id);
    }
    w.fs(&sim.p.radius);
    w.fs(&sim.p.mass);
    w.fs(&sim.p.inertia);
    w.v3s(&sim.p.pos);
    w.v3s(&sim.p.vel);
    w.v3s(&sim.p.angvel);
    w.v3s(&sim.p.force);
    w.v3s(&sim.p.torque);
    w.f(sim.nl.skin);
    w.f(sim.nl.max_cutoff);
    w.u64(sim.nl.builds);
    w.fs(&sim.nl.ref_cell.lengths());
    if v3 {
        for row in sim.nl.ref_cell.h {
            w.fs(&row);
        }
    }
    w.v3s(&sim.nl.ref_positions);
    for p in &sim.nl.pairs {
        w.u32(p.i);
        w.u32(p.j);
        for s in p.shift() {
            w.i32(s);
        }
    }
    let ctx = sim.context();
    write_part(&mut w, &sim.contact, &ctx, version);
    for e in &sim.extras {
        write_part(&mut w, e.as_ref(), &ctx, version);
    }
    w.0.extend_from_slice(b"END\n");
    w.0
}

/// Save the whole simulation state to `path` (atomically).
pub fn save_state(sim: &Simulation, path: &Path) -> Result<(), Error> {
    write_atomic(path, &state_to_bytes(sim))
}

/// Builds an extra pair law from its name and parameters when a state is loaded:
/// `None` for a name it does not know, `Some(Err(_))` with the reason when it knows the
/// name but cannot build the law from these parameters.
pub type PartFactory<'a> =
    &'a dyn Fn(&str, &[f64]) -> Option<Result<Box<dyn PairPart>, InvalidInput>>;

/// Rebuild a simulation from state bytes. Extra pair laws (beyond the contact law) are
/// made by `factory`; an unknown law is an error naming it. `source` names the file in
/// errors. Every field goes through the checks of the API's constructors (a state file
/// cannot hold what the API would refuse); version 2 files are first checked whole
/// against their CRC-32C.
pub fn state_from_bytes(
    bytes: &[u8],
    source: &Path,
    factory: PartFactory<'_>,
    threads: Option<usize>,
) -> Result<Simulation, Error> {
    let corrupt = |what: String| Error::corrupt(source, what);
    if bytes.len() < 20 || &bytes[..16] != STATE_MAGIC {
        return Err(corrupt("not a pendular state file (bad magic)".into()));
    }
    let version = u32::from_le_bytes(bytes[16..20].try_into().unwrap());
    let body = match version {
        1 => &bytes[20..],
        2 | 3 => {
            if bytes.len() < STATE_HEADER_V2 {
                return Err(corrupt("truncated header".into()));
            }
            let len = u64::from_le_bytes(bytes[20..28].try_into().unwrap());
            let crc = u32::from_le_bytes(bytes[28..32].try_into().unwrap());
            let body = &bytes[STATE_HEADER_V2..];
            if len != body.len() as u64 {
                return Err(corrupt(format!(
                    "the header gives a body of {len} bytes, the file has {} (truncated or extended)",
                    body.len()
                )));
            }
            let actual = crc32c(body);
            if actual != crc {
                return Err(corrupt(format!(
                    "checksum mismatch (CRC-32C {actual:08x}, header {crc:08x}): the file was altered"
                )));
            }
            body
        }
        v => {
            return Err(corrupt(format!(
                "state file version {v}; this build reads versions 1 to {STATE_VERSION}"
            )))
        }
    };
    let mut r = R { b: body, at: 0 };
    let sim = read_body(&mut r, factory, threads, version).map_err(|e| match e {
        BodyError::Corrupt(what) => corrupt(what),
        BodyError::Other(e) => e,
    })?;
    if r.at != body.len() {
        return Err(corrupt(format!(
            "{} trailing bytes after the end marker",
            body.len() - r.at
        )));
    }
    Ok(sim)
}

enum BodyError {
    Corrupt(String),
    Other(Error),
}

impl From<String> for BodyError {
    fn from(s: String) -> Self {
        Self::Corrupt(s)
    }
}

/// A field refused by a constructor's check: the file is corrupt.
fn field<T>(what: &str, r: Result<T, InvalidInput>) -> Result<T, String> {
    r.map_err(|e| format!("{what}: {e}"))
}

fn read_body(
    r: &mut R<'_>,
    factory: PartFactory<'_>,
    threads: Option<usize>,
    version: u32,
) -> Result<Simulation, BodyError> {
    let v3 = version >= 3;
    // Smallest bytes per particle and per pair (for the count checks).
    let n = r.count("particle", 4 + 8 * 3 + 8 * 3 * 6)?;
    let np = r.count("pair", 20)?;
    let nparts = r.count("pair law", 4 + 8 + 8 + 8 * 12)?;
    if n == 0 {
        return Err("0 particles".to_string().into());
    }
    if n > u32::MAX as usize {
        return Err(format!("{n} particles, beyond the u32 index range").into());
    }
    let cell = r.v3()?;
    let h = if v3 { Some(r.mat3()?) } else { None };
    let (kn_over_d, kt_over_kn, friction_deg, density) = (r.f()?, r.f()?, r.f()?, r.f()?);
    let material = field(
        "material",
        Material::new(kn_over_d, kt_over_kn, friction_deg, density),
    )?;
    let damping = r.f()?;
    let dt_safety = r.f()?;
    let has_dt = match r.u8()? {
        0 => false,
        1 => true,
        k => return Err(format!("imposed-dt flag is {k}; must be 0 or 1").into()),
    };
    let dt_v = r.f()?;
    let density_scaling = r.f()?;
    let skin = r.f()?;
    let search_gap = r.f()?;
    let search_fraction = r.f()?;
    let opts = SimOptions {
        damping,
        dt_safety,
        dt: has_dt.then_some(dt_v),
        density_scaling,
        skin: Some(skin),
        search_gap,
        search_fraction,
        threads,
    };
    field("options", opts.check())?;
    let dt = r.f()?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("time step {dt} s; valid range > 0, finite").into());
    }
    let step = r.u64()?;
    let time = r.f()?;
    if !(time.is_finite() && time >= 0.0) {
        return Err(format!("time {time} s; valid range >= 0, finite").into());
    }
    let mut axes = [AxisControl::StrainRate(0.0); 6];
    for (k, a) in axes.iter_mut().enumerate().take(if v3 { 6 } else { 3 }) {
        let kind = r.u8()?;
        let v = r.f()?;
        *a = match kind {
            0 => AxisControl::StrainRate(v),
            1 => AxisControl::Stress(v),
            k => return Err(format!("unknown axis control kind {k}").into()),
        };
        field("control", crate::control::CellController::check(k, *a))?;
    }
    let spin = if v3 { r.v3()? } else { [0.0; 3] };
    all_finite("spin", spin)?;
    let max_rate = r.f()?;
    let relax = r.f()?;
    let (mut rates, mut integral) = ([0.0; 6], [0.0; 6]);
    let nc = if v3 { 6 } else { 3 };
    rates[..nc].copy_from_slice(&r.fs(nc)?);
    integral[..nc].copy_from_slice(&r.fs(nc)?);
    all_finite("strain rates", rates)?;
    all_finite("servo integral", integral)?;
    let mut flips = crate::simulation::FlipState::default();
    if v3 {
        flips.enabled = match r.u8()? {
            0 => false,
            1 => true,
            k => return Err(format!("flip flag is {k}; must be 0 or 1").into()),
        };
        flips.count = r.u64()?;
    }
    let ids: Vec<u32> = (0..n).map(|_| r.u32()).collect::<Result<_, _>>()?;
    let mut seen = vec![false; n];
    for &id in &ids {
        match seen.get_mut(id as usize) {
            Some(s) if !*s => *s = true,
            Some(_) => return Err(format!("particle id {id} appears twice").into()),
            None => return Err(format!("particle id {id} beyond the {n} particles").into()),
        }
    }
    drop(seen);
    let radius = r.fs(n)?;
    let mass = r.fs(n)?;
    let inertia = r.fs(n)?;
    let pos = r.v3s(n)?;
    let vel = r.v3s(n)?;
    let angvel = r.v3s(n)?;
    let force = r.v3s(n)?;
    let torque = r.v3s(n)?;
    for (what, v) in [
        ("positions", &pos),
        ("velocities", &vel),
        ("angular velocities", &angvel),
        ("forces", &force),
        ("torques", &torque),
    ] {
        all_finite(what, v.iter().flatten().copied())?;
    }
    let nl_skin = r.f()?;
    let max_cutoff = r.f()?;
    let builds = r.u64()?;
    let ref_lengths = r.v3()?;
    let ref_h = if v3 { Some(r.mat3()?) } else { None };
    if nl_skin.to_bits() != skin.to_bits() {
        return Err(
            format!("neighbour skin {nl_skin} m differs from the option's {skin} m").into(),
        );
    }
    if !(max_cutoff.is_finite() && max_cutoff > 0.0) {
        return Err(format!("neighbour cutoff {max_cutoff} m; valid range > 0, finite").into());
    }
    let ref_positions = r.v3s(n)?;
    all_finite(
        "neighbour reference positions",
        ref_positions.iter().flatten().copied(),
    )?;
    let mut pairs: Vec<Pair> = Vec::with_capacity(np);
    for k in 0..np {
        let i = r.u32()?;
        let j = r.u32()?;
        let shift = [r.i32()?, r.i32()?, r.i32()?];
        if i as usize >= n || j as usize >= n || i >= j {
            return Err(format!("pair {k} is ({i}, {j}); needs i < j < {n}").into());
        }
        let Some(p) = Pair::try_new(i, j, shift) else {
            return Err(format!("pair {k} image shift {shift:?} beyond +-127 cell edges").into());
        };
        if let Some(prev) = pairs.last() {
            if *prev >= p {
                return Err(
                    format!("pair {k} ({i}, {j}, {shift:?}) is out of order or repeated").into(),
                );
            }
        }
        pairs.push(p);
    }
    // Build a simulation shell from the stored packing (the API's validation of radii,
    // cell and positions), then overwrite its state.
    // A tilted cell (version 3) is checked as a cell, then the shell is made in a box
    // of its edge lengths and given the cell below.
    let the_cell = match h {
        Some(h) => field("cell matrix", crate::geometry::PeriodicCell::from_matrix(h))?,
        None => field("cell", crate::geometry::PeriodicCell::new(cell))?,
    };
    let box_edges: Vec3 = if the_cell.is_orthorhombic() {
        the_cell.lengths()
    } else {
        std::array::from_fn(|k| crate::geometry::norm(the_cell.edge(k)))
    };
    let centers: Vec<Vec3> = (0..n)
        .map(|k| std::array::from_fn(|a| pos[k][a].rem_euclid(1.0) * box_edges[a]))
        .collect();
    let pk = Packing {
        centers,
        radii: radius.clone(),
        cell: box_edges,
    };
    let mut sim = Simulation::new(&pk, material, opts).map_err(|e| format!("particles: {e}"))?;
    // Masses and inertias follow from radius and density (as `Simulation::new` computes
    // them): anything else was edited.
    let rho = material.density * opts.density_scaling;
    for k in 0..n {
        let r = radius[k];
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        if m.to_bits() != mass[k].to_bits() || (0.4 * m * r * r).to_bits() != inertia[k].to_bits() {
            return Err(format!(
                "particle {k}: mass {} kg / inertia {} kg m^2 do not follow from its radius {r} m and the density",
                mass[k], inertia[k]
            )
            .into());
        }
    }
    sim.p.ids = ids;
    sim.p.radius = radius;
    sim.p.mass = mass;
    sim.p.inertia = inertia;
    sim.p.pos = pos;
    sim.p.vel = vel;
    sim.p.angvel = angvel;
    sim.p.force = force;
    sim.p.torque = torque;
    sim.dt = dt;
    sim.step = step;
    sim.time = time;
    sim.control.components = axes;
    sim.control.spin = spin;
    sim.flips = flips;
    field("max_strain_rate", sim.set_max_strain_rate(max_rate))?;
    field("relaxation_steps", sim.set_relaxation_steps(relax))?;
    sim.control.rates = rates;
    sim.control.integral = integral;
    sim.nl.skin = nl_skin;
    // Installed as at its build (reference positions and edges), so the slab schedule,
    // hence the order of every force sum, is the one the saved run had.
    let ref_cell = match ref_h {
        Some(h) => field(
            "reference cell",
            crate::geometry::PeriodicCell::from_matrix(h),
        )?,
        None => field(
            "reference cell",
            crate::geometry::PeriodicCell::new(ref_lengths),
        )?,
    };
    if !the_cell.is_orthorhombic() {
        sim.cell = the_cell;
        field("cell", sim.check_cutoff("cell"))?;
    }
    sim.nl
        .install(pairs, n, &ref_positions, &ref_cell, max_cutoff);
    sim.nl.builds = builds;
    sim.extras.clear();
    for k in 0..nparts {
        let len = r.u32()? as usize;
        if len > 256 {
            return Err(format!("law {k}: name of {len} bytes").into());
        }
        let name = String::from_utf8(r.take(len)?.to_vec())
            .map_err(|_| format!("law {k}: name is not UTF-8"))?;
        let npar = r.count("law parameter", 8)?;
        let params = r.fs(npar)?;
        all_finite(&format!("law '{name}' parameters"), params.iter().copied())?;
        let hlen = r.count("history value", 0)?;
        if hlen > 64 {
            return Err(format!("law '{name}': {hlen} values per history").into());
        }
        let nh = np
            .checked_mul(hlen)
            .filter(|&m| m.saturating_mul(8) <= r.b.len() - r.at)
            .ok_or_else(|| format!("law '{name}': histories do not fit in the file"))?;
        let hist = r.fs(nh)?;
        all_finite(&format!("law '{name}' histories"), hist.iter().copied())?;
        let mut forces = Vec::with_capacity(np);
        for _ in 0..np {
            let force = r.v3()?;
            let torque1 = r.v3()?;
            let torque2 = r.v3()?;
            let stiffness = r.f()?;
            let active = r.u8()? != 0;
            forces.push(PairForce {
                force,
                torque1,
                torque2,
                stiffness,
                active,
            });
        }
        let mut stress = [[0.0; 3]; 3];
        for row in stress.iter_mut() {
            *row = r.v3()?;
        }
        let mut stiff = [0.0; 6];
        stiff[..nc].copy_from_slice(&r.fs(nc)?);
        all_finite(
            &format!("law '{name}' stress"),
            stress.iter().flatten().copied(),
        )?;
        all_finite(&format!("law '{name}' stiffness"), stiff)?;
        if k == 0 {
            if name != "contact" || params.len() != 3 {
                return Err(format!(
                    "first law is '{name}' with {} parameters, expected 'contact' with 3",
                    params.len()
                )
                .into());
            }
            if params[0].to_bits() != material.kn_over_d.to_bits()
                || params[1].to_bits() != material.kt_over_kn.to_bits()
            {
                return Err(format!(
                    "contact law stiffness ({}, {}) differs from the material's ({}, {})",
                    params[0], params[1], material.kn_over_d, material.kt_over_kn
                )
                .into());
            }
            let phi = params[2].atan().to_degrees();
            field(
                "contact friction",
                crate::contact::check_friction("friction_deg", phi),
            )?;
            sim.contact.law.tan_phi = params[2];
            field(
                "contact law",
                sim.contact.restore(&hist, forces, stress, stiff),
            )?;
        } else {
            let mut part = match factory(&name, &params) {
                None => {
                    return Err(BodyError::Other(Error::Invalid(InvalidInput::new(
                        "factory",
                        format!("the state file has pair law '{name}', which this loader does not know; load it with a factory that builds '{name}' (pendular.Simulation.load knows the laws of the pendular package)"),
                    ))))
                }
                Some(Err(e)) => {
                    return Err(format!("pair law '{name}' cannot be rebuilt from its parameters {params:?}: {e}").into())
                }
                Some(Ok(p)) => p,
            };
            if part.history_len() != hlen {
                return Err(format!(
                    "law '{name}' has {hlen} values per history, this build {}",
                    part.history_len()
                )
                .into());
            }
            field(
                &format!("law '{name}'"),
                part.restore(&hist, forces, stress, stiff),
            )?;
            sim.extras.push(part);
        }
    }
    if r.take(4)? != b"END\n" {
        return Err("no end marker".to_string().into());
    }
    Ok(sim)
}

/// Load a simulation state saved by [`save_state`].
pub fn load_state(
    path: &Path,
    factory: PartFactory<'_>,
    threads: Option<usize>,
) -> Result<Simulation, Error> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    state_from_bytes(&bytes, path, factory, threads)
}

/// A factory that knows no extra law (dry simulations).
pub fn no_extra_laws(
    _name: &str,
    _params: &[f64],
) -> Option<Result<Box<dyn PairPart>, InvalidInput>> {
    None
}

impl Simulation {
    /// Save the whole state (atomically); see [`crate::io`] for the format.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        save_state(self, path)
    }
    /// Load a dry state (contact law only); use [`load_state`] with a factory for more laws.
    pub fn load(path: &Path) -> Result<Self, Error> {
        load_state(path, &no_extra_laws, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g17_matches_c_printf() {
        // Reference strings from C's printf("%.17g").
        assert_eq!(fmt_g17(0.1), "0.10000000000000001");
        assert_eq!(fmt_g17(1.0), "1");
        assert_eq!(fmt_g17(1.25e-4), "0.000125");
        assert_eq!(fmt_g17(1.25e-5), "1.2500000000000001e-05");
        assert_eq!(fmt_g17(-2.5e20), "-2.5e+20");
        assert_eq!(fmt_g17(123456.0), "123456");
        for v in [
            0.1,
            1.0 / 3.0,
            2.7e-4,
            9.999999999999999e-5,
            1e17,
            12345678901234567.0,
        ] {
            assert_eq!(fmt_g17(v).parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn packing_round_trip_is_exact() {
        let pk = Packing::random(50, 0.25e-3, 0.3e-3, 5, 0.3).unwrap();
        let text = packing_to_string(&pk);
        let back = packing_from_str(&text, "mem", 0.02).unwrap();
        assert_eq!(pk, back);
        assert!(packing_from_str("x\n", "mem", 0.02).is_err());
        let no_cell = text.replace("# cell", "# size");
        assert!(packing_from_str(&no_cell, "mem", 0.02)
            .unwrap_err()
            .to_string()
            .contains("cell"));
    }
}
