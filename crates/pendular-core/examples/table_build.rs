//! Build a bridge table and report its build time, measured error and lookup speed.
//! `cargo run --release -p pendular-core --example table_build -- THETA_DEG R_LO R_HI U_LO U_HI`
use pendular_core::capillary::table::*;
use std::time::Instant;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().expect("numbers")).collect();
    let a = if a.len() == 5 { a } else { vec![10.0, 1.0, 2.0, 0.5, 200.0] };
    let spec = TableSpec::new(a[0].to_radians(), (a[1], a[2]), (a[3], a[4]));
    let t = BridgeTable::build(spec).expect("build");
    println!("nodes {:?} build {:.2} s threads {}", t.spec.nodes, t.build_seconds, rayon::current_num_threads());
    let e = t.max_relative_error;
    for (n, v) in QUANTITY_NAMES.iter().zip(e.max) { println!("  max rel err {n:12} {v:.2e}"); }
    println!("  max rel err rupture_distance {:.2e} over {} points", e.rupture_distance, e.points);
    // Lookup timing: a fixed sequence of pairs, one core.
    let n = 2_000_000;
    let r1 = 1e-4;
    let uc = 0.5 * (a[3] * a[4]).sqrt() * 0.073 / r1;
    let dr = t.rupture_distance(r1, 1.3e-4, uc, 0.073).unwrap();
    let start = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        let d = dr * ((i % 1000) as f64 / 1000.0);
        if let Lookup::Bridge(b) = t.lookup(r1, 1.3e-4 + 1e-9 * (i % 7) as f64, d, uc, 0.073) { acc += b.force; }
    }
    let full = start.elapsed().as_secs_f64() / n as f64 * 1e9;
    let start = Instant::now();
    for i in 0..n {
        let d = dr * ((i % 1000) as f64 / 1000.0);
        if let Ok(Some(f)) = t.force(r1, 1.3e-4 + 1e-9 * (i % 7) as f64, d, uc, 0.073) { acc += f; }
    }
    let force = start.elapsed().as_secs_f64() / n as f64 * 1e9;
    println!("lookup (all quantities) {full:.1} ns, force only {force:.1} ns ({acc:.3e})");
}
