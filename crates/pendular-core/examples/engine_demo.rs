//! Compress a random packing to 10 kPa toward e = 0.61 and print the result:
//! `cargo run --release -p pendular-core --example engine_demo -- [n] [seed]`.
use pendular_core::contact::Material;
use pendular_core::packing::Packing;
use pendular_core::simulation::experiments::IsotropicOptions;
use pendular_core::simulation::{SimOptions, Simulation};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1000);
    let seed: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1);
    let pk = Packing::random(n, 0.25e-3, 0.30e-3, seed, 0.3).unwrap();
    let mat = Material::new(10e6, 0.21, 20.0, 2500.0).unwrap();
    let mut sim = Simulation::new(&pk, mat, SimOptions::default()).unwrap();
    let t0 = std::time::Instant::now();
    let mut opts = IsotropicOptions::new(10e3);
    opts.void_ratio = Some(0.61);
    let mut last = 0u64;
    let mut cb = |p: &pendular_core::simulation::experiments::Progress<'_>| {
        if p.step - last >= 2000 {
            last = p.step;
            eprintln!(
                "{} step {} p {:.1} e {:.4} unb {:.3e} phi {:.2}",
                p.stage, p.step, p.mean_stress, p.void_ratio, p.unbalanced, p.friction_deg
            );
        }
        true
    };
    let rep = sim.compress_isotropic(&opts, Some(&mut cb)).unwrap();
    let el = t0.elapsed().as_secs_f64();
    println!("{rep:?}");
    println!(
        "wall {el:.2} s, {:.3e} particle-steps/s, builds {}",
        rep.steps as f64 * n as f64 / el,
        sim.neighbor_builds()
    );
}
