//! [`LinearCoulomb`] evaluated for `W` pairs at once, lane by lane: the arithmetic of
//! [`crate::simulation::law_slot::geometry_from_branch`] and [`LinearCoulomb::evaluate`],
//! operation for operation, on arrays of `W` values that the compiler turns into vector
//! instructions (AVX2: 4 lanes, AVX-512: 8) where the caller enables them.
//!
//! Every lane does the IEEE operations of the scalar code in the same order (no fused
//! multiply-add, no reassociation; square root and division are correctly rounded in
//! every instruction set), and the scalar code's branches become selections of values
//! both sides of which are computed: each lane's result is the scalar result, bit for
//! bit, whatever the instruction set. The scalar [`LinearCoulomb::evaluate`] stays the
//! reference (and the template for new laws); a test checks the two agree bit for bit.
use super::{ContactHistory, LinearCoulomb};
use crate::geometry::Vec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `W` values, one per pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const W: usize>(pub [f64; W]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $tr for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for l in 0..W {
                    r[l] = self.0[l] $op o.0[l];
                }
                Lanes(r)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl<const W: usize> Neg for Lanes<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = -*v;
        }
        Lanes(r)
    }
}

impl<const W: usize> Lanes<W> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; W])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = v.sqrt();
        }
        Lanes(r)
    }
    /// Lane-wise `self > o`.
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; W] {
        std::array::from_fn(|l| self.0[l] > o.0[l])
    }
    /// Lane-wise `self >= o`.
    #[inline(always)]
    fn ge(self, o: Self) -> [bool; W] {
        std::array::from_fn(|l| self.0[l] >= o.0[l])
    }
    /// `a` where `m`, else `b`.
    #[inline(always)]
    fn select(m: [bool; W], a: Self, b: Self) -> Self {
        let mut r = b.0;
        for l in 0..W {
            if m[l] {
                r[l] = a.0[l];
            }
        }
        Lanes(r)
    }
}

/// A vector of `W` pairs: three lanes of components.
pub type V3<const W: usize> = [Lanes<W>; 3];

#[inline(always)]
fn add<const W: usize>(a: V3<W>, b: V3<W>) -> V3<W> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
fn sub<const W: usize>(a: V3<W>, b: V3<W>) -> V3<W> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
fn scale<const W: usize>(a: V3<W>, k: Lanes<W>) -> V3<W> {
    [a[0] * k, a[1] * k, a[2] * k]
}
#[inline(always)]
fn dot<const W: usize>(a: V3<W>, b: V3<W>) -> Lanes<W> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross<const W: usize>(a: V3<W>, b: V3<W>) -> V3<W> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline(always)]
fn select3<const W: usize>(m: [bool; W], a: V3<W>, b: V3<W>) -> V3<W> {
    [
        Lanes::select(m, a[0], b[0]),
        Lanes::select(m, a[1], b[1]),
        Lanes::select(m, a[2], b[2]),
    ]
}

/// What the pass gathers for `W` pairs: radii [m], branch vectors [m] (particle 1 to
/// the image of 2), velocities [m/s], angular velocities [rad/s] and the histories.
#[derive(Clone, Copy)]
pub struct ContactLanesIn<const W: usize> {
    pub r1: Lanes<W>,
    pub r2: Lanes<W>,
    pub branch: V3<W>,
    pub vel1: V3<W>,
    pub vel2: V3<W>,
    pub angvel1: V3<W>,
    pub angvel2: V3<W>,
    pub shear: V3<W>,
    pub normal_old: V3<W>,
}

/// The results for `W` pairs. A lane is a contact when `in_range` and `touching`; only
/// then are the other fields its [`LinearCoulomb::evaluate`] result (force on particle 2
/// [N], torques [N m], stiffness [N/m], the new history) and its Love-Weber and servo
/// terms `force[p] branch[q]` [N m] and `kn branch[p]^4 / |branch|^2` [N m].
#[derive(Clone, Copy)]
pub struct ContactLanesOut<const W: usize> {
    /// Centre distance below `r1 + r2` (the scalar pass's range test).
    pub in_range: [bool; W],
    /// Negative gap (the scalar law's contact test).
    pub touching: [bool; W],
    pub force: V3<W>,
    pub torque1: V3<W>,
    pub torque2: V3<W>,
    pub normal: V3<W>,
    pub shear: V3<W>,
    pub stiffness: Lanes<W>,
    pub moment: [V3<W>; 3],
    pub servo: V3<W>,
}

/// [`LinearCoulomb::evaluate`] with the pair geometry, for `W` pairs (see the module
/// documentation), strain rate `rate` [1/s] and time step `dt` [s].
#[inline(always)]
pub fn linear_coulomb<const W: usize>(
    law: &LinearCoulomb,
    rate: Vec3,
    dt: f64,
    x: &ContactLanesIn<W>,
) -> ContactLanesOut<W> {
    let (r1, r2, b) = (x.r1, x.r2, x.branch);
    // The pass's range test: d^2 < (r1 + r2 + range)^2, with LinearCoulomb's range 0.
    let reach = r1 + r2 + Lanes::splat(0.0);
    let d2 = dot(b, b);
    let in_range = (reach * reach).gt(d2);
    // geometry_from_branch
    let dist = d2.sqrt();
    let inv = Lanes::splat(1.0) / dist;
    let n = [b[0] * inv, b[1] * inv, b[2] * inv];
    let gap = dist - r1 - r2;
    let e = rate;
    let rel = [
        x.vel2[0] - x.vel1[0] + Lanes::splat(e[0]) * b[0],
        x.vel2[1] - x.vel1[1] + Lanes::splat(e[1]) * b[1],
        x.vel2[2] - x.vel1[2] + Lanes::splat(e[2]) * b[2],
    ];
    // The scalar law's test is `gap >= 0` for "not touching" (a NaN gap touches).
    let apart = gap.ge(Lanes::splat(0.0));
    let mut touching = [false; W];
    for l in 0..W {
        touching[l] = !apart[l];
    }
    // evaluate
    let overlap = -gap;
    let kn = Lanes::splat(law.kn_over_d) * Lanes::splat(4.0) * r1 * r2 / (r1 + r2);
    let fn_ = kn * overlap;
    let mut ft = x.shear;
    let tilt = cross(x.normal_old, n);
    ft = sub(ft, cross(ft, tilt));
    let twist = scale(
        n,
        Lanes::splat(0.5) * Lanes::splat(dt) * dot(add(x.angvel1, x.angvel2), n),
    );
    ft = sub(ft, cross(ft, twist));
    let half = Lanes::splat(0.5);
    let a1 = r1 - half * overlap;
    let a2 = r2 - half * overlap;
    let w = add(scale(x.angvel1, a1), scale(x.angvel2, a2));
    let vc = sub(rel, cross(w, n));
    let vt = sub(vc, scale(n, dot(vc, n)));
    ft = sub(
        ft,
        scale(vt, Lanes::splat(law.kt_over_kn) * kn * Lanes::splat(dt)),
    );
    ft = sub(ft, scale(n, dot(ft, n)));
    let ft_max = Lanes::splat(law.tan_phi) * fn_;
    let ft2 = dot(ft, ft);
    let near = ft2.gt(ft_max * ft_max * Lanes::splat(1.0 - 1e-12));
    let ft_norm = ft2.sqrt();
    let beyond = ft_norm.gt(ft_max);
    let positive = ft_norm.gt(Lanes::splat(0.0));
    let scaled = select3(
        positive,
        scale(ft, ft_max / ft_norm),
        [Lanes::splat(0.0); 3],
    );
    let mut slip = [false; W];
    for l in 0..W {
        slip[l] = near[l] && beyond[l];
    }
    ft = select3(slip, scaled, ft);
    let nxft = cross(n, ft);
    let force = add(scale(n, fn_), ft);
    // record: the moment and servo terms the slab sums add up
    let ws = kn / (dist * dist);
    let moment = [scale(b, force[0]), scale(b, force[1]), scale(b, force[2])];
    let servo = [
        ws * b[0] * b[0] * b[0] * b[0],
        ws * b[1] * b[1] * b[1] * b[1],
        ws * b[2] * b[2] * b[2] * b[2],
    ];
    ContactLanesOut {
        in_range,
        touching,
        force,
        torque1: scale(nxft, -a1),
        torque2: scale(nxft, -a2),
        normal: n,
        shear: ft,
        stiffness: kn,
        moment,
        servo,
    }
}

/// Lane `l` of a vector of lanes.
#[inline(always)]
pub fn lane<const W: usize>(v: &V3<W>, l: usize) -> Vec3 {
    [v[0].0[l], v[1].0[l], v[2].0[l]]
}

/// The history of lane `l` after its evaluation (a contact).
#[inline(always)]
pub fn history<const W: usize>(o: &ContactLanesOut<W>, l: usize) -> ContactHistory {
    ContactHistory {
        shear: lane(&o.shear, l),
        normal: lane(&o.normal, l),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Material, PairGeometry, PairLaw};
    use crate::geometry::{dot as dot1, norm};

    /// A reproducible stream of uniform numbers in [0, 1) (64-bit LCG, top 53 bits).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn vec(&mut self, s: f64) -> Vec3 {
            [
                s * (2.0 * self.next() - 1.0),
                s * (2.0 * self.next() - 1.0),
                s * (2.0 * self.next() - 1.0),
            ]
        }
    }

    /// Every lane against the scalar law and geometry on random pairs: apart, touching,
    /// new contacts, sticking and sliding ones; bit for bit.
    fn lanes_match_scalar<const W: usize>() {
        let law = LinearCoulomb::from_material(&Material::new(10e6, 0.21, 20.0, 2500.0).unwrap());
        let (rate, dt) = ([3.0, -2.0, 0.5], 7e-7);
        let mut rng = Lcg(7);
        let (mut sliding, mut sticking, mut apart) = (0, 0, 0);
        for _ in 0..2000 {
            let mut x = ContactLanesIn {
                r1: Lanes([0.0; W]),
                r2: Lanes([0.0; W]),
                branch: [Lanes([0.0; W]); 3],
                vel1: [Lanes([0.0; W]); 3],
                vel2: [Lanes([0.0; W]); 3],
                angvel1: [Lanes([0.0; W]); 3],
                angvel2: [Lanes([0.0; W]); 3],
                shear: [Lanes([0.0; W]); 3],
                normal_old: [Lanes([0.0; W]); 3],
            };
            let mut geo = Vec::new();
            let mut hist = Vec::new();
            for l in 0..W {
                let (r1, r2) = (1.25e-4 + 2.5e-5 * rng.next(), 1.25e-4 + 2.5e-5 * rng.next());
                let dir = rng.vec(1.0);
                let d = (r1 + r2) * (0.995 + 0.01 * rng.next());
                let b = crate::geometry::scale(dir, d / norm(dir));
                let (v1, v2, w1, w2) = (rng.vec(1e-2), rng.vec(1e-2), rng.vec(50.0), rng.vec(50.0));
                // Old normal near the new one (or none), shear from nothing to beyond the cone.
                let h = if rng.next() < 0.2 {
                    ContactHistory::default()
                } else {
                    let nn =
                        crate::geometry::add(crate::geometry::scale(b, 1.0 / d), rng.vec(1e-3));
                    let s = 2e-2 * rng.next();
                    ContactHistory {
                        shear: rng.vec(s),
                        normal: crate::geometry::scale(nn, 1.0 / norm(nn)),
                    }
                };
                x.r1.0[l] = r1;
                x.r2.0[l] = r2;
                for k in 0..3 {
                    x.branch[k].0[l] = b[k];
                    x.vel1[k].0[l] = v1[k];
                    x.vel2[k].0[l] = v2[k];
                    x.angvel1[k].0[l] = w1[k];
                    x.angvel2[k].0[l] = w2[k];
                    x.shear[k].0[l] = h.shear[k];
                    x.normal_old[k].0[l] = h.normal[k];
                }
                let dist = dot1(b, b).sqrt();
                let inv = 1.0 / dist;
                geo.push(PairGeometry {
                    r1,
                    r2,
                    branch: b,
                    distance: dist,
                    normal: [b[0] * inv, b[1] * inv, b[2] * inv],
                    gap: dist - r1 - r2,
                    rel_velocity: [
                        v2[0] - v1[0] + rate[0] * b[0],
                        v2[1] - v1[1] + rate[1] * b[1],
                        v2[2] - v1[2] + rate[2] * b[2],
                    ],
                    angvel1: w1,
                    angvel2: w2,
                    dt,
                });
                hist.push(h);
            }
            let o = linear_coulomb(&law, rate, dt, &x);
            for l in 0..W {
                let g = &geo[l];
                let bits = |v: Vec3| v.map(f64::to_bits);
                assert_eq!(
                    o.in_range[l],
                    dot1(g.branch, g.branch) < (g.r1 + g.r2).powi(2)
                );
                if !o.in_range[l] {
                    apart += 1;
                    continue;
                }
                let mut h = hist[l];
                let f = law.evaluate(g, &mut h);
                assert_eq!(o.touching[l], f.active, "lane {l}");
                if !f.active {
                    apart += 1;
                    continue;
                }
                let h0 = hist[l].shear;
                if norm(h.shear) < 0.999 * norm(h0) {
                    sliding += 1;
                } else {
                    sticking += 1;
                }
                assert_eq!(bits(lane(&o.force, l)), bits(f.force));
                assert_eq!(bits(lane(&o.torque1, l)), bits(f.torque1));
                assert_eq!(bits(lane(&o.torque2, l)), bits(f.torque2));
                assert_eq!(o.stiffness.0[l].to_bits(), f.stiffness.to_bits());
                assert_eq!(history(&o, l), h);
                for p in 0..3 {
                    for q in 0..3 {
                        assert_eq!(
                            o.moment[p][q].0[l].to_bits(),
                            (f.force[p] * g.branch[q]).to_bits()
                        );
                    }
                    let w = f.stiffness / (g.distance * g.distance);
                    let b = g.branch[p];
                    assert_eq!(o.servo[p].0[l].to_bits(), (w * b * b * b * b).to_bits());
                }
            }
        }
        assert!(
            sliding > 500 && sticking > 500 && apart > 500,
            "{sliding} {sticking} {apart}"
        );
    }

    #[test]
    fn four_and_eight_lanes_give_the_scalar_bits() {
        lanes_match_scalar::<4>();
        lanes_match_scalar::<8>();
    }
}
