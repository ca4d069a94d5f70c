//! pendular's side of the side-by-side benchmark (issue 6): the peers' case on a packing
//! file, one JSON line per run (not a timed test).
//!
//! `cargo bench -p pendular-core --bench side_bench -- PACKING.csv dry|wet [--threads 1,2]
//!  [--warmup W] [--steps S] [--tile NX NY NZ] [--suction UC] [--cache DIR]`
//!
//! The case is the one `benchmarks/peers/yade_bench.py` and `liggghts_bench.py` run:
//! kn = 10 MPa x 4 R1 R2/(R1+R2), kt/kn = 0.21, friction 20 deg, density 2500 kg/m³,
//! Cundall damping 0.2, dt = 7e-7 s, fixed periodic cell, no gravity. Wet: exact
//! Laplace-Young bridges (error-controlled table) at uc = 10 kPa, gamma = 0.073 N/m,
//! theta = 10 deg, rule `equilibrium` (bridges on every pair below rupture: distant
//! bridges included), overlap `zero`. After W warm-up steps, S steps are timed: wall
//! clock, process CPU time (all threads, /proc/self/stat) and the wall time per stage of
//! the step (`Simulation::stage_times`). `vm_hwm_kib` is the process's peak resident set.
use pendular_core::capillary::law::{BridgeRule, CapillarySettings, OverlapRule};
use pendular_core::contact::Material;
use pendular_core::packing::Packing;
use pendular_core::simulation::{SimOptions, Simulation};
use std::path::PathBuf;
use std::time::Instant;

/// CPU time of the whole process [s] (user + system, all threads), clock ticks of 10 ms.
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let Some(p) = s.rfind(')') else {
        return f64::NAN;
    };
    let f: Vec<&str> = s[p + 2..].split_whitespace().collect();
    let tick = |k: usize| {
        f.get(k)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (tick(11) + tick(12)) / 100.0
}

/// A field of /proc/self/status in KiB (VmHWM: peak resident set, VmRSS: now).
fn status_kib(key: &str) -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn tile(pk: &Packing, t: [usize; 3]) -> Packing {
    let mut c = Vec::new();
    let mut r = Vec::new();
    for a in 0..t[0] {
        for b in 0..t[1] {
            for d in 0..t[2] {
                for (x, &rad) in pk.centers.iter().zip(&pk.radii) {
                    c.push([
                        x[0] + a as f64 * pk.cell[0],
                        x[1] + b as f64 * pk.cell[1],
                        x[2] + d as f64 * pk.cell[2],
                    ]);
                    r.push(rad);
                }
            }
        }
    }
    let cell = [
        pk.cell[0] * t[0] as f64,
        pk.cell[1] * t[1] as f64,
        pk.cell[2] * t[2] as f64,
    ];
    // The tiles keep the overlaps of the source packing (loaded with a 1e-2 tolerance).
    Packing::from_arrays(c, r, cell, 0.5).expect("tiled packing")
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let usage = "side_bench PACKING.csv dry|wet [--threads 1,2] [--warmup W] [--steps S] [--tile NX NY NZ] [--suction UC] [--cache DIR]";
    let path = PathBuf::from(args.first().expect(usage));
    // `cargo bench` runs in the crate's folder: a relative path given from the workspace
    // root (as the README does) is found there too.
    let path = if path.is_relative() && !path.exists() {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(&path)
    } else {
        path
    };
    let case = args.get(1).expect(usage).clone();
    assert!(
        case == "dry" || case == "wet",
        "case is '{case}'; valid: dry, wet"
    );
    let (mut threads, mut warmup, mut steps, mut tiles, mut suction, mut cache) = (
        vec![1usize, 2],
        100u64,
        500u64,
        [1usize; 3],
        10e3,
        None::<PathBuf>,
    );
    let mut k = 2;
    while k < args.len() {
        let v = |o: usize| {
            args.get(k + o)
                .unwrap_or_else(|| panic!("{} needs a value; {usage}", args[k]))
                .clone()
        };
        match args[k].as_str() {
            "--threads" => {
                threads = v(1)
                    .split(',')
                    .map(|t| t.parse().expect("--threads 1,2"))
                    .collect()
            }
            "--warmup" => warmup = v(1).parse().expect("--warmup W"),
            "--steps" => steps = v(1).parse().expect("--steps S"),
            "--suction" => suction = v(1).parse().expect("--suction Pa"),
            "--cache" => cache = Some(PathBuf::from(v(1))),
            "--tile" => {
                tiles = [
                    v(1).parse().expect("NX"),
                    v(2).parse().expect("NY"),
                    v(3).parse().expect("NZ"),
                ];
                k += 2;
            }
            a => panic!("unknown argument '{a}'; {usage}"),
        }
        k += 2;
    }
    let pk = pendular_core::io::load_packing(&path, 1e-2).expect("packing");
    let pk = if tiles != [1, 1, 1] {
        tile(&pk, tiles)
    } else {
        pk
    };
    let n = pk.len();
    eprintln!(
        "memory after the packing: VmHWM {} KiB, VmRSS {} KiB",
        status_kib("VmHWM:"),
        status_kib("VmRSS:")
    );
    let mat = Material::new(10e6, 0.21, 20.0, 2500.0).unwrap();
    let opts = SimOptions {
        dt: Some(7e-7),
        damping: 0.2,
        ..SimOptions::default()
    };
    let t0 = Instant::now();
    let mut base = Simulation::new(&pk, mat, opts).expect("simulation");
    eprintln!(
        "memory after Simulation::new: VmHWM {} KiB, VmRSS {} KiB",
        status_kib("VmHWM:"),
        status_kib("VmRSS:")
    );
    if case == "wet" {
        let s = CapillarySettings::new(
            suction,
            0.073,
            10f64.to_radians(),
            BridgeRule::Equilibrium,
            OverlapRule::Zero,
        )
        .unwrap();
        base.set_suction(s, cache.as_deref()).expect("set_suction");
    }
    let setup = t0.elapsed().as_secs_f64();
    eprintln!(
        "memory after set-up: VmHWM {} KiB, VmRSS {} KiB",
        status_kib("VmHWM:"),
        status_kib("VmRSS:")
    );
    // The last run takes the base state instead of a copy, so a single-thread-count run's
    // peak resident set holds one simulation (the memory measurement).
    let mut base = Some(base);
    for (idx, &t) in threads.iter().enumerate() {
        let mut s = if idx + 1 == threads.len() {
            base.take().unwrap()
        } else {
            base.as_ref().unwrap().clone()
        };
        s.set_threads(Some(t)).unwrap();
        s.run(warmup).unwrap();
        s.reset_stage_times();
        let b0 = s.neighbor_builds();
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        s.run(steps).unwrap();
        let wall = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - c0;
        let st = s.stage_times();
        // Bits of every position and force after the run (user order): equal checksums
        // mean bit-identical runs (thread counts, code changes).
        let mut h: u64 = 0xcbf29ce484222325;
        for v in s.positions().iter().chain(s.forces().iter()) {
            for x in v {
                h = (h ^ x.to_bits()).wrapping_mul(0x100000001b3);
            }
        }
        let ps = (n as u64 * steps) as f64;
        let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        println!(
            "{{\"code\": \"pendular\", \"case\": \"{case}\", \"n\": {n}, \"workers\": {t}, \"warmup\": {warmup}, \"steps\": {steps}, \
\"wall_s\": {wall:.6}, \"cpu_s\": {cpu:.3}, \"particle_steps_per_s\": {:.6e}, \"particle_steps_per_cpu_s\": {}, \
\"rebuilds\": {}, \"pairs\": {}, \"contacts\": {}, \"bridges\": {}, \"memory_bytes_per_particle\": {:.1}, \"vm_hwm_kib\": {}, \"vm_rss_kib\": {}, \
\"setup_s\": {setup:.3}, \"stage_s\": {{\"integrate\": {:.6}, \"neighbor\": {:.6}, \"pairs\": {:.6}, \"extra\": {:.6}}}, \
\"checksum\": \"{h:016x}\", \"loadavg\": \"{}\"}}",
            ps / wall,
            // CPU time comes in 10 ms ticks: a very short run can show none (JSON null).
            if cpu > 0.0 { format!("{:.6e}", ps / cpu) } else { "null".to_string() },
            s.neighbor_builds() - b0,
            s.pair_count(),
            s.contact_count(),
            s.bridge_count(),
            s.memory_bytes() as f64 / n as f64,
            status_kib("VmHWM:"),
            status_kib("VmRSS:"),
            st.integrate,
            st.neighbor,
            st.pairs,
            st.extra,
            load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
        );
    }
}
