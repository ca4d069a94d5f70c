//! Constant-volume bridge benchmark (one core, CPU time): a cold exact solve over the
//! issue's domain and over DEM-like inputs, a warm one (Newton from the same bridge one DEM
//! step earlier, as an engine bridge would be solved), the constant-volume rupture, and
//! the volume table: its build, measured error and force lookup.
//!
//! `cargo bench -p pendular-core --bench volume_bench` (everything; `-- --lookup-only`:
//! 4000 lookups in a coarse table only, for callgrind on `*lookups*`), or
//! `cargo bench -p pendular-core --bench volume_bench -- --cold-only N` (only `N` cold
//! solves of the issue's domain, for `valgrind --tool=callgrind --toggle-collect='*cold_solves*'`,
//! see `benchmarks/volume_solve_bench.sh`). Seeded inputs:
//! - issue domain (issue 10): radius ratio 1-2, theta 0-50 deg, `V/R1^3` 1e-4-0.1
//!   (log-uniform), `d` uniform from contact to 0.9 of the constant-volume rupture;
//! - DEM-like: R = 0.125-0.150 mm (only R2/R1 matters), theta = 10 deg, `V/R1^3` 1e-4-1e-2,
//!   `d` up to 0.9 of rupture.
use pendular_core::capillary::laplace_young::*;
use pendular_core::capillary::volume_table::{VolumeTable, VolumeTableSpec};
use std::hint::black_box;
use std::sync::atomic::Ordering;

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

/// `(problem, V/R1^3, d_rV/R1, d/d_rV)`.
type Case = (Dimensionless, f64, f64, f64);

/// Seeded cases of the issue's domain (ratio 1-2, 0-50 deg, V/R1^3 1e-4-0.1, d up to
/// 0.9 d_rV).
fn issue_cases(ly: &LaplaceYoung, n: usize) -> Vec<Case> {
    let mut rng = Lcg(1010);
    (0..n)
        .map(|_| {
            let p = Dimensionless {
                ratio: 1.0 + rng.next(),
                suction: 0.0,
                theta: (50.0 * rng.next()).to_radians(),
            };
            let v = (1e-4f64.ln() + 1e3f64.ln() * rng.next()).exp();
            let (r, _) = ly.rupture_volume_dimensionless(&p, v).expect("rupture");
            (p, v, r.distance, 0.9 * rng.next())
        })
        .collect()
}

/// The timed loop of cold solves (its own symbol, for callgrind's `--toggle-collect`).
#[inline(never)]
fn cold_solves(ly: &LaplaceYoung, cases: &[Case]) -> Vec<(Shot, f64)> {
    cases
        .iter()
        .map(|(p, v, dr, f)| {
            ly.solve_volume_dimensionless(p, f * dr, *v, None)
                .expect("a bridge inside rupture")
        })
        .collect()
}

/// The timed loop of table lookups (its own symbol, for callgrind's `--toggle-collect`).
#[inline(never)]
fn lookups(table: &VolumeTable, queries: &[(f64, f64, f64)], reps: usize) -> f64 {
    let r1 = 1.25e-4;
    let mut acc = 0.0;
    for _ in 0..reps {
        for &(r2, d, vol) in queries {
            if let Ok(Some((f, _))) = table.force_suction(r1, black_box(r2), d, vol, 0.073) {
                acc += f;
            }
        }
    }
    acc
}

/// Per-solve wall times [s] (`Instant`: the CPU clock of `/proc` ticks too coarsely for
/// one solve), shots and suctions of cold solves, one by one.
fn timed_cold(ly: &LaplaceYoung, cases: &[Case]) -> (Vec<f64>, Vec<usize>, Vec<f64>) {
    let (mut times, mut shots, mut suctions) = (vec![], vec![], vec![]);
    for c in cases {
        SHOTS.store(0, Ordering::Relaxed);
        let t = std::time::Instant::now();
        let (_, u) = black_box(cold_solves(ly, std::slice::from_ref(c)))[0];
        times.push(t.elapsed().as_secs_f64());
        shots.push(SHOTS.load(Ordering::Relaxed));
        suctions.push(u);
    }
    (times, shots, suctions)
}

fn quantile(x: &[f64], q: f64) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// Mean CPU time of the cases solved in one batch, with the per-solve wall-time quantiles.
fn report(ly: &LaplaceYoung, what: &str, cases: &[Case], times: &[f64], shots: &[usize]) {
    let n = times.len().max(1) as f64;
    let t = cpu_seconds();
    black_box(cold_solves(ly, cases));
    let cpu = (cpu_seconds() - t) / n;
    println!(
        "{what}: {} solves, mean {:.0} us CPU; wall per solve median {:.0} us, p90 {:.0} us, max {:.0} us; {:.1} shots/solve",
        times.len(),
        cpu * 1e6,
        quantile(times, 0.5) * 1e6,
        quantile(times, 0.9) * 1e6,
        quantile(times, 1.0) * 1e6,
        shots.iter().sum::<usize>() as f64 / n,
    );
}

fn main() {
    let ly = LaplaceYoung::default();
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--cold-only") {
        let n = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(100);
        let cases = issue_cases(&ly, n);
        let t = cpu_seconds();
        let out = cold_solves(&ly, &cases);
        let dt = cpu_seconds() - t;
        let negative = out.iter().filter(|(_, u)| *u <= 0.0).count();
        println!(
            "cold solves, issue domain: {n} ({negative} at uc <= 0), {:.0} us each",
            dt / n as f64 * 1e6
        );
        return;
    }

    if args.iter().any(|a| a == "--lookup-only") {
        // A coarse table (no refinement, few error points: quick under callgrind); the
        // lookup runs the same code, a 4 x 4 x 4 stencil, whatever the node counts.
        let theta = 10f64.to_radians();
        let spec = VolumeTableSpec {
            nodes: (5, 6, 16),
            target_error: 0.09,
            check_points: 8,
            ..VolumeTableSpec::new(theta, (1.0, 1.2), (1e-4, 1e-2))
        };
        let table = VolumeTable::build(spec).unwrap();
        let mut rng = Lcg(2017);
        let queries: Vec<(f64, f64, f64)> = (0..200)
            .map(|_| {
                let r1 = 1.25e-4;
                let r2 = r1 * (1.0 + 0.2 * rng.next());
                let vol = (1e-4f64.ln() + 100f64.ln() * rng.next()).exp() * r1.powi(3);
                let dr = table.rupture_distance(r1, r2, vol).unwrap();
                (r2, 0.9 * rng.next() * dr, vol)
            })
            .collect();
        let reps = 20;
        black_box(lookups(&table, &queries, reps));
        println!("volume table lookups: {}", reps * queries.len());
        return;
    }

    // Issue domain: per-solve distribution, by sign of the suction.
    let cases = issue_cases(&ly, 200);
    let (times, shots, u) = timed_cold(&ly, &cases);
    report(
        &ly,
        "cold exact solve, issue domain",
        &cases,
        &times,
        &shots,
    );
    for (pos, what) in [(true, "  of which uc > 0"), (false, "  of which uc <= 0")] {
        let idx: Vec<usize> = (0..u.len()).filter(|&i| (u[i] > 0.0) == pos).collect();
        let sub: Vec<Case> = idx.iter().map(|&i| cases[i]).collect();
        let t: Vec<f64> = idx.iter().map(|&i| times[i]).collect();
        let s: Vec<usize> = idx.iter().map(|&i| shots[i]).collect();
        report(&ly, what, &sub, &t, &s);
    }

    // DEM-like inputs (as the earlier benchmark).
    let theta = 10f64.to_radians();
    let mut rng = Lcg(2017);
    let n = 200;
    let t = cpu_seconds();
    let cases: Vec<Case> = (0..n)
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
    let (times, shots, _) = timed_cold(&ly, &cases);
    report(
        &ly,
        "cold exact solve, DEM-like (ratio 1-1.2, 10 deg, V/R1^3 1e-4-1e-2)",
        &cases,
        &times,
        &shots,
    );
    let cold = cold_solves(&ly, &cases);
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
    black_box(lookups(&table, &queries, reps));
    let per_lookup = (cpu_seconds() - t) / (reps * n) as f64;
    println!(
        "constant-volume rupture distance (DEM-like): {:.0} us",
        per_rupture * 1e6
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
