use pendular_core::capillary::laplace_young::*;
use std::sync::atomic::Ordering::Relaxed;
use std::time::Instant;
fn main() {
    let cases = [(1e-4, 1.2e-4, 1e-6, 0.17, 14600.0), (1e-4, 1e-4, 0.0, 0.0, 1000.0), (1e-4, 5e-4, 5e-6, 0.5, 300.0), (1e-4, 2e-4, 2e-5, 0.1, 20000.0)];
    let refs: Vec<Bridge> = cases.iter().map(|c| LaplaceYoung::with_tolerance(1e-13).unwrap().solve(c.0,c.1,c.2,c.3,c.4,0.073).unwrap()).collect();
    for tol in [1e-8, 1e-9, 1e-10, 1e-11, 1e-12] {
        let ly = LaplaceYoung::with_tolerance(tol).unwrap();
        let mut worst: f64 = 0.0;
        SHOTS.store(0, Relaxed);
        let t = Instant::now();
        for (c, r) in cases.iter().zip(&refs) {
            let b = ly.solve(c.0,c.1,c.2,c.3,c.4,0.073).unwrap();
            for (x, y) in [(b.force, r.force), (b.volume, r.volume), (b.delta1, r.delta1), (b.area, r.area), (b.nn33, r.nn33), (b.neck_radius, r.neck_radius)] {
                worst = worst.max(((x - y) / y).abs());
            }
        }
        println!("tol {tol:e}: worst rel err {worst:.2e}, {:.1} us/solve, shots {}", t.elapsed().as_secs_f64()/4.0*1e6, SHOTS.load(Relaxed) as f64/4.0);
    }
}
