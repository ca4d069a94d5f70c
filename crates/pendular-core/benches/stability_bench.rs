//! Cost of the stability checks of `Simulation::run` (issue 12): one run of a packing
//! file servoed to 10 kPa on one thread, with the checks every `EVERY` steps (0: off).
//! Meant for `valgrind --tool=callgrind` (instruction counts), not a timed test:
//!
//! `cargo bench -p pendular-core --bench stability_bench -- PACKING.csv EVERY STEPS`
use pendular_core::contact::Material;
use pendular_core::control::AxisControl;
use pendular_core::simulation::{SimOptions, Simulation, StabilityLimits};
use std::path::PathBuf;

fn main() {
    let usage = "usage: stability_bench PACKING.csv EVERY STEPS";
    let a: Vec<String> = std::env::args()
        .skip(1)
        .filter(|s| s != "--bench")
        .collect();
    let path = PathBuf::from(a.first().expect(usage));
    // `cargo bench` runs in the crate's folder: accept paths from the workspace root.
    let path = if path.is_relative() && !path.exists() {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(&path)
    } else {
        path
    };
    let every: u64 = a.get(1).expect(usage).parse().expect(usage);
    let steps: u64 = a.get(2).expect(usage).parse().expect(usage);
    let pk = pendular_core::io::load_packing(&path, 0.02).expect("packing");
    let m = Material::new(10e6, 0.21, 20.0, 2500.0).unwrap();
    let opts = SimOptions {
        threads: Some(1),
        ..Default::default()
    };
    let mut sim = Simulation::new(&pk, m, opts).unwrap();
    sim.set_stability_limits(StabilityLimits {
        check_every: every,
        ..Default::default()
    })
    .unwrap();
    for k in 0..3 {
        sim.set_axis_control(k, AxisControl::Stress(1e4)).unwrap();
    }
    let t = std::time::Instant::now();
    sim.run(steps).unwrap();
    println!(
        "{{\"check_every\": {every}, \"steps\": {steps}, \"wall_s\": {:.3}, \"void_ratio\": {:.17e}}}",
        t.elapsed().as_secs_f64(),
        sim.void_ratio()
    );
}
