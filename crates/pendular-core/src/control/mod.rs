//! Control of the periodic cell: each of the six independent components of the strain
//! rate (xx, yy, zz, yz, zx, xy) is either imposed or servoed to a target component of
//! the total stress, as YADE's `Peri3dController` (and, for the normal components only,
//! `PeriTriaxController` or MercuryDPM's stress-controlled periodic boundaries) do.
//!
//! The controller reads a stress the engine supplies: the sum of all stress parts (the
//! contact part and the capillary part when a suction is set), so it targets the *total*
//! stress. Strain rates are the components `D_ab` of the rate of deformation (the
//! symmetric part of the velocity gradient `L`) [1/s], positive in extension
//! (`D_kk = d ln(L_k) / dt` for an orthorhombic cell; `D_xy` is half the engineering shear
//! rate); stresses are compression positive \[Pa\]. The antisymmetric part of `L` (the
//! spin `W`) is imposed ([`CellController::spin`], zero by default: rotation-free), so
//! `L = D + W`. See [`cell`] for the user-facing description of a control and
//! `docs/theory/periodic_cell.md`.
pub mod cell;

use crate::geometry::{Mat3, Vec3};
use crate::InvalidInput;

/// The six independent components in their order (Voigt's: xx, yy, zz, yz, zx, xy), as
/// `(row, column)` index pairs.
pub const COMPONENTS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (2, 0), (0, 1)];
/// Names of the six components, in [`COMPONENTS`] order.
pub const COMPONENT_NAMES: [&str; 6] = ["xx", "yy", "zz", "yz", "zx", "xy"];

/// What drives one component of the cell's deformation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisControl {
    /// Imposed strain rate `D_ab` [1/s] (negative normal rate: compression).
    StrainRate(f64),
    /// Target stress `sigma_ab` \[Pa\] (compression positive).
    Stress(f64),
}

/// Proportional-integral servo of the cell's strain rates on the supplied stress.
///
/// For a stress-controlled component c = (a, b), with the error `err = sigma_ab - target`
/// \[Pa\] (`sigma_ab` the symmetric part for a shear component):
/// `D_c = err / (K_c tau) + i_c`, `i_c <- i_c + err dt / (K_c tau tau_i)`, the sum
/// clamped to `±max_strain_rate`. `K_c` \[Pa\] is the affine stiffness of the packing for
/// that component (the stress change per unit strain if every particle followed the cell):
/// `(1/V) sum_pairs kn l_a^4 / |l|^2` for a normal component, `(2/V) sum kn l_a^2 l_b^2 /
/// |l|^2` for a shear one (a strain `D_ab = D_ba = e` stretches a pair by
/// `2 e n_a n_b |l|`; summed by the pair passes only while a shear component is
/// servoed, the isotropic-fabric value `(2/3) sqrt(K_aa K_bb)` standing in for the first
/// step), with `tau = relaxation_steps dt` and `tau_i = 10 tau`.
/// The proportional part alone would leave a steady error `K tau eps_dot` whenever the
/// component must keep moving (the lateral axes of a triaxial test); the integral part
/// removes it. For the linearised cell `d sigma/dt = -K_real (eps_dot - eps_dot_eq)` the
/// loop is second order with damping ratio `sqrt(10 K_real / K_c) / 2`: critically damped
/// for an affine response, still stable (damping ratio >= 0.5 for `K_real >= K_c / 10`)
/// for the softer relaxed packing. The integral is frozen while the output saturates
/// (no wind-up during fast compaction of a loose packing) and with no stiffness
/// (then the component moves at the maximum rate toward the target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellController {
    /// Control of xx, yy, zz, yz, zx, xy ([`COMPONENTS`]).
    pub components: [AxisControl; 6],
    /// Imposed spin `(W_yz, W_zx, W_xy)` [1/s]: the antisymmetric part of the velocity
    /// gradient, `L_ab = D_ab + W_ab`, `L_ba = D_ab - W_ab` (zero: rotation-free).
    pub spin: Vec3,
    /// Largest strain-rate magnitude a stress-controlled component may take [1/s].
    pub max_strain_rate: f64,
    /// Servo time constant in time steps [-].
    pub relaxation_steps: f64,
    /// Current strain rates `D_c` [1/s], [`COMPONENTS`] order.
    pub rates: [f64; 6],
    /// Integral part of the servo per component [1/s].
    pub integral: [f64; 6],
}

/// Integral time of the servo in units of its proportional time `tau`.
pub const INTEGRAL_TIME_RATIO: f64 = 10.0;

/// Default servo time constant in time steps: long enough that the stress, which
/// follows the strain within a few wave crossings of the cell, is not overshot.
pub const DEFAULT_RELAXATION_STEPS: f64 = 50.0;

impl CellController {
    /// A fixed cell (all rates zero, no spin).
    pub fn fixed(max_strain_rate: f64) -> Self {
        Self {
            components: [AxisControl::StrainRate(0.0); 6],
            spin: [0.0; 3],
            max_strain_rate,
            relaxation_steps: DEFAULT_RELAXATION_STEPS,
            rates: [0.0; 6],
            integral: [0.0; 6],
        }
    }

    /// The controls of the three normal components (xx, yy, zz).
    pub fn axes(&self) -> [AxisControl; 3] {
        [self.components[0], self.components[1], self.components[2]]
    }

    /// Whether nothing drives the cell (every component at a zero strain rate, no spin).
    pub fn is_fixed(&self) -> bool {
        self.components
            .iter()
            .all(|c| *c == AxisControl::StrainRate(0.0))
            && self.spin == [0.0; 3]
    }

    /// Check a component control (`component` in [`COMPONENTS`] order): finite values;
    /// normal stress targets >= 0 (no tension target for a cohesionless packing's servo
    /// makes sense here); shear stress targets of either sign.
    pub fn check(component: usize, c: AxisControl) -> Result<(), InvalidInput> {
        let name = COMPONENT_NAMES.get(component).copied().unwrap_or("?");
        match c {
            AxisControl::StrainRate(r) if !r.is_finite() => Err(InvalidInput::new(
                "strain_rate",
                format!("component {name}: is {r} 1/s; must be finite"),
            )),
            AxisControl::Stress(s) if component < 3 && !(s.is_finite() && s >= 0.0) => {
                Err(InvalidInput::new(
                    "stress",
                    format!("component {name}: is {s} Pa; valid range >= 0, finite"),
                ))
            }
            AxisControl::Stress(s) if !s.is_finite() => Err(InvalidInput::new(
                "stress",
                format!("component {name}: is {s} Pa; must be finite"),
            )),
            _ => Ok(()),
        }
    }

    /// Whether some shear component (yz, zx, xy) is servoed on a stress target (then the
    /// pair passes sum its affine stiffness).
    pub fn shear_servoed(&self) -> bool {
        self.components[3..]
            .iter()
            .any(|c| matches!(c, AxisControl::Stress(_)))
    }

    /// The velocity gradient `L = D + W` [1/s] of the current rates and spin.
    pub fn velocity_gradient(&self) -> Mat3 {
        velocity_gradient(&self.rates, self.spin)
    }

    /// New strain rates from the total stress \[Pa\] and the packing's affine stiffness
    /// per component \[Pa\] (see the type's doc).
    pub fn update(&mut self, stress: &Mat3, stiffness: &[f64; 6], dt: f64) -> [f64; 6] {
        for (c, &(a, b)) in COMPONENTS.iter().enumerate() {
            self.rates[c] = match self.components[c] {
                AxisControl::StrainRate(r) => {
                    self.integral[c] = 0.0;
                    r
                }
                AxisControl::Stress(target) => {
                    let s = if a == b {
                        stress[a][a]
                    } else {
                        0.5 * (stress[a][b] + stress[b][a])
                    };
                    let err = s - target;
                    let max = self.max_strain_rate;
                    // A shear servo switched on since the last pass has no stiffness sum
                    // yet: the isotropic-fabric value (2/3) sqrt(K_aa K_bb) stands in.
                    let k_c = if a != b && stiffness[c] == 0.0 {
                        2.0 / 3.0 * (stiffness[a] * stiffness[b]).sqrt()
                    } else {
                        stiffness[c]
                    };
                    if k_c > 0.0 {
                        let tau = self.relaxation_steps * dt;
                        let p = err / (k_c * tau);
                        let raw = p + self.integral[c];
                        if raw.abs() < max {
                            let di = err * dt / (k_c * tau * INTEGRAL_TIME_RATIO * tau);
                            self.integral[c] = (self.integral[c] + di).clamp(-max, max);
                        }
                        (p + self.integral[c]).clamp(-max, max)
                    } else {
                        self.integral[c] = 0.0;
                        if err > 0.0 {
                            max
                        } else {
                            -max
                        }
                    }
                }
            };
        }
        self.rates
    }
}

/// `L = D + W` [1/s] from the six strain-rate components `d` ([`COMPONENTS`] order) and
/// the spin `(W_yz, W_zx, W_xy)`.
pub fn velocity_gradient(d: &[f64; 6], spin: Vec3) -> Mat3 {
    let mut l = [[0.0; 3]; 3];
    for (c, &(a, b)) in COMPONENTS.iter().enumerate() {
        if a == b {
            l[a][a] = d[c];
        } else {
            let w = spin[c - 3];
            l[a][b] = d[c] + w;
            l[b][a] = d[c] - w;
        }
    }
    l
}
