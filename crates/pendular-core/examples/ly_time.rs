use pendular_core::capillary::laplace_young::*;
use std::sync::atomic::Ordering::Relaxed;
use std::time::Instant;
fn main() {
    let ly = LaplaceYoung::default();
    let p = Dimensionless { ratio: 1.2, suction: 20.0, theta: 0.17 };
    let t = Instant::now();
    let n = 2000;
    let mut acc = 0.0;
    for i in 0..n { acc += shoot(&p, 0.2 + 1e-5 * i as f64, 1e-11).unwrap().distance; }
    println!("shoot {:.2} us {acc}", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    let n = 300;
    SHOTS.store(0, Relaxed);
    for i in 0..n { acc += ly.rupture_dimensionless(&Dimensionless{suction: 20.0 + 0.01 * i as f64, ..p}).unwrap().distance; }
    println!("rupture {:.2} us shots {}", t.elapsed().as_secs_f64() / n as f64 * 1e6, SHOTS.load(Relaxed) as f64 / n as f64);
    let t = Instant::now();
    let mut nev = 0;
    SHOTS.store(0, Relaxed);
    for i in 0..n { let b = ly.solve(1e-4, 1.2e-4, 1e-6 * (i % 5) as f64, 0.17, 14600.0 + i as f64, 0.073).unwrap(); if b.exists { nev += 1; acc += b.force; } }
    println!("solve {:.2} us ({nev}) shots {} {acc}", t.elapsed().as_secs_f64() / n as f64 * 1e6, SHOTS.load(Relaxed) as f64 / n as f64);
}
