//! Geometry: 3-vectors, 3x3 tensors, the periodic cell (any parallelepiped) and periodic
//! images. Nothing here knows about forces.
//!
//! Positions are stored in *reduced* coordinates `s` (fractions of the cell edges), so the
//! real position is `x = H s` with `H` the cell matrix (columns = edge vectors, in m). A
//! homogeneous deformation of the cell (`H' = L H` for a velocity gradient `L`) therefore
//! moves every particle affinely without touching `s`: that is how the cell deformation is
//! "applied to particle positions". See `docs/theory/periodic_cell.md`.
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

/// The periodic cell: a parallelepiped spanned by the three edge vectors, the columns of
/// the cell matrix `H` \[m\] (`h[a][k]` is component `a` of edge `k`). A real position is
/// `x = H s` with `s` the reduced coordinates (wrapped into `[0, 1)` at rebuilds), an
/// image shift `n` (integers) moves a particle by `H n`. An orthorhombic cell has a
/// diagonal `H` (the edge lengths `Lx, Ly, Lz` on the diagonal); every operation here
/// then gives the same bits as the component-wise formulas of an orthorhombic cell
/// (`x_k = s_k L_k`, `s_k = x_k / L_k`): the off-diagonal terms are exact zeros and the
/// solve with `H` is an LU factorisation whose pivots are the diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicCell {
    /// Cell matrix `H` \[m\]: column `k` is edge vector `k`.
    pub h: Mat3,
    /// LU factors of `H` with partial pivoting (unit lower part below the diagonal, upper
    /// part on and above it), rows in the order `perm`.
    lu: Mat3,
    perm: [usize; 3],
    /// The shape of `H`, for the fast paths of [`Self::to_real`] and [`Self::solve`].
    pub kind: MatKind,
}

/// The sparsity of a 3x3 matrix, which picks the arithmetic of [`mat_vec_kind`]: a
/// diagonal matrix (an orthorhombic cell, an axial velocity gradient) needs 3 products, an
/// upper-triangular one (a cell sheared from an orthorhombic one by `xy`, `xz`, `yz`
/// simple shears, LAMMPS' convention) 6. Every kind gives the same bits as the full
/// product: the terms it leaves out are products with exact zeros.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatKind {
    /// Off-diagonal entries all zero.
    Diagonal,
    /// Entries below the diagonal zero.
    Upper,
    /// Anything else.
    General,
}

impl MatKind {
    /// The kind of `m`.
    pub fn of(m: &Mat3) -> Self {
        if m[1][0] != 0.0 || m[2][0] != 0.0 || m[2][1] != 0.0 {
            MatKind::General
        } else if m[0][1] != 0.0 || m[0][2] != 0.0 || m[1][2] != 0.0 {
            MatKind::Upper
        } else {
            MatKind::Diagonal
        }
    }
}

/// `m v` with the arithmetic of `kind` (which must be `m`'s kind or a more general one):
/// the same bits as [`mat_vec`], fewer operations.
#[inline(always)]
pub fn mat_vec_kind(m: &Mat3, kind: MatKind, v: Vec3) -> Vec3 {
    match kind {
        MatKind::Diagonal => [m[0][0] * v[0], m[1][1] * v[1], m[2][2] * v[2]],
        MatKind::Upper => [
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][1] * v[1] + m[1][2] * v[2],
            m[2][2] * v[2],
        ],
        MatKind::General => mat_vec(m, v),
    }
}

/// Determinant of a 3x3 matrix (rule of Sarrus; the diagonal product is evaluated first
/// and alone, so a diagonal matrix gives `(m00 m11) m22` exactly).
pub fn det(m: &Mat3) -> f64 {
    m[0][0] * m[1][1] * m[2][2] + m[0][1] * m[1][2] * m[2][0] + m[0][2] * m[1][0] * m[2][1]
        - m[0][2] * m[1][1] * m[2][0]
        - m[0][1] * m[1][0] * m[2][2]
        - m[0][0] * m[1][2] * m[2][1]
}

/// `a b` for 3x3 matrices (each entry summed over the inner index in order 0, 1, 2).
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = ZERO_MAT;
    for p in 0..3 {
        for q in 0..3 {
            m[p][q] = a[p][0] * b[0][q] + a[p][1] * b[1][q] + a[p][2] * b[2][q];
        }
    }
    m
}

/// `m v`.
#[inline(always)]
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// The transpose of `m`.
pub fn transpose(m: &Mat3) -> Mat3 {
    std::array::from_fn(|p| std::array::from_fn(|q| m[q][p]))
}

/// The diagonal matrix with `d` on the diagonal.
pub fn diag(d: Vec3) -> Mat3 {
    [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
}

/// Whether every off-diagonal entry is zero.
pub fn is_diagonal(m: &Mat3) -> bool {
    (0..3).all(|p| (0..3).all(|q| p == q || m[p][q] == 0.0))
}

fn lu_factor(h: &Mat3) -> (Mat3, [usize; 3]) {
    let mut a = *h;
    let mut perm = [0usize, 1, 2];
    for k in 0..3 {
        // Partial pivoting: a diagonal matrix never swaps (its off-diagonals are 0).
        let mut best = k;
        for r in k + 1..3 {
            if a[r][k].abs() > a[best][k].abs() {
                best = r;
            }
        }
        if best != k {
            a.swap(best, k);
            perm.swap(best, k);
        }
        let pivot_row = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let l = row[k] / pivot_row[k];
            row[k] = l;
            for (x, p) in row.iter_mut().zip(pivot_row.iter()).skip(k + 1) {
                *x -= l * p;
            }
        }
    }
    (a, perm)
}

impl Default for PeriodicCell {
    /// The unit cube (1 m edges).
    fn default() -> Self {
        Self::from_matrix_unchecked(diag([1.0; 3]))
    }
}

impl PeriodicCell {
    /// An orthorhombic cell with edge lengths `lengths` \[m\]; each must be finite and
    /// positive.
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
        Ok(Self::from_matrix_unchecked(diag(lengths)))
    }

    /// A general cell with matrix `h` \[m\] (columns = edge vectors): finite entries and a
    /// positive determinant (a right-handed cell of non-zero volume).
    ///
    /// ```
    /// let h = [[1e-3, 0.5e-3, 0.0], [0.0, 1e-3, 0.0], [0.0, 0.0, 1e-3]];
    /// let c = pendular_core::geometry::PeriodicCell::from_matrix(h).unwrap();
    /// assert!((c.volume() - 1e-9).abs() < 1e-24);
    /// ```
    pub fn from_matrix(h: Mat3) -> Result<Self, InvalidInput> {
        if !h.iter().flatten().all(|v| v.is_finite()) {
            return Err(InvalidInput::new(
                "cell",
                format!("matrix {h:?} m has a non-finite entry"),
            ));
        }
        let v = det(&h);
        if !(v > 0.0) {
            return Err(InvalidInput::new(
                "cell",
                format!("matrix {h:?} m has determinant {v} m^3; must be > 0 (right-handed, non-degenerate)"),
            ));
        }
        Ok(Self::from_matrix_unchecked(h))
    }

    /// [`Self::from_matrix`] without the checks (the caller knows `h` is valid).
    pub fn from_matrix_unchecked(h: Mat3) -> Self {
        let (lu, perm) = lu_factor(&h);
        Self {
            h,
            lu,
            perm,
            kind: MatKind::of(&h),
        }
    }

    /// Whether the cell is orthorhombic (diagonal `H`).
    pub fn is_orthorhombic(&self) -> bool {
        is_diagonal(&self.h)
    }

    /// The diagonal of `H` \[m\]: the edge lengths of an orthorhombic cell, the box extents
    /// `Lx, Ly, Lz` of a cell sheared with an upper-triangular `H` (LAMMPS' convention).
    pub fn lengths(&self) -> Vec3 {
        [self.h[0][0], self.h[1][1], self.h[2][2]]
    }

    /// Edge vector `k` \[m\] (column `k` of `H`).
    pub fn edge(&self, k: usize) -> Vec3 {
        [self.h[0][k], self.h[1][k], self.h[2][k]]
    }

    /// Widths of the cell \[m\]: the distances between the two faces of the cell that hold
    /// edges other than `k`, `V / |a_i x a_j|`; the edge lengths for an orthorhombic cell.
    /// A sphere meets its own image only when its cutoff reaches the smallest width, and
    /// two points at distance `d` differ by at most `d / w_k` in reduced coordinate `k`.
    pub fn widths(&self) -> Vec3 {
        if self.is_orthorhombic() {
            return self.lengths();
        }
        let v = self.volume();
        std::array::from_fn(|k| {
            let c = cross(self.edge((k + 1) % 3), self.edge((k + 2) % 3));
            v / norm(c)
        })
    }

    /// Cell volume `det H` \[m³\] (`Lx Ly Lz` for an orthorhombic cell).
    pub fn volume(&self) -> f64 {
        det(&self.h)
    }

    /// `H^-1 x`: the reduced coordinates of a real vector \[m\] (no wrap). For an
    /// orthorhombic cell `x_k / L_k` exactly.
    #[inline(always)]
    pub fn solve(&self, x: Vec3) -> Vec3 {
        // The LU factors of a triangular H are H itself (no pivoting, zero multipliers):
        // the shortcuts are the general substitution with its zero terms left out.
        let h = &self.h;
        match self.kind {
            MatKind::Diagonal => return [x[0] / h[0][0], x[1] / h[1][1], x[2] / h[2][2]],
            MatKind::Upper => {
                let s2 = x[2] / h[2][2];
                let s1 = (x[1] - h[1][2] * s2) / h[1][1];
                let s0 = (x[0] - h[0][1] * s1 - h[0][2] * s2) / h[0][0];
                return [s0, s1, s2];
            }
            MatKind::General => {}
        }
        let (a, p) = (&self.lu, &self.perm);
        let y0 = x[p[0]];
        let y1 = x[p[1]] - a[1][0] * y0;
        let y2 = x[p[2]] - a[2][0] * y0 - a[2][1] * y1;
        let s2 = y2 / a[2][2];
        let s1 = (y1 - a[1][2] * s2) / a[1][1];
        let s0 = (y0 - a[0][1] * s1 - a[0][2] * s2) / a[0][0];
        [s0, s1, s2]
    }

    /// Reduced coordinates of a real position `x` \[m\], wrapped into `[0, 1)`.
    pub fn to_reduced(&self, x: Vec3) -> Vec3 {
        self.solve(x).map(|s| wrap_unit(s).0)
    }

    /// Real position \[m\] of reduced coordinates `s`: `H s`.
    #[inline(always)]
    pub fn to_real(&self, s: Vec3) -> Vec3 {
        mat_vec_kind(&self.h, self.kind, s)
    }

    /// Branch vector `l` \[m\] from particle 1 (reduced `s1`) to the image `shift` of
    /// particle 2 (reduced `s2`): `l = H (s2 + shift - s1)`.
    #[inline(always)]
    pub fn branch(&self, s1: Vec3, s2: Vec3, shift: Shift) -> Vec3 {
        self.to_real([
            s2[0] - s1[0] + shift[0] as f64,
            s2[1] - s1[1] + shift[1] as f64,
            s2[2] - s1[2] + shift[2] as f64,
        ])
    }

    /// The image shift that brings `s2` nearest to `s1` in reduced coordinates: the
    /// minimum image of an orthorhombic cell; in a tilted cell the nearest image is among
    /// this one's neighbours (the neighbour search does not rely on it).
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
// Index loops over the axes read as the formulas they check.
#[allow(clippy::needless_range_loop)]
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
    fn orthorhombic_operations_are_the_componentwise_formulas_bit_for_bit() {
        let l = [1.1e-3, 2.3e-3, 0.7e-3];
        let c = PeriodicCell::new(l).unwrap();
        let (s1, s2, sh) = ([0.13, 0.71, 0.999], [0.88, 0.02, 0.4], [-1, 1, 0]);
        let b = c.branch(s1, s2, sh);
        for k in 0..3 {
            let want = (s2[k] - s1[k] + sh[k] as f64) * l[k];
            assert_eq!(b[k].to_bits(), want.to_bits());
        }
        let x = [0.3e-3, -1.7e-3, 5.0e-3];
        let s = c.solve(x);
        for k in 0..3 {
            assert_eq!(s[k].to_bits(), (x[k] / l[k]).to_bits());
        }
        assert_eq!(c.volume().to_bits(), (l[0] * l[1] * l[2]).to_bits());
        assert_eq!(c.widths(), l);
    }

    #[test]
    fn tilted_cell_solve_inverts_and_widths_are_face_distances() {
        // Sheared (xy tilt 0.4 Lx), then rotated 30 degrees about z: pivoting needed.
        let (ca, sa) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let r = [[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]];
        let h0 = [[1.0, 0.4, 0.1], [0.0, 1.2, -0.2], [0.0, 0.0, 0.9]];
        for h in [h0, mat_mul(&r, &h0)] {
            let c = PeriodicCell::from_matrix(h).unwrap();
            let s = [0.25, -0.6, 1.3];
            let back = c.solve(c.to_real(s));
            // Relative rounding of a 3x3 solve with condition number ~3: 1e-14.
            for k in 0..3 {
                assert!((back[k] - s[k]).abs() < 1e-14, "{back:?} vs {s:?}");
            }
            let w = c.widths();
            // Width k = projection of edge k on the unit normal of the other two.
            for k in 0..3 {
                let nrm = cross(c.edge((k + 1) % 3), c.edge((k + 2) % 3));
                let proj = dot(c.edge(k), nrm) / norm(nrm);
                assert!((w[k] - proj).abs() < 1e-14 * w[k]);
            }
            assert!((c.volume() - 1.08).abs() < 1e-14);
        }
        let flat = [[1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(PeriodicCell::from_matrix(flat).is_err());
    }

    #[test]
    fn the_fast_paths_give_the_bits_of_the_general_arithmetic() {
        let mats = [
            diag([1.1, 2.3, 0.7]),
            [[1.1, 0.3, -0.2], [0.0, 2.3, 0.45], [0.0, 0.0, 0.7]],
            [[1.1, 0.3, -0.2], [0.1, 2.3, 0.45], [-0.3, 0.2, 0.7]],
        ];
        let v = [0.37, -1.91, 0.0062];
        for m in mats {
            let c = PeriodicCell::from_matrix(m).unwrap();
            assert_eq!(c.to_real(v), mat_vec(&m, v));
            for kind in [MatKind::of(&m), MatKind::General] {
                assert_eq!(mat_vec_kind(&m, kind, v), mat_vec(&m, v));
            }
            // The general LU substitution of the same matrix.
            let mut general = c;
            general.kind = MatKind::General;
            assert_eq!(c.solve(v), general.solve(v), "{:?}", c.kind);
        }
    }

    #[test]
    fn bad_cell_is_rejected() {
        assert!(PeriodicCell::new([1.0, 0.0, 1.0]).is_err());
        assert!(PeriodicCell::new([1.0, f64::NAN, 1.0]).is_err());
    }
}
