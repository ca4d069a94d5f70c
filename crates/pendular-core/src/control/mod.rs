//! Control of the periodic cell: each axis is either strain-rate controlled or servoed
//! to a target normal stress, as YADE's `PeriTriaxController` or MercuryDPM's
//! stress-controlled periodic boundaries do.
//!
//! The controller reads a stress the engine supplies: the sum of all stress parts (today
//! the contact part; later capillary too), so it targets the *total* stress.
//! Strain rates are `d ln(L_k) / dt` [1/s], positive in extension; stresses are
//! compression positive [Pa].
use crate::geometry::{Mat3, Vec3};
use crate::InvalidInput;

/// What drives one axis of the cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisControl {
    /// Imposed strain rate `d ln(L)/dt` [1/s] (negative: compression).
    StrainRate(f64),
    /// Target normal stress `sigma_kk` [Pa] (compression positive).
    Stress(f64),
}

/// Proportional servo of the cell's strain rates on the supplied stress.
///
/// For a stress-controlled axis k the rate is
/// `eps_dot_k = (sigma_kk - target) / (K_k tau)`, clamped to `±max_strain_rate`, where
/// `K_k = (1/V) sum_pairs kn l_k^4 / |l|^2` [Pa] is the affine stiffness of the packing
/// along k (the stress change per unit strain if every particle followed the cell) and
/// `tau = relaxation_steps dt`. Then the stress error decays like `exp(-t / tau)` for an
/// affine response; the relaxed packing is softer, so the decay is slower, never unstable.
/// With no stiffness (loose packing) the axis moves at the maximum rate.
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
}

/// Default servo time constant in time steps: long enough that the stress, which
/// follows the strain within a few wave crossings of the cell, is not overshot.
pub const DEFAULT_RELAXATION_STEPS: f64 = 200.0;

impl CellController {
    /// A fixed cell (all rates zero).
    pub fn fixed(max_strain_rate: f64) -> Self {
        Self {
            axes: [AxisControl::StrainRate(0.0); 3],
            max_strain_rate,
            relaxation_steps: DEFAULT_RELAXATION_STEPS,
            rates: [0.0; 3],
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

    /// New strain rates from the total stress [Pa] and the packing's affine stiffness
    /// per axis [Pa] (see the type's doc).
    pub fn update(&mut self, stress: &Mat3, stiffness: Vec3, dt: f64) -> Vec3 {
        for k in 0..3 {
            self.rates[k] = match self.axes[k] {
                AxisControl::StrainRate(r) => r,
                AxisControl::Stress(target) => {
                    let err = stress[k][k] - target;
                    let r = if stiffness[k] > 0.0 {
                        err / (stiffness[k] * self.relaxation_steps * dt)
                    } else if err > 0.0 {
                        self.max_strain_rate
                    } else {
                        -self.max_strain_rate
                    };
                    r.clamp(-self.max_strain_rate, self.max_strain_rate)
                }
            };
        }
        self.rates
    }
}
