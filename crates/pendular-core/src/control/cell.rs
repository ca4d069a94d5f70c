//! The user-facing description of a cell control ([`CellControl`]: the six components,
//! the spin, the rate bound) with its checks, and the plane of a simple shear
//! ([`ShearPlane`]).
//!
//! Conventions (also in `docs/theory/periodic_cell.md`): a component's strain rate is
//! `D_ab`, the symmetric part of the velocity gradient `L` (`H' = L H`), positive in
//! extension, so the engineering shear rate is `2 D_ab`; stresses are compression
//! positive; the spin `W = (L - L^T) / 2` is imposed, zero by default (rotation-free:
//! `L = D`). A simple shear `v_x = gamma_dot y` is `D_xy = gamma_dot / 2` with
//! `W_xy = gamma_dot / 2`, so that `L_xy = gamma_dot`, `L_yx = 0`.
use super::{AxisControl, CellController, COMPONENTS, COMPONENT_NAMES};
use crate::geometry::Vec3;
use crate::InvalidInput;

/// A control of the whole cell: what drives each of the six components, the imposed spin
/// and the bound on the servoed components' rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellControl {
    /// xx, yy, zz, yz, zx, xy ([`COMPONENTS`]): a strain rate [1/s] or a stress target \[Pa\].
    pub components: [AxisControl; 6],
    /// Spin `(W_yz, W_zx, W_xy)` [1/s] (zero: rotation-free).
    pub spin: Vec3,
    /// Largest strain-rate magnitude of the servoed components [1/s]: finite and > 0;
    /// `None` keeps the simulation's current bound.
    pub max_strain_rate: Option<f64>,
}

impl Default for CellControl {
    /// A fixed, rotation-free cell.
    fn default() -> Self {
        Self {
            components: [AxisControl::StrainRate(0.0); 6],
            spin: [0.0; 3],
            max_strain_rate: None,
        }
    }
}

impl CellControl {
    /// Check every field: each component ([`CellController::check`]), a finite spin, and
    /// a bounded rate for the servoed components (a stress target with an unbounded or
    /// non-positive `max_strain_rate` is refused: the servo would have no limit on how
    /// fast it moves the cell).
    pub fn check(&self) -> Result<(), InvalidInput> {
        for (c, &ctl) in self.components.iter().enumerate() {
            CellController::check(c, ctl)?;
        }
        if let Some((k, w)) = self.spin.iter().enumerate().find(|(_, w)| !w.is_finite()) {
            return Err(InvalidInput::new(
                "spin",
                format!("{} is {w} 1/s; must be finite", ["W_yz", "W_zx", "W_xy"][k]),
            ));
        }
        if let Some(m) = self.max_strain_rate {
            if !(m.is_finite() && m > 0.0) {
                let servoed: Vec<&str> = (0..6)
                    .filter(|&c| matches!(self.components[c], AxisControl::Stress(_)))
                    .map(|c| COMPONENT_NAMES[c])
                    .collect();
                return Err(InvalidInput::new(
                    "max_strain_rate",
                    format!(
                        "is {m} 1/s; valid range > 0, finite (the servoed components [{}] need a bounded rate)",
                        servoed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The components servoed on a stress target, by name.
    pub fn servoed(&self) -> Vec<&'static str> {
        (0..6)
            .filter(|&c| matches!(self.components[c], AxisControl::Stress(_)))
            .map(|c| COMPONENT_NAMES[c])
            .collect()
    }
}

/// The plane of a simple shear: displacement along axis `along`, gradient along axis
/// `across` (`v_along = gamma_dot x_across`), named by the two axes in that order
/// (`"xy"`: `v_x = gamma_dot y`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShearPlane {
    /// Axis of the displacement (0 = x, 1 = y, 2 = z).
    pub along: usize,
    /// Axis of the gradient (the normal of the shear plane), `!= along`.
    pub across: usize,
}

impl ShearPlane {
    /// Parse `"xy"`, `"yx"`, `"yz"`, `"zy"`, `"zx"` or `"xz"`.
    pub fn parse(s: &str) -> Result<Self, InvalidInput> {
        let ax = |c: u8| match c {
            b'x' => Some(0usize),
            b'y' => Some(1),
            b'z' => Some(2),
            _ => None,
        };
        let b = s.as_bytes();
        if b.len() == 2 {
            if let (Some(a), Some(c)) = (ax(b[0]), ax(b[1])) {
                if a != c {
                    return Ok(Self {
                        along: a,
                        across: c,
                    });
                }
            }
        }
        Err(InvalidInput::new(
            "plane",
            format!("is '{s}'; valid values: xy, yx, yz, zy, zx, xz (displacement axis, then gradient axis)"),
        ))
    }

    /// The name (`"xy"` ...).
    pub fn name(&self) -> String {
        let n = ['x', 'y', 'z'];
        format!("{}{}", n[self.along], n[self.across])
    }

    /// The shear component's index in [`COMPONENTS`] and the sign of the spin that makes
    /// `L_along,across = gamma_dot`, `L_across,along = 0` with `D = gamma_dot / 2`:
    /// `W_ab = +gamma_dot / 2` when `(along, across)` is the component's `(a, b)`, else `-`.
    pub fn component(&self) -> (usize, f64) {
        for (c, &(a, b)) in COMPONENTS.iter().enumerate().skip(3) {
            if (a, b) == (self.along, self.across) {
                return (c, 1.0);
            }
            if (b, a) == (self.along, self.across) {
                return (c, -1.0);
            }
        }
        unreachable!("along != across")
    }

    /// The third axis (neither `along` nor `across`).
    pub fn neutral(&self) -> usize {
        3 - self.along - self.across
    }

    /// The control of a simple shear at shear rate `gamma_dot` [1/s]: the normal stress
    /// `normal_stress` \[Pa\] on the `across` axis servoed (or its strain rate fixed at 0
    /// when `None`: constant volume), the other normal strains and the other shears fixed.
    pub fn control(&self, gamma_dot: f64, normal_stress: Option<f64>) -> CellControl {
        let mut c = CellControl::default();
        let (k, sign) = self.component();
        c.components[k] = AxisControl::StrainRate(0.5 * gamma_dot);
        c.spin[k - 3] = sign * 0.5 * gamma_dot;
        if let Some(s) = normal_stress {
            c.components[self.across] = AxisControl::Stress(s);
        }
        c
    }
}

#[cfg(test)]
// Index loops over the axes read as the formulas they check.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::control::velocity_gradient;

    #[test]
    fn simple_shear_control_gives_the_velocity_gradient_of_its_plane() {
        for name in ["xy", "yx", "yz", "zy", "zx", "xz"] {
            let p = ShearPlane::parse(name).unwrap();
            assert_eq!(p.name(), name);
            let c = p.control(2.0, None);
            let mut d = [0.0; 6];
            for (k, ctl) in c.components.iter().enumerate() {
                if let AxisControl::StrainRate(r) = ctl {
                    d[k] = *r;
                }
            }
            let l = velocity_gradient(&d, c.spin);
            for a in 0..3 {
                for b in 0..3 {
                    let want = if (a, b) == (p.along, p.across) {
                        2.0
                    } else {
                        0.0
                    };
                    assert_eq!(l[a][b], want, "{name}: L[{a}][{b}]");
                }
            }
        }
        assert!(ShearPlane::parse("xx").is_err() && ShearPlane::parse("xyz").is_err());
    }

    #[test]
    fn unbounded_rate_with_a_stress_target_is_refused() {
        let mut c = ShearPlane::parse("xy").unwrap().control(1.0, Some(1e4));
        c.components[5] = AxisControl::Stress(-2e3);
        c.max_strain_rate = Some(f64::INFINITY);
        let e = c.check().unwrap_err().to_string();
        assert!(e.contains("max_strain_rate") && e.contains("yy, xy"), "{e}");
        c.max_strain_rate = Some(0.5);
        c.check().unwrap();
        c.spin[1] = f64::NAN;
        assert!(c.check().unwrap_err().to_string().contains("W_zx"));
        c.spin[1] = 0.0;
        c.components[0] = AxisControl::Stress(-1.0);
        assert!(c.check().unwrap_err().to_string().contains("xx"));
    }
}
