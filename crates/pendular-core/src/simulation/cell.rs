//! The general periodic cell in the simulation: its deformation `H' = (I + L dt) H`
//! each step, the flip (re-mapping to the equivalent, least tilted lattice) and the
//! six-component control ([`crate::control::cell::CellControl`]).
//!
//! Flip. The lattice of a cell is unchanged when an edge is replaced by itself plus or
//! minus a whole other edge (`a_j <- a_j - n a_i`, `H <- H M` with the unimodular
//! `M = I - n e_i e_j^T`); the reduced coordinates and image shifts then change by
//! `M^-1 = I + n e_i e_j^T` (`s_i <- s_i + n s_j`), so that every real position and every
//! pair's branch vector stays the same vector. A flip is due when some edge's tilt over
//! another, `t = a_j · a_i / |a_i|^2`, passes one half (the tilt of a simple shear `xy`
//! passing half the `x` edge, LAMMPS' criterion); `n = round(t)` brings it back within
//! `[-1/2, 1/2]`. The pair list is then rebuilt (histories matched on the transformed
//! shifts), so contacts and bridges go on unchanged.
use super::Simulation;
use crate::control::cell::CellControl;
use crate::control::AxisControl;
use crate::geometry::{dot, Mat3, PeriodicCell, Vec3};
use crate::neighbor::Pair;
use crate::InvalidInput;

/// Tilt `a_j . a_i / |a_i|^2` beyond which a flip is due (see the module doc).
pub const FLIP_TILT: f64 = 0.5;

/// Flips so far and whether they are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlipState {
    /// Whether the cell is flipped when a tilt passes [`FLIP_TILT`] (default on).
    pub enabled: bool,
    /// Number of flips so far.
    pub count: u64,
}

impl Default for FlipState {
    fn default() -> Self {
        Self {
            enabled: true,
            count: 0,
        }
    }
}

/// The cell after one step of the velocity gradient `l` [1/s]. A diagonal `L` (the
/// orthorhombic engine's axial rates): `H' = (I + L dt) H`, first order as the
/// integration, `L_k (1 + L_kk dt)` bit for bit as before. Any other `L`: the Cayley
/// (implicit midpoint) step `H' = (I - L dt/2)^-1 (I + L dt/2) H`, second order, an
/// exact rotation for an antisymmetric `L` (objectivity: a spinning cell keeps its
/// shape to rounding) and `(I + L dt) H` for a simple shear (`L^2 = 0`).
pub(crate) fn deformed(cell: &PeriodicCell, l: &Mat3, dt: f64) -> PeriodicCell {
    if crate::geometry::is_diagonal(l) {
        let mut h = cell.h;
        for (a, row) in h.iter_mut().enumerate() {
            let f = 1.0 + l[a][a] * dt;
            for v in row.iter_mut() {
                *v *= f;
            }
        }
        return PeriodicCell::from_matrix_unchecked(h);
    }
    // H' = H + (I - L dt/2)^-1 (L dt H): the same map as the Cayley form, with the
    // rounding in the small increment (not in H itself), so that a long rotation keeps
    // the cell's shape to a few ulps instead of drifting by an ulp a step.
    let mut minus = [[0.0; 3]; 3];
    let mut ldt = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            let id = if a == b { 1.0 } else { 0.0 };
            ldt[a][b] = l[a][b] * dt;
            minus[a][b] = id - 0.5 * ldt[a][b];
        }
    }
    let rhs = crate::geometry::mat_mul(&ldt, &cell.h);
    let m = PeriodicCell::from_matrix_unchecked(minus);
    let mut h = cell.h;
    for k in 0..3 {
        let inc = m.solve([rhs[0][k], rhs[1][k], rhs[2][k]]);
        for a in 0..3 {
            h[a][k] += inc[a];
        }
    }
    PeriodicCell::from_matrix_unchecked(h)
}

/// Whether a cell matrix is usable: finite entries and a positive volume.
pub(crate) fn valid(cell: &PeriodicCell) -> bool {
    cell.h.iter().flatten().all(|v| v.is_finite()) && cell.volume() > 0.0
}

/// The flip due on `h`, if any: `(i, j, n)` for `a_j <- a_j - n a_i`, the largest tilt
/// first.
fn due_flip(h: &Mat3) -> Option<(usize, usize, i32)> {
    let edge = |k: usize| -> Vec3 { [h[0][k], h[1][k], h[2][k]] };
    let mut best: Option<(usize, usize, f64)> = None;
    for i in 0..3 {
        let ai = edge(i);
        let a2 = dot(ai, ai);
        for j in 0..3 {
            if i == j {
                continue;
            }
            let t = dot(edge(j), ai) / a2;
            if t.abs() > FLIP_TILT && best.is_none_or(|b| t.abs() > b.2.abs()) {
                best = Some((i, j, t));
            }
        }
    }
    best.map(|(i, j, t)| (i, j, t.round() as i32))
}

impl Simulation {
    /// Flip the cell if a tilt passed [`FLIP_TILT`] (and flips are enabled): re-map it,
    /// its reduced positions, the reference of the neighbour list and the pairs' shifts
    /// (see the module doc). Returns whether it flipped; the caller then rebuilds the
    /// neighbour list.
    pub(crate) fn flip_if_due(&mut self) -> bool {
        if !self.flips.enabled {
            return false;
        }
        let mut flipped = false;
        // Each flip shortens an edge, so this ends; 8 rounds are more than a step needs.
        for _ in 0..8 {
            let Some((i, j, n)) = due_flip(&self.cell.h) else {
                break;
            };
            self.apply_flip(i, j, n);
            flipped = true;
        }
        if flipped {
            self.flips.count += 1;
        }
        flipped
    }

    fn apply_flip(&mut self, i: usize, j: usize, n: i32) {
        let nf = n as f64;
        let mut h = self.cell.h;
        for row in h.iter_mut() {
            row[j] -= nf * row[i];
        }
        self.cell = PeriodicCell::from_matrix_unchecked(h);
        let mut hr = self.nl.ref_cell.h;
        for row in hr.iter_mut() {
            row[j] -= nf * row[i];
        }
        self.nl.ref_cell = PeriodicCell::from_matrix_unchecked(hr);
        for s in self.p.pos.iter_mut() {
            s[i] += nf * s[j];
        }
        for s in self.nl.ref_positions.iter_mut() {
            s[i] += nf * s[j];
        }
        for p in self.nl.pairs.iter_mut() {
            let mut sh = p.shift();
            sh[i] += n * sh[j];
            // A listed pair is within a few radii: its new shift is small (checked).
            *p = Pair::new(p.i, p.j, sh);
        }
    }

    /// The cell matrix `H` \[m\] (columns = edge vectors).
    pub fn cell_matrix(&self) -> Mat3 {
        self.cell.h
    }

    /// Whether the cell is orthorhombic (diagonal `H`).
    pub fn cell_is_orthorhombic(&self) -> bool {
        self.cell.is_orthorhombic()
    }

    /// The current velocity gradient of the cell `L` [1/s] (`H' = L H`).
    pub fn velocity_gradient(&self) -> Mat3 {
        self.control.velocity_gradient()
    }

    /// Turn the flips on or off (on by default). Off, a simple shear goes on in an ever
    /// more tilted cell (the neighbour grid coarsens with its widths, and the cutoff may
    /// end up reaching the smallest width: then the run stops).
    pub fn set_flips_enabled(&mut self, on: bool) {
        self.flips.enabled = on;
    }

    /// Whether flips are on.
    pub fn flips_enabled(&self) -> bool {
        self.flips.enabled
    }

    /// Number of flips so far.
    pub fn flip_count(&self) -> u64 {
        self.flips.count
    }

    /// Set the control of all six components, the spin and (when given) the bound on
    /// the servoed components' rates; errors name the field (see
    /// [`CellControl::check`]). The servo's integral parts restart from zero; imposed
    /// rates apply at once (in [`Self::velocity_gradient`]).
    pub fn set_cell_control(&mut self, c: &CellControl) -> Result<(), InvalidInput> {
        c.check()?;
        if let Some(m) = c.max_strain_rate {
            self.set_max_strain_rate(m)?;
        }
        self.control.components = c.components;
        self.control.spin = c.spin;
        self.control.integral = [0.0; 6];
        // Imposed rates apply now (the velocity gradient reads them); servoed components
        // keep their current rate until the next step's update.
        for (k, comp) in c.components.iter().enumerate() {
            if let AxisControl::StrainRate(r) = comp {
                self.control.rates[k] = *r;
            }
        }
        Ok(())
    }

    /// The current control as a [`CellControl`] (with the current rate bound).
    pub fn cell_control(&self) -> CellControl {
        CellControl {
            components: self.control.components,
            spin: self.control.spin,
            max_strain_rate: Some(self.control.max_strain_rate),
        }
    }

    /// Replace the cell by the one of matrix `h` \[m\], moving every particle affinely
    /// (reduced coordinates kept) and rebuilding the neighbour list (histories carried
    /// over, forces re-evaluated). Refused when `h` is not a valid cell or the neighbour
    /// cutoff reaches one of its widths.
    pub fn set_cell_matrix(&mut self, h: Mat3) -> Result<(), InvalidInput> {
        let cell = PeriodicCell::from_matrix(h)?;
        let old = self.cell;
        self.cell = cell;
        if let Err(e) = self.check_cutoff("cell") {
            self.cell = old;
            return Err(e);
        }
        self.nl.ref_positions.clear();
        self.in_pool(|s| {
            s.rebuild();
            s.compute_forces(&super::team::Team::serial());
        });
        Ok(())
    }

    /// The progress record of a stage (for a path driven from outside the core, e.g. the
    /// Python paths): step, mean stress, void ratio, unbalanced force, friction, and the
    /// fraction done in [0, 1] (negative: unknown).
    pub fn progress_record<'a>(
        &self,
        stage: &'a str,
        fraction: f64,
    ) -> super::experiments::Progress<'a> {
        self.progress(stage, fraction)
    }

    /// The quasi-static strain rate \[1/s\] of an inertial number at a stress \[Pa\]:
    /// `I / (d_mean sqrt(rho / stress))` with the dynamic density (density scaling in),
    /// as the triaxial's default rate.
    pub fn quasi_static_rate(
        &self,
        inertial_number: f64,
        stress: f64,
    ) -> Result<f64, InvalidInput> {
        if !(inertial_number.is_finite() && inertial_number > 0.0 && inertial_number < 1.0) {
            return Err(InvalidInput::new(
                "inertial_number",
                format!("is {inertial_number}; valid range (0, 1)"),
            ));
        }
        if !(stress.is_finite() && stress > 0.0) {
            return Err(InvalidInput::new(
                "stress",
                format!("is {stress} Pa; valid range > 0, finite (give a rate instead)"),
            ));
        }
        Ok(super::quasi_static_strain_rate(
            inertial_number,
            self.d_mean(),
            self.material.density * self.opts.density_scaling,
            stress,
        ))
    }

    /// Set the angular velocities \[rad/s\] (user order).
    pub fn set_angular_velocities(&mut self, w: &[Vec3]) -> Result<(), InvalidInput> {
        if w.len() != self.len() || !w.iter().flatten().all(|x| x.is_finite()) {
            return Err(InvalidInput::new(
                "angular_velocities",
                format!("need {} finite 3-vectors [rad/s]", self.len()),
            ));
        }
        for (k, &id) in self.p.ids.iter().enumerate() {
            self.p.angvel[k] = w[id as usize];
        }
        Ok(())
    }

    /// Whether some component is servoed on a stress target.
    pub fn cell_is_servoed(&self) -> bool {
        self.control
            .components
            .iter()
            .any(|c| matches!(c, AxisControl::Stress(_)))
    }
}
