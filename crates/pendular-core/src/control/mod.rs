//! Control of the periodic cell: each axis is either strain-rate controlled or servoed
//! to a target normal stress, as YADE's `PeriTriaxController` or MercuryDPM's
//! stress-controlled periodic boundaries do.
//!
//! The controller reads a stress the engine supplies: the sum of all stress parts (the
//! contact part and the capillary part when a suction is set), so it targets the *total* stress.
//! Strain rates are `d ln(L_k) / dt` [1/s], positive in extension; stresses are
//! compression positive \[Pa\].
use crate::geometry::{Mat3, Vec3};
use crate::InvalidInput;

/// What drives one axis of the cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisControl {
    /// Imposed strain rate `d ln(L)/dt` [1/s] (negative: compression).
    StrainRate(f64),
    /// Target normal stress `sigma_kk` \[Pa\] (compression positive).
    Stress(f64),
}

/// Proportional-integral servo of the cell's strain rates on the supplied stress.
///
/// For a stress-controlled axis k, with the error `err = sigma_kk - target` \[Pa\]:
/// `eps_dot_k = err / (K_k tau) + i_k`, `i_k <- i_k + err dt / (K_k tau tau_i)`, the
/// sum clamped to `±max_strain_rate`. `K_k = (1/V) sum_pairs kn l_k^4 / |l|^2` \[Pa\] is the
/// affine stiffness of the packing along k (the stress change per unit strain if every
/// particle followed the cell), `tau = relaxation_steps dt` and `tau_i = 10 tau`.
/// The proportional part alone would leave a steady error `K tau eps_dot` whenever the
/// axis must keep moving (the lateral axes of a triaxial test); the integral part
/// removes it. For the linearised cell `d sigma/dt = -K_real (eps_dot - eps_dot_eq)` the
/// loop is second order with damping ratio `sqrt(10 K_real / K_k) / 2`: critically damped
/// for an affine response, still stable (damping ratio >= 0.5 for `K_real >= K_k / 10`)
/// for the softer relaxed packing. The integral is frozen while the output saturates
/// (no wind-up during fast compaction of a loose packing) and with no stiffness
/// (then the axis moves at the maximum rate toward the target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellController {
    /// Control of x, y, z.
    pub axes: [AxisControl; 3],
    /// Largest strain-rate magnitude a stress-controlled axis may take [1/s].
    pub max_strain_rate: f64,
    /// Servo time constant in time steps [-].
    pub relaxation_steps: f64,
    /// Current strain rates [1/s].
    pub rates: Vec3,
    /// Integral part of the servo per axis [1/s].
    pub integral: Vec3,
}

/// Integral time of the servo in units of its proportional time `tau`.
pub const INTEGRAL_TIME_RATIO: f64 = 10.0;

/// Default servo time constant in time steps: long enough that the stress, which
/// follows the strain within a few wave crossings of the cell, is not overshot.
pub const DEFAULT_RELAXATION_STEPS: f64 = 50.0;

impl CellController {
    /// A fixed cell (all rates zero).
    pub fn fixed(max_strain_rate: f64) -> Self {
        Self {
            axes: [AxisControl::StrainRate(0.0); 3],
            max_strain_rate,
            relaxation_steps: DEFAULT_RELAXATION_STEPS,
            rates: [0.0; 3],
            integral: [0.0; 3],
        }
    }

    /// Check an axis control: finite values; stress targets >= 0 (no tension target for
    /// a cohesionless packing's servo makes sense here).
    pub fn check(axis: usize, c: AxisControl) -> Result<(), InvalidInput> {
        match c {
            AxisControl::StrainRate(r) if !r.is_finite() => Err(InvalidInput::new(
                "strain_rate",
                format!("axis {axis}: is {r} 1/s; must be finite"),
            )),
            AxisControl::Stress(s) if !(s.is_finite() && s >= 0.0) => Err(InvalidInput::new(
                "stress",
                format!("axis {axis}: is {s} Pa; valid range >= 0, finite"),
            )),
            _ => Ok(()),
        }
    }

    /// New strain rates from the total stress \[Pa\] and the packing's affine stiffness
    /// per axis \[Pa\] (see the type's doc).
    pub fn update(&mut self, stress: &Mat3, stiffness: Vec3, dt: f64) -> Vec3 {
        for k in 0..3 {
            self.rates[k] = match self.axes[k] {
                AxisControl::StrainRate(r) => {
                    self.integral[k] = 0.0;
                    r
                }
                AxisControl::Stress(target) => {
                    let err = stress[k][k] - target;
                    let max = self.max_strain_rate;
                    if stiffness[k] > 0.0 {
                        let tau = self.relaxation_steps * dt;
                        let p = err / (stiffness[k] * tau);
                        let raw = p + self.integral[k];
                        if raw.abs() < max {
                            let di = err * dt / (stiffness[k] * tau * INTEGRAL_TIME_RATIO * tau);
                            self.integral[k] = (self.integral[k] + di).clamp(-max, max);
                        }
                        (p + self.integral[k]).clamp(-max, max)
                    } else {
                        self.integral[k] = 0.0;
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
