//! Time integration: leapfrog (velocity Verlet in kick-drift form) for translations and
//! rotations, Cundall's local non-viscous damping, and the critical time step.
//!
//! Velocities are *fluctuating* velocities: the affine velocity field of the deforming
//! cell is carried by the reduced coordinates (see [`crate::geometry`]), so a particle at
//! rest relative to the mean deformation has zero velocity here.
use crate::geometry::{PeriodicCell, Vec3};

/// Default Cundall local damping coefficient (YADE's default; 0.2).
pub const DEFAULT_DAMPING: f64 = 0.2;

/// Default safety factor on the critical time step. For one mass on one spring the
/// leapfrog limit is `2 sqrt(m/k)`; a particle in a dense packing feels about six
/// contacts (twice `kn` per direction) and tangential springs, which lowers the limit to
/// about `sqrt(m/kn)`. 0.3 of `sqrt(m_min / kn_max)` keeps a margin of about 3.
pub const DEFAULT_DT_SAFETY: f64 = 0.3;

/// Time step `dt = safety sqrt(m_min / kn_max)` \[s\] from the smallest mass \[kg\] and
/// the largest pair normal stiffness [N/m].
///
/// ```
/// let dt = pendular_core::integrate::time_step(2.0e-8, 3000.0, 0.3);
/// assert!((dt - 0.3 * (2.0e-8f64 / 3000.0).sqrt()).abs() < 1e-20);
/// ```
pub fn time_step(m_min: f64, kn_max: f64, safety: f64) -> f64 {
    safety * (m_min / kn_max).sqrt()
}

/// `sign(x)` in {-1, 0, 1} (0 for 0 and NaN), without branches: the sign of a mid-step
/// velocity is as good as random, and mispredicted branches cost more than the
/// integration itself.
#[inline(always)]
fn sign(x: f64) -> f64 {
    (x > 0.0) as u8 as f64 - (x < 0.0) as u8 as f64
}

/// Cundall's local non-viscous damping of an acceleration [m/s² or rad/s²], component by
/// component: `a_k <- a_k - lambda |a_k| sign(v_k + a_k dt / 2)`, with the velocity taken
/// at mid-step (YADE `NewtonIntegrator`, second-order form). For a linear spring it
/// stiffens loading by `(1 + lambda)` and softens unloading by `(1 - lambda)`, so a
/// head-on impact of two equal spheres has restitution `sqrt((1 - lambda) / (1 + lambda))`.
#[inline(always)]
pub fn cundall_damp(a: Vec3, v: Vec3, dt: f64, lambda: f64) -> Vec3 {
    let mut out = a;
    for k in 0..3 {
        out[k] -= lambda * a[k].abs() * sign(v[k] + 0.5 * dt * a[k]);
    }
    out
}

/// One kick-drift of one particle: `v += a dt` (damped), `s += H^-1 (v dt)` with `H` the
/// cell after this step's deformation (`s_k += v_k dt / L_k` in an orthorhombic cell, the
/// same bits); likewise `w += alpha dt`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn leapfrog(
    s: &mut Vec3,
    v: &mut Vec3,
    w: &mut Vec3,
    force: Vec3,
    torque: Vec3,
    inv_mass: f64,
    inv_inertia: f64,
    cell: &PeriodicCell,
    dt: f64,
    lambda: f64,
) {
    let a = cundall_damp(
        [
            force[0] * inv_mass,
            force[1] * inv_mass,
            force[2] * inv_mass,
        ],
        *v,
        dt,
        lambda,
    );
    let al = cundall_damp(
        [
            torque[0] * inv_inertia,
            torque[1] * inv_inertia,
            torque[2] * inv_inertia,
        ],
        *w,
        dt,
        lambda,
    );
    for k in 0..3 {
        v[k] += a[k] * dt;
        w[k] += al[k] * dt;
    }
    let ds = cell.solve([v[0] * dt, v[1] * dt, v[2] * dt]);
    for k in 0..3 {
        s[k] += ds[k];
    }
}
