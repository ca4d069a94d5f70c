//! Packings: spheres (centres, radii) in an orthorhombic periodic cell, their validation,
//! and seeded random generation of loose non-overlapping packings.
//!
//! Reading and writing packing files is in [`crate::io`].
use crate::geometry::{norm, PeriodicCell, Vec3};
use crate::InvalidInput;

/// A packing: sphere centres \[m\], radii \[m\] and the periodic box \[m\] (0 to L per axis).
#[derive(Debug, Clone, PartialEq)]
pub struct Packing {
    /// Sphere centres \[m\], wrapped into the box.
    pub centers: Vec<Vec3>,
    /// Sphere radii \[m\].
    pub radii: Vec<f64>,
    /// Periodic box edge lengths \[m\].
    pub cell: Vec3,
}

/// Default tolerated overlap in a user packing, as a fraction of `R1 + R2`. Packings
/// from compressed DEM states have overlaps of order `p d / kn` ~ 1e-3 of `R1 + R2`;
/// 2 % admits them and still rejects spheres placed on top of each other.
pub const DEFAULT_OVERLAP_TOLERANCE: f64 = 0.02;

/// Solid fraction of the loose cubic cell [`Packing::random`] places spheres in: loose
/// enough for random sequential placement to succeed quickly.
pub const DEFAULT_SOLID_FRACTION: f64 = 0.3;

/// SplitMix64 pseudo-random generator (Steele, Lea & Flood 2014): tiny, seedable and
/// identical on every platform, which is all a reproducible packing needs.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A uniform number in `[0, 1)` (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn check_finite_positive(name: &str, v: f64) -> Result<(), InvalidInput> {
    if !(v.is_finite() && v > 0.0) {
        return Err(InvalidInput::new(
            name,
            format!("is {v}; must be finite and > 0"),
        ));
    }
    Ok(())
}

impl Packing {
    /// Build and validate a packing from arrays. Centres are wrapped into the box.
    ///
    /// Errors (naming the parameter): a non-finite centre; a radius not finite and > 0;
    /// a cell edge not finite and > 0 or smaller than two largest diameters; two spheres
    /// overlapping by more than `overlap_tolerance (R1 + R2)` (see
    /// [`DEFAULT_OVERLAP_TOLERANCE`]).
    pub fn from_arrays(
        centers: Vec<Vec3>,
        radii: Vec<f64>,
        cell: Vec3,
        overlap_tolerance: f64,
    ) -> Result<Self, InvalidInput> {
        if centers.len() != radii.len() {
            return Err(InvalidInput::new(
                "radii",
                format!(
                    "has {} entries but centers has {}; they must match",
                    radii.len(),
                    centers.len()
                ),
            ));
        }
        if centers.is_empty() {
            return Err(InvalidInput::new(
                "centers",
                "is empty; a packing needs at least 1 sphere",
            ));
        }
        if !(overlap_tolerance.is_finite() && (0.0..1.0).contains(&overlap_tolerance)) {
            return Err(InvalidInput::new(
                "overlap_tolerance",
                format!("is {overlap_tolerance}; valid range [0, 1)"),
            ));
        }
        let c = PeriodicCell::new(cell)?;
        let mut r_max = 0.0f64;
        for (k, &r) in radii.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(InvalidInput::new(
                    "radii",
                    format!("radius {k} is {r} m; radii must be finite and > 0"),
                ));
            }
            r_max = r_max.max(r);
        }
        for (k, &l) in cell.iter().enumerate() {
            if l < 4.0 * r_max {
                return Err(InvalidInput::new(
                    "cell",
                    format!(
                        "edge {k} is {l} m, smaller than two largest diameters (4 x {r_max} m); valid range >= {} m",
                        4.0 * r_max
                    ),
                ));
            }
        }
        let mut wrapped = Vec::with_capacity(centers.len());
        for (k, x) in centers.iter().enumerate() {
            if !x.iter().all(|v| v.is_finite()) {
                return Err(InvalidInput::new(
                    "centers",
                    format!("centre {k} is {x:?}; coordinates must be finite (m)"),
                ));
            }
            let s = c.to_reduced(*x);
            if !s.iter().all(|v| v.is_finite()) {
                return Err(InvalidInput::new(
                    "centers",
                    format!("centre {k} is {x:?} m, which overflows in the cell {cell:?} m (reduced coordinates {s:?}); valid range: |x| below about 1e300 cell edges"),
                ));
            }
            wrapped.push(c.to_real(s));
        }
        let pk = Self {
            centers: wrapped,
            radii,
            cell,
        };
        if let Some((i, j, ov)) = pk.worst_overlap() {
            let rel = ov / (pk.radii[i] + pk.radii[j]);
            if rel > overlap_tolerance {
                return Err(InvalidInput::new(
                    "centers",
                    format!(
                        "spheres {i} and {j} overlap by {ov:.3e} m = {rel:.3e} of R1+R2; valid range <= overlap_tolerance = {overlap_tolerance}"
                    ),
                ));
            }
        }
        Ok(pk)
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.radii.len()
    }

    /// Whether the packing has no sphere (never true for a validated packing).
    pub fn is_empty(&self) -> bool {
        self.radii.is_empty()
    }

    /// The largest overlap `R1 + R2 - |x2 - x1|` \[m\] over all pairs (minimum image), with
    /// the pair, or `None` when no two spheres overlap. Uses a cell grid: O(N).
    pub fn worst_overlap(&self) -> Option<(usize, usize, f64)> {
        let cell = PeriodicCell::from_matrix_unchecked(crate::geometry::diag(self.cell));
        let r_max = self.radii.iter().cloned().fold(0.0, f64::max);
        let grid = Grid::new(self.cell, 2.0 * r_max, self.len());
        let mut bins: Vec<Vec<usize>> = vec![Vec::new(); grid.total()];
        let reduced: Vec<Vec3> = self.centers.iter().map(|x| cell.to_reduced(*x)).collect();
        for (k, s) in reduced.iter().enumerate() {
            bins[grid.index_of(*s)].push(k);
        }
        let mut worst: Option<(usize, usize, f64)> = None;
        for (i, si) in reduced.iter().enumerate() {
            for cidx in grid.neighbours(grid.index_of(*si)) {
                for &j in &bins[cidx] {
                    if j <= i {
                        continue;
                    }
                    let sh = cell.min_image_shift(*si, reduced[j]);
                    let d = norm(cell.branch(*si, reduced[j], sh));
                    let ov = self.radii[i] + self.radii[j] - d;
                    if ov > 0.0 && worst.is_none_or(|w| ov > w.2) {
                        worst = Some((i, j, ov));
                    }
                }
            }
        }
        worst
    }

    /// Total solid volume `sum 4/3 pi R^3` \[m³\].
    pub fn solid_volume(&self) -> f64 {
        self.radii
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }

    /// A seeded random loose packing: `n` spheres with diameters uniform in number in
    /// `[d_min, d_max]` \[m\], placed without overlap by random sequential addition in a
    /// cubic periodic cell sized for the solid fraction `solid_fraction` (0 < value <= 0.35;
    /// random sequential addition jams near 0.38, so the default 0.3 places quickly).
    ///
    /// ```
    /// let pk = pendular_core::packing::Packing::random(100, 0.25e-3, 0.30e-3, 1, 0.3).unwrap();
    /// assert_eq!(pk.len(), 100);
    /// assert!(pk.worst_overlap().is_none());
    /// ```
    pub fn random(
        n: usize,
        d_min: f64,
        d_max: f64,
        seed: u64,
        solid_fraction: f64,
    ) -> Result<Self, InvalidInput> {
        if n == 0 {
            return Err(InvalidInput::new("n", "is 0; valid range >= 1"));
        }
        check_finite_positive("d_min", d_min)?;
        check_finite_positive("d_max", d_max)?;
        if d_min > d_max {
            return Err(InvalidInput::new(
                "d_min",
                format!(
                    "is {d_min} m, larger than d_max = {d_max} m; valid range 0 < d_min <= d_max"
                ),
            ));
        }
        if !(solid_fraction.is_finite() && solid_fraction > 0.0 && solid_fraction <= 0.35) {
            return Err(InvalidInput::new(
                "solid_fraction",
                format!("is {solid_fraction}; valid range (0, 0.35]"),
            ));
        }
        if n > u32::MAX as usize {
            return Err(InvalidInput::new(
                "n",
                format!(
                    "is {n}; valid range 1..={} (particle ids are 32-bit)",
                    u32::MAX
                ),
            ));
        }
        // Refused, not aborted, when the memory is not there (radii, positions, bins).
        let mut radii: Vec<f64> = Vec::new();
        if radii.try_reserve_exact(n.saturating_mul(8)).is_err() {
            return Err(InvalidInput::new(
                "n",
                format!(
                    "is {n}: the packing would need about {} bytes, which cannot be allocated",
                    n.saturating_mul(8 * 8)
                ),
            ));
        }
        radii.shrink_to(n);
        let mut rng = SplitMix64::new(seed);
        radii.extend((0..n).map(|_| 0.5 * (d_min + (d_max - d_min) * rng.next_f64())));
        let vs: f64 = radii
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum();
        let l = (vs / solid_fraction).cbrt().max(2.0 * d_max * 1.0001);
        let cell = [l; 3];
        let pc = PeriodicCell::from_matrix_unchecked(crate::geometry::diag(cell));
        let grid = Grid::new(cell, d_max, n);
        let mut bins: Vec<Vec<usize>> = vec![Vec::new(); grid.total()];
        let mut reduced: Vec<Vec3> = Vec::with_capacity(n);
        const MAX_TRIES: usize = 100_000;
        for (k, &rk) in radii.iter().enumerate() {
            let mut placed = false;
            for _ in 0..MAX_TRIES {
                let s = [rng.next_f64(), rng.next_f64(), rng.next_f64()];
                let ok = grid.neighbours(grid.index_of(s)).into_iter().all(|c| {
                    bins[c].iter().all(|&j| {
                        let sh = pc.min_image_shift(s, reduced[j]);
                        norm(pc.branch(s, reduced[j], sh)) >= rk + radii[j]
                    })
                });
                if ok {
                    bins[grid.index_of(s)].push(k);
                    reduced.push(s);
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(InvalidInput::new(
                    "solid_fraction",
                    format!("{solid_fraction} could not be reached: sphere {k} found no free place in {MAX_TRIES} tries; use a lower value"),
                ));
            }
        }
        let centers = reduced.iter().map(|s| pc.to_real(*s)).collect();
        Ok(Self {
            centers,
            radii,
            cell,
        })
    }
}

/// A uniform grid over the periodic cell with cells at least `min_size` [m] wide,
/// used for overlap checks and insertion. With fewer than 3 cells along an axis the
/// neighbour set along it is the whole axis, so no pair is missed in small boxes.
pub(crate) struct Grid {
    pub n: [usize; 3],
}

impl Grid {
    /// At most `27 + MAX_CELLS_PER_PARTICLE items` cells (wider cells when the box is
    /// large or loose), so the bins stay O(N).
    pub fn new(cell: Vec3, min_size: f64, items: usize) -> Self {
        let cap = (27 + crate::neighbor::MAX_CELLS_PER_PARTICLE.saturating_mul(items)) as f64;
        let mut size = min_size;
        let mut n = [1usize; 3];
        for _ in 0..8 {
            for k in 0..3 {
                n[k] = ((cell[k] / size).floor() as usize).clamp(1, 1024);
            }
            let total = (n[0] * n[1] * n[2]) as f64;
            if total <= cap {
                break;
            }
            size *= (total / cap).cbrt() * (1.0 + 1e-9);
        }
        Self { n }
    }
    pub fn total(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }
    pub fn coords_of(&self, s: Vec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            c[k] = ((s[k] * self.n[k] as f64) as usize).min(self.n[k] - 1);
        }
        c
    }
    pub fn index_of(&self, s: Vec3) -> usize {
        let c = self.coords_of(s);
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }
    /// Distinct neighbour cells (the cell itself included) of cell `idx`.
    pub fn neighbours(&self, idx: usize) -> Vec<usize> {
        let c = [
            idx % self.n[0],
            (idx / self.n[0]) % self.n[1],
            idx / (self.n[0] * self.n[1]),
        ];
        let mut out = Vec::with_capacity(27);
        let range = |k: usize| -> Vec<usize> {
            if self.n[k] < 3 {
                (0..self.n[k]).collect()
            } else {
                vec![
                    (c[k] + self.n[k] - 1) % self.n[k],
                    c[k],
                    (c[k] + 1) % self.n[k],
                ]
            }
        };
        for z in range(2) {
            for y in range(1) {
                for x in range(0) {
                    out.push((z * self.n[1] + y) * self.n[0] + x);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_is_seeded_and_in_range() {
        let a = Packing::random(200, 0.25e-3, 0.30e-3, 7, 0.3).unwrap();
        let b = Packing::random(200, 0.25e-3, 0.30e-3, 7, 0.3).unwrap();
        let c = Packing::random(200, 0.25e-3, 0.30e-3, 8, 0.3).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.radii.iter().all(|&r| (0.125e-3..=0.15e-3).contains(&r)));
        assert!(a.worst_overlap().is_none());
        let phi = a.solid_volume() / (a.cell[0] * a.cell[1] * a.cell[2]);
        assert!((phi - 0.3).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_name_the_parameter() {
        assert_eq!(
            Packing::random(10, 0.3e-3, 0.25e-3, 1, 0.3)
                .unwrap_err()
                .parameter,
            "d_min"
        );
        assert_eq!(
            Packing::random(10, -1.0, 0.25e-3, 1, 0.3)
                .unwrap_err()
                .parameter,
            "d_min"
        );
        assert_eq!(
            Packing::random(10, 0.2e-3, f64::NAN, 1, 0.3)
                .unwrap_err()
                .parameter,
            "d_max"
        );
        let e = Packing::from_arrays(
            vec![[0.0; 3], [1e-4, 0.0, 0.0]],
            vec![1e-4, 1e-4],
            [1e-3; 3],
            0.02,
        )
        .unwrap_err();
        assert_eq!(e.parameter, "centers");
        let e =
            Packing::from_arrays(vec![[0.0; 3]], vec![1e-4], [3e-4, 1e-3, 1e-3], 0.02).unwrap_err();
        assert_eq!(e.parameter, "cell");
        let e = Packing::from_arrays(vec![[0.0; 3]], vec![0.0], [1e-3; 3], 0.02).unwrap_err();
        assert_eq!(e.parameter, "radii");
    }
}
