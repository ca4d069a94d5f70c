//! Geometry: 3-vectors, 3x3 tensors, the orthorhombic periodic cell and periodic images.
//! Nothing here knows about forces.
//!
//! Positions are stored in *reduced* coordinates `s` (fractions of the cell edges), so the
//! real position is `x = s ⊙ L` (component-wise product with the edge lengths `L` in m).
//! A homogeneous deformation of the cell (diagonal velocity gradient) therefore moves every
//! particle affinely without touching `s`: that is how the cell deformation is "applied to
//! particle positions". An orthorhombic cell with a diagonal velocity gradient is enough
//! for isotropic and triaxial loading (no shear of the cell axes).
use crate::InvalidInput;

/// A 3-vector (components along x, y, z).
pub type Vec3 = [f64; 3];
/// A 3x3 tensor, row-major: `m[a][b]` is the (a, b) component.
pub type Mat3 = [[f64; 3]; 3];
/// Integer image shift of a pair, in cell edges along x, y, z.
pub type Shift = [i32; 3];

/// `a + b`.
#[inline(always)]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `a - b`.
#[inline(always)]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `k a`.
#[inline(always)]
pub fn scale(a: Vec3, k: f64) -> Vec3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
/// Component-wise product `a ⊙ b`.
#[inline(always)]
pub fn hadamard(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}
/// `a · b`.
#[inline(always)]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `a × b`.
#[inline(always)]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// `|a|`.
#[inline(always)]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}
/// The zero tensor.
pub const ZERO_MAT: Mat3 = [[0.0; 3]; 3];
/// `m += a ⊗ b` (`m[p][q] += a[p] b[q]`).
#[inline(always)]
pub fn add_outer(m: &mut Mat3, a: Vec3, b: Vec3) {
    for p in 0..3 {
        for q in 0..3 {
            m[p][q] += a[p] * b[q];
        }
    }
}
/// `a + b` for tensors.
pub fn mat_add(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = *a;
    for p in 0..3 {
        for q in 0..3 {
            m[p][q] += b[p][q];
        }
    }
    m
}
/// `k a` for tensors.
pub fn mat_scale(a: &Mat3, k: f64) -> Mat3 {
    let mut m = *a;
    for row in m.iter_mut() {
        for v in row.iter_mut() {
            *v *= k;
        }
    }
    m
}

/// The orthorhombic periodic cell: a box from 0 to `lengths[k]` along each axis \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicCell {
    /// Edge lengths `Lx, Ly, Lz` \[m\].
    pub lengths: Vec3,
}

impl PeriodicCell {
    /// A cell with edge lengths `lengths` \[m\]; each must be finite and positive.
    ///
    /// ```
    /// let c = pendular_core::geometry::PeriodicCell::new([1e-3, 2e-3, 1e-3]).unwrap();
    /// assert!((c.volume() - 2e-9).abs() < 1e-24);
    /// ```
    pub fn new(lengths: Vec3) -> Result<Self, InvalidInput> {
        for (k, &l) in lengths.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(InvalidInput::new(
                    "cell",
                    format!("edge {k} is {l} m; each edge must be finite and > 0"),
                ));
            }
        }
        Ok(Self { lengths })
    }

    /// Cell volume `Lx Ly Lz` \[m³\].
    pub fn volume(&self) -> f64 {
        self.lengths[0] * self.lengths[1] * self.lengths[2]
    }

    /// Reduced coordinates of a real position `x` \[m\], wrapped into `[0, 1)`.
    pub fn to_reduced(&self, x: Vec3) -> Vec3 {
        let mut s = [0.0; 3];
        for k in 0..3 {
            s[k] = wrap_unit(x[k] / self.lengths[k]).0;
        }
        s
    }

    /// Real position \[m\] of reduced coordinates `s`.
    #[inline(always)]
    pub fn to_real(&self, s: Vec3) -> Vec3 {
        hadamard(s, self.lengths)
    }

    /// Branch vector `l` \[m\] from particle 1 (reduced `s1`) to the image `shift` of
    /// particle 2 (reduced `s2`): `l = (s2 + shift - s1) ⊙ L`.
    #[inline(always)]
    pub fn branch(&self, s1: Vec3, s2: Vec3, shift: Shift) -> Vec3 {
        [
            (s2[0] - s1[0] + shift[0] as f64) * self.lengths[0],
            (s2[1] - s1[1] + shift[1] as f64) * self.lengths[1],
            (s2[2] - s1[2] + shift[2] as f64) * self.lengths[2],
        ]
    }

    /// The image shift that gives the minimum-image branch vector from `s1` to `s2`.
    pub fn min_image_shift(&self, s1: Vec3, s2: Vec3) -> Shift {
        let mut sh = [0; 3];
        for k in 0..3 {
            sh[k] = -((s2[k] - s1[k]).round() as i32);
        }
        sh
    }
}

/// Wrap a reduced coordinate into `[0, 1)`; returns the wrapped value and the number of
/// cell edges `w` removed (`s = wrapped + w`).
#[inline]
pub fn wrap_unit(s: f64) -> (f64, i32) {
    let w = s.floor();
    let mut r = s - w;
    let mut wi = w as i32;
    // s slightly below an integer can round to exactly 1.0 after the subtraction.
    if r >= 1.0 {
        r -= 1.0;
        wi += 1;
    }
    (r, wi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_image_is_shortest() {
        let c = PeriodicCell::new([1.0, 2.0, 3.0]).unwrap();
        let s1 = [0.05, 0.5, 0.9];
        let s2 = [0.95, 0.4, 0.05];
        let sh = c.min_image_shift(s1, s2);
        assert_eq!(sh, [-1, 0, 1]);
        let l = c.branch(s1, s2, sh);
        // 0.1 m along x, -0.2 m along y, 0.45 m along z: exact to rounding (1e-15 m).
        assert!(
            (l[0] + 0.1).abs() < 1e-15 && (l[1] + 0.2).abs() < 1e-15 && (l[2] - 0.45).abs() < 1e-15
        );
    }

    #[test]
    fn wrap_stays_in_unit_interval() {
        for &s in &[-1e-17, -0.5, 0.0, 0.999_999_999_999_999_9, 1.0, 2.25, -3.75] {
            let (r, w) = wrap_unit(s);
            assert!((0.0..1.0).contains(&r), "{s} -> {r}");
            assert!((r + w as f64 - s).abs() < 1e-15);
        }
    }

    #[test]
    fn bad_cell_is_rejected() {
        assert!(PeriodicCell::new([1.0, 0.0, 1.0]).is_err());
        assert!(PeriodicCell::new([1.0, f64::NAN, 1.0]).is_err());
    }
}
