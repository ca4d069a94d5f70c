//! Run a saved state for 5 + `n` steps on one thread (for instruction counts of a step:
//! `valgrind --tool=callgrind` of `n = 40` minus `n = 0`, benchmarks/RESULTS.md):
//! `cargo run --release -p pendular-core --example cell_steps -- STATE n`.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&a[1]);
    let n: u64 = a[2].parse().unwrap();
    let factory = &pendular_core::capillary::law::part_factory;
    let mut sim = pendular_core::io::load_state(path, factory, Some(1)).unwrap();
    sim.run(5).unwrap();
    sim.run(n).unwrap();
    println!(
        "coordination {:.4}, builds {}, steps {}",
        sim.coordination(),
        sim.neighbor_builds(),
        sim.step_count()
    );
}
