//! Particle-steps per second of the dry engine on dense packings (not a timed test).
//!
//! `cargo bench -p pendular-core --bench engine_bench -- [N ...] [--steps S] [--threads T,T]`
//! (defaults: N = 1000 10000, S = 2000, threads 1,2). Each packing is generated loose
//! (seed 1, Table 1 sizes), compacted fast to 10 kPa with 5 deg friction (working friction 20 deg restored), then
//! timed for S steps under stress control at 10 kPa (quasi-static rate bound), starting
//! from the same state for every thread count. Prints one line per (N, threads).
use pendular_core::contact::Material;
use pendular_core::control::AxisControl;
use pendular_core::packing::Packing;
use pendular_core::simulation::experiments::IsotropicOptions;
use pendular_core::simulation::{SimOptions, Simulation};
use std::time::Instant;

/// CPU time of the whole process [s] (user + system, all threads) from /proc/self/stat,
/// in clock ticks of 10 ms; `None` off Linux. On a shared machine, particle-steps per
/// CPU-second of a 1-thread run is the load-independent measure of single-core speed.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let mut sizes: Vec<usize> = Vec::new();
    let mut steps: u64 = 2000;
    let mut threads: Vec<usize> = vec![1, 2];
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut k = 0;
    while k < args.len() {
        match args[k].as_str() {
            "--steps" => {
                steps = args[k + 1].parse().expect("--steps S");
                k += 1;
            }
            "--threads" => {
                threads = args[k + 1]
                    .split(',')
                    .map(|t| t.parse().expect("--threads 1,2"))
                    .collect();
                k += 1;
            }
            "--bench" => {}
            a => sizes.push(a.parse().expect("N")),
        }
        k += 1;
    }
    if sizes.is_empty() {
        sizes = vec![1000, 10000];
    }
    let mat = Material::new(10e6, 0.21, 20.0, 2500.0).unwrap();
    println!(
        "{:>8} {:>7} {:>8} {:>12} {:>9} {:>14} {:>9} {:>7} {:>8} {:>9}",
        "N",
        "threads",
        "steps",
        "p-steps/s",
        "wall_s",
        "p-steps/cpu-s",
        "rebuilds",
        "Z",
        "pairs/N",
        "B/part"
    );
    for &n in &sizes {
        let pk = Packing::random(n, 0.25e-3, 0.30e-3, 1, 0.3).unwrap();
        let mut sim = Simulation::new(&pk, mat, SimOptions::default()).unwrap();
        // Fast compaction to a dense state (not quasi-static; only the state matters).
        let mut o = IsotropicOptions::new(10e3);
        o.inertial_number = 0.05;
        o.unbalanced_tol = 0.05;
        o.stress_tol = 0.03;
        o.max_steps = 200_000;
        o.compaction_friction_deg = Some(5.0);
        let t0 = Instant::now();
        let rep = sim.compress_isotropic(&o, None).unwrap();
        eprintln!(
            "N = {n}: compacted in {} steps, {:.1} s, e = {:.4}, Z = {:.3}",
            rep.steps,
            t0.elapsed().as_secs_f64(),
            rep.void_ratio,
            rep.coordination
        );
        for k in 0..3 {
            sim.set_axis_control(k, AxisControl::Stress(10e3)).unwrap();
        }
        if std::env::var("PENDULAR_BENCH_REBUILD").is_ok() {
            let mut s = sim.clone();
            s.set_threads(Some(1)).unwrap();
            let t0 = Instant::now();
            for _ in 0..200 {
                s.rebuild_neighbors();
            }
            eprintln!(
                "rebuild: {:.3} ms each",
                t0.elapsed().as_secs_f64() * 1e3 / 200.0
            );
        }
        for &t in &threads {
            let mut s = sim.clone();
            s.set_threads(Some(t)).unwrap();
            s.run(50).unwrap(); // warm the pool and caches
            let b0 = s.neighbor_builds();
            let c0 = cpu_seconds();
            let t0 = Instant::now();
            s.run(steps).unwrap();
            let wall = t0.elapsed().as_secs_f64();
            let cpu = match (c0, cpu_seconds()) {
                (Some(a), Some(b)) if b > a => format!("{:.4e}", n as f64 * steps as f64 / (b - a)),
                _ => "-".to_string(),
            };
            println!(
                "{:>8} {:>7} {:>8} {:>12.4e} {:>9.3} {:>14} {:>9} {:>7.3} {:>8.2} {:>9.0}",
                n,
                t,
                steps,
                n as f64 * steps as f64 / wall,
                wall,
                cpu,
                s.neighbor_builds() - b0,
                s.coordination(),
                s.pair_count() as f64 / n as f64,
                s.memory_bytes() as f64 / n as f64
            );
        }
    }
}
