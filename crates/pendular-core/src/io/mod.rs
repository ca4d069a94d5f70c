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
//! Lines starting with `#` are comments; the first line must be `# pendular-packing v1`;
//! `# cell` gives the periodic box edges in m (box from 0 to L on each axis); other
//! `# key value` lines are ignored. One sphere a line: centre in m, radius in m, printed
//! with `%.17g` (exact round trip). Blank lines are ignored.
//!
//! # State file, `pendular-state` version 1
//! Little-endian binary: the 16-byte magic `PENDULAR-STATE\n\0`, a `u32` version (1),
//! then in order: counts (`u64` particles, pairs, laws); cell edges (3 `f64`, m); the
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
//! Saving everything the next step reads makes a resumed run bit-identical.

pub mod table_cache;
use crate::contact::{Material, PairForce};
use crate::control::AxisControl;
use crate::geometry::Vec3;
use crate::neighbor::Pair;
use crate::packing::Packing;
use crate::simulation::{PairPart, SimOptions, Simulation};
use crate::InvalidInput;
use std::io::Write;
use std::path::Path;

/// Magic first line of a packing file.
pub const PACKING_MAGIC: &str = "# pendular-packing v1";
/// Column line of a packing file.
pub const PACKING_COLUMNS: &str = "x_m,y_m,z_m,radius_m";
const STATE_MAGIC: &[u8; 16] = b"PENDULAR-STATE\n\0";
/// Version of the state file format written by this build.
pub const STATE_VERSION: u32 = 1;

fn io_err(path: &Path, e: impl std::fmt::Display) -> InvalidInput {
    InvalidInput::new("path", format!("{}: {e}", path.display()))
}

/// Write `bytes` to `path` atomically: a temporary file beside it, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), InvalidInput> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| io_err(path, "not a file name"))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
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
        return Err(io_err(path, e));
    }
    Ok(())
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
pub fn save_packing(p: &Packing, path: &Path) -> Result<(), InvalidInput> {
    write_atomic(path, packing_to_string(p).as_bytes())
}

/// Parse the text of a packing file and validate the packing (overlap tolerance as in
/// [`Packing::from_arrays`]). `what` names the source in error messages.
pub fn packing_from_str(
    text: &str,
    what: &str,
    overlap_tolerance: f64,
) -> Result<Packing, InvalidInput> {
    let bad =
        |line: usize, msg: String| InvalidInput::new("path", format!("{what}, line {line}: {msg}"));
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l)) if l.trim() == PACKING_MAGIC => {}
        Some((_, l)) => {
            return Err(bad(
                1,
                format!("first line is '{l}'; expected '{PACKING_MAGIC}'"),
            ))
        }
        None => return Err(bad(1, "empty file".into())),
    }
    let mut cell: Option<Vec3> = None;
    let mut columns = false;
    let mut centers = Vec::new();
    let mut radii = Vec::new();
    for (k, raw) in lines {
        let line = raw.trim();
        let no = k + 1;
        if line.is_empty() {
            continue;
        }
        if let Some(c) = line.strip_prefix('#') {
            let mut it = c.split_whitespace();
            if it.next() == Some("cell") {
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
                cell = Some([v[0], v[1], v[2]]);
            }
            continue;
        }
        if !columns {
            if line.replace(' ', "") != PACKING_COLUMNS {
                return Err(bad(
                    no,
                    format!("expected the column line '{PACKING_COLUMNS}', found '{line}'"),
                ));
            }
            columns = true;
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| bad(no, format!("{e}")))?;
        if v.len() != 4 {
            return Err(bad(
                no,
                format!("expected 4 values x,y,z,radius, found {}", v.len()),
            ));
        }
        centers.push([v[0], v[1], v[2]]);
        radii.push(v[3]);
    }
    let cell = cell
        .ok_or_else(|| InvalidInput::new("path", format!("{what}: no '# cell Lx Ly Lz' line")))?;
    Packing::from_arrays(centers, radii, cell, overlap_tolerance)
}

/// Load a packing file.
pub fn load_packing(path: &Path, overlap_tolerance: f64) -> Result<Packing, InvalidInput> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    packing_from_str(&text, &path.display().to_string(), overlap_tolerance)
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
    fn take(&mut self, n: usize) -> Result<&'a [u8], InvalidInput> {
        if self.at + n > self.b.len() {
            return Err(InvalidInput::new("path", "state file is truncated"));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, InvalidInput> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, InvalidInput> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn i32(&mut self) -> Result<i32, InvalidInput> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, InvalidInput> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f(&mut self) -> Result<f64, InvalidInput> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn count(&mut self, per_item: usize) -> Result<usize, InvalidInput> {
        let n = self.u64()? as usize;
        if n.saturating_mul(per_item) > self.b.len() {
            return Err(InvalidInput::new(
                "path",
                "state file is corrupt (count larger than the file)",
            ));
        }
        Ok(n)
    }
    fn fs(&mut self, n: usize) -> Result<Vec<f64>, InvalidInput> {
        (0..n).map(|_| self.f()).collect()
    }
    fn v3(&mut self) -> Result<Vec3, InvalidInput> {
        Ok([self.f()?, self.f()?, self.f()?])
    }
    fn v3s(&mut self, n: usize) -> Result<Vec<Vec3>, InvalidInput> {
        (0..n).map(|_| self.v3()).collect()
    }
}

fn write_part(w: &mut W, part: &dyn PairPart, ctx: &crate::simulation::PassContext<'_>) {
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
    w.fs(&part.stiffness());
}

/// The whole simulation state as bytes (format in the module doc).
pub fn state_to_bytes(sim: &Simulation) -> Vec<u8> {
    let mut w = W(Vec::new());
    w.0.extend_from_slice(STATE_MAGIC);
    w.u32(STATE_VERSION);
    let n = sim.p.radius.len();
    w.u64(n as u64);
    w.u64(sim.nl.pairs.len() as u64);
    w.u64(1 + sim.extras.len() as u64);
    w.fs(&sim.cell.lengths);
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
    for a in sim.control.axes {
        match a {
            AxisControl::StrainRate(r) => {
                w.u8(0);
                w.f(r)
            }
            AxisControl::Stress(s) => {
                w.u8(1);
                w.f(s)
            }
        }
    }
    w.fs(&[sim.control.max_strain_rate, sim.control.relaxation_steps]);
    w.fs(&sim.control.rates);
    w.fs(&sim.control.integral);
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
    w.fs(&sim.nl.ref_lengths);
    w.v3s(&sim.nl.ref_positions);
    for p in &sim.nl.pairs {
        w.u32(p.i);
        w.u32(p.j);
        for s in p.shift() {
            w.i32(s);
        }
    }
    let ctx = sim.context();
    write_part(&mut w, &sim.contact, &ctx);
    for e in &sim.extras {
        write_part(&mut w, e.as_ref(), &ctx);
    }
    w.0.extend_from_slice(b"END\n");
    w.0
}

/// Save the whole simulation state to `path` (atomically).
pub fn save_state(sim: &Simulation, path: &Path) -> Result<(), InvalidInput> {
    write_atomic(path, &state_to_bytes(sim))
}

/// Builds an extra pair law from its name and parameters when a state is loaded;
/// returns `None` for names it does not know.
pub type PartFactory<'a> = &'a dyn Fn(&str, &[f64]) -> Option<Box<dyn PairPart>>;

/// Rebuild a simulation from state bytes. Extra pair laws (beyond the contact law) are
/// made by `factory`; an unknown law is an error naming it.
pub fn state_from_bytes(
    bytes: &[u8],
    factory: PartFactory<'_>,
    threads: Option<usize>,
) -> Result<Simulation, InvalidInput> {
    let mut r = R { b: bytes, at: 0 };
    if r.take(16)? != STATE_MAGIC {
        return Err(InvalidInput::new(
            "path",
            "not a pendular state file (bad magic)",
        ));
    }
    let version = r.u32()?;
    if version != STATE_VERSION {
        return Err(InvalidInput::new(
            "path",
            format!("state file version {version}; this build reads version {STATE_VERSION}"),
        ));
    }
    let n = r.count(8)?;
    let np = r.count(8)?;
    let nparts = r.count(8)?;
    let cell = r.v3()?;
    let (kn_over_d, kt_over_kn, friction_deg, density) = (r.f()?, r.f()?, r.f()?, r.f()?);
    let material = Material::new(kn_over_d, kt_over_kn, friction_deg, density)?;
    let damping = r.f()?;
    let dt_safety = r.f()?;
    let has_dt = r.u8()? != 0;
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
    let dt = r.f()?;
    let step = r.u64()?;
    let time = r.f()?;
    let mut axes = [AxisControl::StrainRate(0.0); 3];
    for a in axes.iter_mut() {
        let kind = r.u8()?;
        let v = r.f()?;
        *a = match kind {
            0 => AxisControl::StrainRate(v),
            1 => AxisControl::Stress(v),
            k => {
                return Err(InvalidInput::new(
                    "path",
                    format!("state file: unknown axis control kind {k}"),
                ))
            }
        };
    }
    let max_rate = r.f()?;
    let relax = r.f()?;
    let rates = r.v3()?;
    let integral = r.v3()?;
    let ids: Vec<u32> = (0..n).map(|_| r.u32()).collect::<Result<_, _>>()?;
    let radius = r.fs(n)?;
    let mass = r.fs(n)?;
    let inertia = r.fs(n)?;
    let pos = r.v3s(n)?;
    let vel = r.v3s(n)?;
    let angvel = r.v3s(n)?;
    let force = r.v3s(n)?;
    let torque = r.v3s(n)?;
    let nl_skin = r.f()?;
    let max_cutoff = r.f()?;
    let builds = r.u64()?;
    let ref_lengths = r.v3()?;
    let ref_positions = r.v3s(n)?;
    let mut pairs = Vec::with_capacity(np);
    for _ in 0..np {
        let i = r.u32()?;
        let j = r.u32()?;
        let shift = [r.i32()?, r.i32()?, r.i32()?];
        if i as usize >= n || j as usize >= n {
            return Err(InvalidInput::new(
                "path",
                "state file is corrupt (pair index out of range)",
            ));
        }
        if shift.iter().any(|s| i8::try_from(*s).is_err()) {
            return Err(InvalidInput::new(
                "path",
                "state file is corrupt (pair image shift beyond +-127 cell edges)",
            ));
        }
        pairs.push(Pair::new(i, j, shift));
    }
    // Build a simulation shell from the stored packing, then overwrite its state.
    let centers: Vec<Vec3> = (0..n)
        .map(|k| std::array::from_fn(|a| pos[k][a].rem_euclid(1.0) * cell[a]))
        .collect();
    let pk = Packing {
        centers,
        radii: radius.clone(),
        cell,
    };
    let mut sim = Simulation::new(&pk, material, opts)?;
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
    sim.cell.lengths = cell;
    sim.control.axes = axes;
    sim.control.max_strain_rate = max_rate;
    sim.control.relaxation_steps = relax;
    sim.control.rates = rates;
    sim.control.integral = integral;
    sim.nl.skin = nl_skin;
    // Installed as at its build (reference positions and edges), so the slab schedule,
    // hence the order of every force sum, is the one the saved run had.
    let ref_cell = crate::geometry::PeriodicCell::new(ref_lengths)?;
    sim.nl
        .install(pairs, n, &ref_positions, &ref_cell, max_cutoff);
    sim.nl.builds = builds;
    sim.extras.clear();
    for k in 0..nparts {
        let len = r.u32()? as usize;
        let name = String::from_utf8(r.take(len)?.to_vec())
            .map_err(|_| InvalidInput::new("path", "state file: bad law name"))?;
        let npar = r.count(8)?;
        let params = r.fs(npar)?;
        let hlen = r.count(1)?;
        let hist = r.fs(np * hlen)?;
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
        let stiff = r.v3()?;
        if k == 0 {
            if name != "contact" || params.len() != 3 {
                return Err(InvalidInput::new(
                    "path",
                    format!("state file: first law is '{name}', expected 'contact'"),
                ));
            }
            sim.contact.law.kn_over_d = params[0];
            sim.contact.law.kt_over_kn = params[1];
            sim.contact.law.tan_phi = params[2];
            sim.contact.restore(&hist, forces, stress, stiff)?;
        } else {
            let mut part = factory(&name, &params).ok_or_else(|| {
                InvalidInput::new("path", format!("state file has pair law '{name}', which this loader cannot build; pass a factory that knows it"))
            })?;
            if part.history_len() != hlen {
                return Err(InvalidInput::new(
                    "path",
                    format!(
                        "state file: law '{name}' has {hlen} values per history, this build {}",
                        part.history_len()
                    ),
                ));
            }
            part.restore(&hist, forces, stress, stiff)?;
            sim.extras.push(part);
        }
    }
    if r.take(4)? != b"END\n" {
        return Err(InvalidInput::new(
            "path",
            "state file is corrupt (no end marker)",
        ));
    }
    Ok(sim)
}

/// Load a simulation state saved by [`save_state`].
pub fn load_state(
    path: &Path,
    factory: PartFactory<'_>,
    threads: Option<usize>,
) -> Result<Simulation, InvalidInput> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    state_from_bytes(&bytes, factory, threads)
}

/// A factory that knows no extra law (dry simulations).
pub fn no_extra_laws(_name: &str, _params: &[f64]) -> Option<Box<dyn PairPart>> {
    None
}

impl Simulation {
    /// Save the whole state (atomically); see [`crate::io`] for the format.
    pub fn save(&self, path: &Path) -> Result<(), InvalidInput> {
        save_state(self, path)
    }
    /// Load a dry state (contact law only); use [`load_state`] with a factory for more laws.
    pub fn load(path: &Path) -> Result<Self, InvalidInput> {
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
            .message
            .contains("cell"));
    }
}
