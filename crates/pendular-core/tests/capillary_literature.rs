//! Agreement with the closed-form literature estimates: Willett et al. (2000) force,
//! Lian et al. (1993) constant-volume rupture distance.
use pendular_core::capillary::laplace_young::*;
use std::f64::consts::PI;

/// Willett, Adams, Johnson & Seville, Langmuir 16 (2000) 9396, doi:10.1021/la000657y,
/// Eq. 11 with the appendix coefficients: F / (2 pi R gamma) for equal spheres of radius
/// R = 1, volume v = V/R^3, full separation s = S/R, contact angle theta [rad].
fn willett_force(v: f64, s: f64, theta: f64) -> f64 {
    let (t1, t2, l) = (theta, theta * theta, v.ln());
    let f1 = (-0.44507 + 0.050832 * t1 - 1.1466 * t2)
        + (-0.1119 - 0.000411 * t1 - 0.1490 * t2) * l
        + (-0.012101 - 0.0036456 * t1 - 0.01255 * t2) * l * l
        + (-0.0005 - 0.0003505 * t1 - 0.00029076 * t2) * l * l * l;
    let f2 = (1.9222 - 0.57473 * t1 - 1.2918 * t2)
        + (-0.0668 - 0.1201 * t1 - 0.22574 * t2) * l
        + (-0.0013375 - 0.0068988 * t1 - 0.01137 * t2) * l * l;
    let f3 = (1.268 - 0.01396 * t1 - 0.23566 * t2)
        + (0.198 + 0.092 * t1 - 0.06418 * t2) * l
        + (0.02232 + 0.02238 * t1 - 0.009853 * t2) * l * l
        + (0.0008585 + 0.001318 * t1 - 0.00053 * t2) * l * l * l;
    let f4 = (-0.010703 + 0.073776 * t1 - 0.34742 * t2)
        + (0.03345 + 0.04543 * t1 - 0.09056 * t2) * l
        + (0.0018574 + 0.004456 * t1 - 0.006257 * t2) * l * l;
    let sp = (s / 2.0) / v.sqrt();
    (f1 - f2 * (f3 * sp.ln() + f4 * sp.ln() * sp.ln()).exp()).exp()
}

/// Willett et al. fitted Eq. 11 to their own numerical Laplace-Young solutions for
/// V/R^3 in [1e-5, 0.1] and contact angles up to 50 deg and describe it as accurate to a
/// few per cent (the exact figure could not be checked against the paper text here). The
/// bound asserted is 3 %; the largest deviation measured here is 2.8 %, at S+ ~ 0.07 where
/// the fit's double exponential bends most.
#[test]
fn force_agrees_with_willett_closed_form() {
    let ly = LaplaceYoung::default();
    let mut worst: f64 = 0.0;
    for theta in [0.0f64, 10f64.to_radians(), 30f64.to_radians()] {
        for u in [5.0, 10.0, 30.0, 100.0] {
            let p = Dimensionless {
                ratio: 1.0,
                suction: u,
                theta,
            };
            let r = ly.rupture_dimensionless(&p).unwrap();
            for f in [0.05, 0.2, 0.5, 0.8, 0.95] {
                let s = ly
                    .solve_on_branch(&p, &r, f * r.distance, Branch::Stable, None)
                    .unwrap();
                assert!(
                    s.volume > 1e-5 && s.volume < 0.1,
                    "outside Willett's range: {s:?}"
                );
                let w = willett_force(s.volume, s.distance, theta) * 2.0 * PI;
                let rel = (w / s.force1 - 1.0).abs();
                worst = worst.max(rel);
                assert!(
                    rel < 0.03,
                    "theta {theta} u {u} d/d_rupt {f}: exact {} Willett {w}",
                    s.force1
                );
            }
        }
    }
    println!("worst deviation from Willett: {worst:.3e}");
}

/// Largest distance over all suctions at which a bridge of volume `v0` (units of R^3)
/// exists between equal spheres. At fixed suction the volume first grows with the filling
/// angle; on that rising part the filling angle of volume `v0` is unique (scan, then
/// bisection), which gives `d(u)` along the constant-volume family; its maximum over `u`
/// (golden section in asinh u) is the constant-volume rupture distance.
fn constant_volume_rupture(v0: f64, theta: f64) -> f64 {
    let tol = 1e-10;
    let d_of_u = |u: f64| -> f64 {
        let p = Dimensionless {
            ratio: 1.0,
            suction: u,
            theta,
        };
        let mut a = 1e-3;
        let mut b = a;
        let mut found = false;
        for _ in 0..200 {
            b = a * 1.05;
            match shoot(&p, b, tol) {
                Some(s) if s.volume >= v0 => {
                    found = true;
                    break;
                }
                Some(_) => a = b,
                None => return f64::NEG_INFINITY,
            }
        }
        if !found {
            return f64::NEG_INFINITY;
        }
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            match shoot(&p, m, tol) {
                Some(s) if s.volume >= v0 => b = m,
                Some(_) => a = m,
                None => return f64::NEG_INFINITY,
            }
        }
        shoot(&p, 0.5 * (a + b), tol).map_or(f64::NEG_INFINITY, |s| s.distance)
    };
    // asinh(u) spreads both signs of suction (the maximum sits at u ~ 0 for small
    // volumes). The range stops at u = -5: far more negative suctions give looping,
    // self-intersecting shots that are not bridges.
    let f = |x: f64| d_of_u(x.sinh());
    let (mut a, mut b) = ((-5f64).asinh(), (1000f64).asinh());
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..50 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    fc.max(fd)
}

/// Lian, Thornton & Adams (1993), doi:10.1006/jcis.1993.1323: d_rupt = (1 + theta/2) V^(1/3)
/// for equal spheres. It is a small-volume, small-angle estimate: measured here it is
/// within 0.8 % at theta = 0 for V/R^3 <= 1e-3 (hence the 1 % bound) and within 3.3 % at
/// theta = 10 deg, where its linear theta correction is cruder (bound 4 %).
#[test]
fn constant_volume_rupture_matches_lian() {
    for (theta, bound) in [(0.0f64, 0.01), (10f64.to_radians(), 0.04)] {
        for v in [1e-4, 1e-3] {
            let d = constant_volume_rupture(v, theta);
            let lian = (1.0 + theta / 2.0) * v.powf(1.0 / 3.0);
            let rel = (lian / d - 1.0).abs();
            println!("theta {theta:.3} V {v:e}: exact {d:.6}, Lian {lian:.6}, rel {rel:.2e}");
            assert!(rel < bound, "theta {theta} V {v}: exact {d} Lian {lian}");
        }
    }
}

/// The constant-volume rupture distance is not the imposed-suction one: the two can differ
/// by several times. Check the constant-volume value exceeds the
/// imposed-suction rupture distance at the suction of the same-volume rupture bridge.
#[test]
fn constant_volume_rupture_exceeds_imposed_suction_rupture_at_same_volume() {
    let ly = LaplaceYoung::default();
    let p = Dimensionless {
        ratio: 1.0,
        suction: 30.0,
        theta: 0.0,
    };
    let r = ly.rupture_dimensionless(&p).unwrap();
    let dv = constant_volume_rupture(r.shot.volume, 0.0);
    assert!(
        dv > r.distance * 1.01,
        "constant volume {dv} vs imposed suction {}",
        r.distance
    );
}
