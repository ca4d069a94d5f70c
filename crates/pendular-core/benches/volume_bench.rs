//! Constant-volume bridge benchmark (one core, CPU time): a cold exact solve (constant-
//! volume curve followed from contact), a warm one (Newton from the same bridge one DEM
//! step earlier, as an engine bridge would be solved), the constant-volume rupture, and
//! the volume table: its build, measured error and force lookup.
//!
//! `cargo bench -p pendular-core --bench volume_bench`. Seeded DEM-like inputs:
//! R = 0.125-0.150 mm (dimensionless: only R2/R1 matters), theta = 10 deg, V/R1^3 = 1e-4-1e-2 (log-uniform),
//! d from 0 to 90 % of the constant-volume rupture distance.
use pendular_core::capillary::laplace_young::*;
use pendular_core::capillary::volume_table::{VolumeTable, VolumeTableSpec};
use std::hint::black_box;

fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|x| x.parse::<f64>().ok())
        })
        .map(|ns| ns * 1e-9)
        .expect("/proc/thread-self/schedstat (Linux) for CPU time")
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn main() {
    let theta = 10f64.to_radians();
    let ly = LaplaceYoung::default();
    let mut rng = Lcg(2017);
    let n = 200;
    let t = cpu_seconds();
    let cases: Vec<(Dimensionless, f64, f64, f64)> = (0..n)
        .map(|_| {
            let r1 = 1.25e-4 + 2.5e-5 * rng.next();
            let r2 = 1.25e-4 + 2.5e-5 * rng.next();
            let (lo, hi) = (r1.min(r2), r1.max(r2));
            let v = (1e-4f64.ln() + 100f64.ln() * rng.next()).exp();
            let p = Dimensionless {
                ratio: hi / lo,
                suction: 0.0,
                theta,
            };
            let (r, _) = ly.rupture_volume_dimensionless(&p, v).expect("rupture");
            (p, v, r.distance, 0.9 * rng.next())
        })
        .collect();
    let per_rupture = (cpu_seconds() - t) / n as f64;
    let t = cpu_seconds();
    let cold: Vec<(Shot, f64)> = cases
        .iter()
        .map(|(p, v, dr, f)| ly.solve_volume_dimensionless(p, f * dr, *v, None).unwrap())
        .collect();
    let per_cold = (cpu_seconds() - t) / n as f64;
    // A DEM step stretches a bridge by about 1e-4 of its rupture distance.
    let t = cpu_seconds();
    let mut worst: f64 = 0.0;
    for ((p, v, dr, f), (s, u)) in cases.iter().zip(&cold) {
        let (w, _) = ly
            .solve_volume_dimensionless(p, (f + 1e-4) * dr, *v, Some((s.delta1, *u)))
            .unwrap();
        worst = worst.max((w.volume / v - 1.0).abs());
        black_box(w);
    }
    let per_warm = (cpu_seconds() - t) / n as f64;
    // Table over the same domain; lookups in SI units as an engine calls them.
    let table = VolumeTable::build(VolumeTableSpec::new(theta, (1.0, 1.2), (1e-4, 1e-2))).unwrap();
    let r1 = 1.25e-4;
    let queries: Vec<(f64, f64, f64)> = cases
        .iter()
        .map(|(p, v, dr, f)| (p.ratio * r1, f * dr * r1, v * r1.powi(3)))
        .collect();
    let reps = 2000;
    let t = cpu_seconds();
    let mut acc = 0.0;
    for _ in 0..reps {
        for &(r2, d, vol) in &queries {
            if let Ok(Some((f, _))) = table.force_suction(r1, black_box(r2), d, vol, 0.073) {
                acc += f;
            }
        }
    }
    black_box(acc);
    let per_lookup = (cpu_seconds() - t) / (reps * n) as f64;
    println!(
        "constant-volume rupture distance: {:.0} us",
        per_rupture * 1e6
    );
    println!(
        "cold exact solve (walk from contact): {:.0} us",
        per_cold * 1e6
    );
    println!(
        "warm exact solve (Newton from the bridge 1e-4 d_rV closer): {:.1} us (volume error {worst:.1e})",
        per_warm * 1e6
    );
    let e = table.max_relative_error;
    println!(
        "volume table {:?}: build {:.1} s wall (rayon), force error {:.1e}, suction {:.1e}, rupture {:.1e} ({} points)",
        table.spec.nodes,
        table.build_seconds,
        e.force,
        e.suction,
        e.rupture_distance,
        e.points
    );
    println!(
        "volume table force + suction lookup: {:.0} ns",
        per_lookup * 1e9
    );
}
