//! The performance-related contracts of the pair loop: a slot stores only histories (a
//! law without torques adds none and moves nothing differently), the per-pair results
//! rebuilt from them add up to the particle forces, and the stage timers account for the
//! step loop.
// Axis loops index several arrays at once: clearer with an index than zipped iterators.
#![allow(clippy::needless_range_loop)]
use pendular_core::contact::{Material, PairForce, PairGeometry, PairLaw};
use pendular_core::geometry::scale;
use pendular_core::packing::Packing;
use pendular_core::simulation::{LawSlot, PairPart, SimOptions, Simulation};

/// A central attraction between pairs closer than 0.1 (R1 + R2): no torques, no history.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Central {
    f0: f64,
    torque_free: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct CentralNoTorque(Central);

impl PairLaw for Central {
    type History = ();
    const NAME: &'static str = "central";
    const HISTORY_LEN: usize = 0;
    fn range(&self, r1: f64, r2: f64) -> f64 {
        0.1 * (r1 + r2)
    }
    fn evaluate(&self, g: &PairGeometry, _h: &mut ()) -> PairForce {
        PairForce {
            force: scale(g.normal, -self.f0),
            active: true,
            ..Default::default()
        }
    }
    fn flip_history(_h: &()) {}
    fn history_to_f64(_h: &(), _out: &mut Vec<f64>) {}
    fn history_from_f64(_v: &[f64]) {}
    fn params_to_f64(&self) -> Vec<f64> {
        vec![self.f0, self.torque_free as u8 as f64]
    }
}

impl PairLaw for CentralNoTorque {
    type History = ();
    const NAME: &'static str = "central";
    const HISTORY_LEN: usize = 0;
    const HAS_TORQUE: bool = false;
    fn range(&self, r1: f64, r2: f64) -> f64 {
        self.0.range(r1, r2)
    }
    fn evaluate(&self, g: &PairGeometry, h: &mut ()) -> PairForce {
        self.0.evaluate(g, h)
    }
    fn flip_history(_h: &()) {}
    fn history_to_f64(_h: &(), _out: &mut Vec<f64>) {}
    fn history_from_f64(_v: &[f64]) {}
    fn params_to_f64(&self) -> Vec<f64> {
        self.0.params_to_f64()
    }
}

fn sim() -> Simulation {
    // A dense packing with contacts: the committed 1000-sphere benchmark packing.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/packings/table1_N1000.csv");
    let pk: Packing = pendular_core::io::load_packing(&path, 1e-2).unwrap();
    let mat = Material::new(10e6, 0.21, 20.0, 2500.0).unwrap();
    Simulation::new(
        &pk,
        mat,
        SimOptions {
            threads: Some(2),
            ..SimOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn a_law_without_torques_stores_none_and_moves_the_particles_the_same() {
    let law = Central {
        f0: 1e-4,
        torque_free: true,
    };
    let mut a = sim();
    let mut b = sim();
    a.add_pair_part(Box::new(LawSlot::new(law))).unwrap();
    b.add_pair_part(Box::new(LawSlot::new(CentralNoTorque(law))))
        .unwrap();
    a.run(200).unwrap();
    b.run(200).unwrap();
    let sa = a.part::<Central>().unwrap();
    let sb = b.part::<CentralNoTorque>().unwrap();
    // No slot stores per-pair torques (the pass adds them straight into the particles).
    assert_eq!(sb.heap_bytes(), sa.heap_bytes());
    // Skipping the zero torques changes no bit of the motion.
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.forces(), b.forces());
    assert_eq!(a.angular_velocities(), b.angular_velocities());
    // Some bridges act (the test would be empty otherwise).
    assert!(sb.active_count(&b.context()) > 100);
}

#[test]
fn per_pair_results_rebuilt_from_histories_add_up_to_the_particle_forces() {
    let mut s = sim();
    s.add_pair_part(Box::new(LawSlot::new(CentralNoTorque(Central {
        f0: 1e-4,
        torque_free: true,
    }))))
    .unwrap();
    s.run(50).unwrap();
    let ctx = s.context();
    let geo = s.pair_geometries();
    let contact = s.contact_part().forces(&ctx);
    let central = s.extra_parts()[0].forces(&ctx);
    assert_eq!(contact.len(), s.pairs().len());
    let n_active = contact.iter().filter(|f| f.active).count();
    assert_eq!(n_active, s.contact_count());
    assert!(n_active > 1000);
    assert_eq!(
        central.iter().filter(|f| f.active).count(),
        s.extra_parts()[0].active_count(&ctx)
    );
    // An inactive pair has no force.
    assert!(contact
        .iter()
        .chain(&central)
        .filter(|f| !f.active)
        .all(|f| f.force == [0.0; 3] && f.torque1 == [0.0; 3]));
    // The contact torques act at the contact point: T_1 = -(R_1 - overlap/2) n x F.
    for (g, f) in geo.iter().zip(&contact).filter(|(_, f)| f.active) {
        let nxf = pendular_core::geometry::cross(g.normal, f.force);
        let a1 = g.r1 + 0.5 * g.gap;
        for x in 0..3 {
            assert!(
                (f.torque1[x] + a1 * nxf[x]).abs()
                    <= 1e-12 * a1 * pendular_core::geometry::norm(f.force)
            );
        }
    }
    // Summed per particle, the rebuilt results give the pass's particle forces (user
    // order here); a reordered sum of n terms differs by at most ~n eps sum|terms|.
    let ids = s.ids().to_vec();
    let n = s.len();
    let (mut sum, mut scale_) = (vec![[0.0f64; 3]; n], vec![0.0f64; n]);
    for (k, p) in s.pairs().iter().enumerate() {
        for f in [&contact[k], &central[k]] {
            let (i, j) = (ids[p.i as usize] as usize, ids[p.j as usize] as usize);
            for x in 0..3 {
                sum[i][x] -= f.force[x];
                sum[j][x] += f.force[x];
            }
            let m = pendular_core::geometry::norm(f.force);
            scale_[i] += m;
            scale_[j] += m;
        }
    }
    let fs = s.forces();
    for q in 0..n {
        for x in 0..3 {
            assert!(
                (fs[q][x] - sum[q][x]).abs() <= 1e-13 * scale_[q],
                "particle {q}: {:?} vs {:?}",
                fs[q],
                sum[q]
            );
        }
    }
}

#[test]
fn stage_timers_account_for_the_run() {
    let mut s = sim();
    s.add_pair_part(Box::new(LawSlot::new(CentralNoTorque(Central {
        f0: 1e-4,
        torque_free: true,
    }))))
    .unwrap();
    s.reset_stage_times();
    let t0 = std::time::Instant::now();
    s.run(300).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let st = s.stage_times();
    let sum = st.integrate + st.neighbor + st.pairs + st.extra;
    // One extra law runs fused with the contact law: no separate pass.
    assert!(
        st.integrate > 0.0 && st.pairs > 0.0 && st.extra == 0.0,
        "{st:?}"
    );
    // The stages are timed inside the run, so their sum cannot exceed it; the untimed
    // rest (loop, stress sum for the check) is small, but on a shared machine only the
    // upper bound is a safe assertion.
    assert!(sum <= wall, "{sum} > {wall}");
    s.reset_stage_times();
    assert_eq!(s.stage_times().pairs, 0.0);
}
