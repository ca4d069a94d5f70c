//! Cost of a flip against a neighbour rebuild (issue 17): from a sheared state saved by
//! `benchmarks/cell_bench.py --cache DIR` (`DIR/tilted.state`), shear on to one step before
//! the flip, then time (best of `reps` copies, one thread) the step that flips, the same
//! step with flips off (no rebuild in it), and a plain rebuild of the neighbour list:
//! `cargo run --release -p pendular-core --example flip_cost -- DIR/tilted.state [reps]`.
use pendular_core::control::cell::ShearPlane;
use std::time::Instant;

fn best(reps: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..reps).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&args[1]);
    let reps: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(7);
    let factory = &pendular_core::capillary::law::part_factory;
    let mut sim = pendular_core::io::load_state(path, factory, Some(1)).unwrap();
    let h = sim.cell_matrix();
    let rate = sim.quasi_static_rate(0.05, 1e4).unwrap();
    sim.set_cell_control(&ShearPlane::parse("xy").unwrap().control(rate, Some(1e4)))
        .unwrap();
    // Steps to the flip (tilt h01 / h00 = 1/2), at rate * dt of shear strain a step.
    let need = (0.5 * h[0][0] - h[0][1]) / h[1][1] / (rate * sim.dt());
    sim.run(need.floor() as u64 - 3).unwrap();
    while {
        let mut probe = sim.clone();
        probe.run(1).unwrap();
        probe.flip_count() == sim.flip_count()
    } {
        sim.run(1).unwrap();
    }
    let step_flip = best(reps, || {
        let mut c = sim.clone();
        let t = Instant::now();
        c.run(1).unwrap();
        assert_eq!(c.flip_count(), sim.flip_count() + 1);
        t.elapsed().as_secs_f64()
    });
    let step_plain = best(reps, || {
        let mut c = sim.clone();
        c.set_flips_enabled(false);
        let b = c.neighbor_builds();
        let t = Instant::now();
        c.run(1).unwrap();
        let e = t.elapsed().as_secs_f64();
        assert_eq!(
            c.neighbor_builds(),
            b,
            "the plain step rebuilt: pick another step"
        );
        e
    });
    let rebuild = best(reps, || {
        let mut c = sim.clone();
        let t = Instant::now();
        c.rebuild_neighbors();
        t.elapsed().as_secs_f64()
    });
    println!(
        "{} spheres, {} pairs: step with flip {:.2} ms, step without {:.2} ms, flip = {:.2} ms; rebuild {:.2} ms; flip / rebuild = {:.2} (best of {reps}, 1 thread)",
        sim.len(),
        sim.pair_count(),
        step_flip * 1e3,
        step_plain * 1e3,
        (step_flip - step_plain) * 1e3,
        rebuild * 1e3,
        (step_flip - step_plain) / rebuild
    );
}
