//! Physics and engine-property tests of the dry DEM engine.
use pendular_core::contact::Material;
use pendular_core::control::AxisControl;
use pendular_core::geometry::{Mat3, Vec3};
use pendular_core::packing::{Packing, SplitMix64};
use pendular_core::simulation::experiments::IsotropicOptions;
use pendular_core::simulation::{SimOptions, Simulation};

fn table1() -> Material {
    Material::new(10e6, 0.21, 20.0, 2500.0).unwrap()
}

/// Two equal spheres (R = 0.1 mm) approaching head-on at +-v along x in a 2 mm cell.
/// Returns the relative speed after separation over the one before.
fn restitution(damping: f64, dt_safety: f64) -> f64 {
    let r = 1e-4;
    let l = 2e-3;
    let pk = Packing::from_arrays(
        vec![[0.8e-3, 1e-3, 1e-3], [0.8e-3 + 2.0 * r + 1e-7, 1e-3, 1e-3]],
        vec![r, r],
        [l; 3],
        0.02,
    )
    .unwrap();
    let opts = SimOptions {
        damping,
        dt_safety,
        ..Default::default()
    };
    let mut sim = Simulation::new(&pk, table1(), opts).unwrap();
    let v = 0.02;
    sim.set_velocities(&[[v, 0.0, 0.0], [-v, 0.0, 0.0]])
        .unwrap();
    let mut touched = false;
    for _ in 0..200_000 {
        sim.run(1).unwrap();
        let c = sim.contact_count();
        if c > 0 {
            touched = true;
        }
        if touched && c == 0 {
            break;
        }
    }
    assert!(touched);
    let vel = sim.velocities();
    let e = (vel[1][0] - vel[0][0]) / (2.0 * v);
    eprintln!("restitution (damping {damping}, dt_safety {dt_safety}): {e:.6}");
    e
}

#[test]
fn impact_without_damping_conserves_energy() {
    // Leapfrog is symplectic: the only error is where the contact starts and ends
    // inside a step, O(dt / contact time). At dt_safety = 0.02 (~110 steps a contact;
    // measured 1 - e = 9e-6) it is below 1e-4; at the default 0.3 (~7 steps, measured
    // 2.0e-2) below 3 %.
    let e_fine = restitution(0.0, 0.02);
    assert!((e_fine - 1.0).abs() < 1e-4, "e = {e_fine}");
    let e_default = restitution(0.0, 0.3);
    assert!((e_default - 1.0).abs() < 3e-2, "e = {e_default}");
}

#[test]
fn impact_with_local_damping_gives_documented_restitution() {
    // Cundall damping stiffens loading by (1 + l) and softens unloading by (1 - l):
    // e = sqrt((1 - l) / (1 + l)) = 0.8165 for l = 0.2. The sign switch of the damping
    // at maximum overlap falls inside a step: O(dt / contact time) error (measured
    // 3e-5 at dt_safety = 0.02), bounded here by 1e-3.
    let l = 0.2;
    let e = restitution(l, 0.02);
    let expect = ((1.0 - l) / (1.0 + l)).sqrt();
    assert!((e - expect).abs() < 1e-3, "e = {e}, expected {expect}");
}

fn pair_force(x1: Vec3, x2: Vec3, l: f64) -> (Vec3, Mat3) {
    let r = 1e-4;
    let pk = Packing::from_arrays(vec![x1, x2], vec![r, 1.2 * r], [l; 3], 0.02).unwrap();
    let sim = Simulation::new(&pk, table1(), SimOptions::default()).unwrap();
    let f = sim.forces();
    (f[1], sim.stress())
}

#[test]
fn pair_across_periodic_boundary_equals_bulk_pair() {
    let l = 2e-3;
    let d = [2.15e-4, 0.3e-4, -0.2e-4];
    let bulk1 = [1.0e-3, 1.0e-3, 1.0e-3];
    let (fb, sb) = pair_force(
        bulk1,
        [bulk1[0] + d[0], bulk1[1] + d[1], bulk1[2] + d[2]],
        l,
    );
    // Particle 1 near the upper corner, particle 2 through the boundary on all axes.
    let p1 = [l - 0.5e-4, l - 0.1e-4, 0.1e-4];
    let p2 = [p1[0] + d[0] - l, p1[1] + d[1] - l, p1[2] + d[2] + l];
    let (fp, sp) = pair_force(p1, p2, l);
    assert!(fb[0] > 0.0);
    // Positions pass through reduced coordinates: rounding of order 1e-16 L = 2e-19 m
    // on an overlap of ~1e-5 m, so agreement to 1e-10 relative is expected.
    for k in 0..3 {
        assert!(
            (fb[k] - fp[k]).abs() <= 1e-10 * fb[0].abs(),
            "{fb:?} vs {fp:?}"
        );
        for q in 0..3 {
            assert!((sb[k][q] - sp[k][q]).abs() <= 1e-10 * sb[0][0].abs());
        }
    }
}

/// A dense overlapping packing: a loose random one with radii inflated by 25 %.
fn dense(n: usize, seed: u64) -> Packing {
    let mut pk = Packing::random(n, 0.25e-3, 0.30e-3, seed, 0.3).unwrap();
    for r in pk.radii.iter_mut() {
        *r *= 1.25;
    }
    pk
}

#[test]
fn newton_third_law_total_force_vanishes() {
    let sim = Simulation::new(&dense(800, 2), table1(), SimOptions::default()).unwrap();
    assert!(sim.contact_count() > 1000);
    let f = sim.forces();
    let mut sum = [0.0; 3];
    let mut mag = 0.0;
    for v in &f {
        for k in 0..3 {
            sum[k] += v[k];
            mag += v[k].abs();
        }
    }
    // Each pair adds +F and -F: only summation rounding remains (~1e-16 per term).
    for k in 0..3 {
        assert!(sum[k].abs() < 1e-12 * mag, "{sum:?} vs {mag}");
    }
}

#[test]
fn stress_invariant_under_reordering_and_periodic_shift() {
    let pk = dense(600, 3);
    let s0 = Simulation::new(&pk, table1(), SimOptions::default())
        .unwrap()
        .stress();
    let n = pk.len();
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = SplitMix64::new(11);
    for k in (1..n).rev() {
        order.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
    }
    let shift = [0.31 * pk.cell[0], 0.77 * pk.cell[1], -0.12 * pk.cell[2]];
    let centers = order
        .iter()
        .map(|&k| std::array::from_fn(|a| pk.centers[k][a] + shift[a]))
        .collect();
    let radii = order.iter().map(|&k| pk.radii[k]).collect();
    let pk2 = Packing::from_arrays(centers, radii, pk.cell, 0.99).unwrap();
    let s1 = Simulation::new(&pk2, table1(), SimOptions::default())
        .unwrap()
        .stress();
    let scale = s0[0][0].abs();
    assert!(scale > 0.0);
    // Different summation order and shifted coordinates: rounding only, < 1e-11 relative.
    for p in 0..3 {
        for q in 0..3 {
            assert!(
                (s0[p][q] - s1[p][q]).abs() < 1e-11 * scale,
                "{s0:?} vs {s1:?}"
            );
        }
    }
}

#[test]
fn isotropic_compression_reaches_target_within_one_percent() {
    let pk = Packing::random(300, 0.25e-3, 0.30e-3, 4, 0.3).unwrap();
    let mut sim = Simulation::new(&pk, table1(), SimOptions::default()).unwrap();
    let rep = sim
        .compress_isotropic(&IsotropicOptions::new(10e3), None)
        .unwrap();
    assert!(rep.converged, "{rep:?}");
    for k in 0..3 {
        assert!((rep.stress[k][k] / 10e3 - 1.0).abs() < 0.01, "{rep:?}");
    }
    assert!(rep.unbalanced < 0.01);
    // A jammed frictional packing: Z between 4 (isostatic, infinite friction) and 6.
    assert!(rep.coordination > 3.5 && rep.coordination < 6.5, "{rep:?}");
    assert!(rep.void_ratio > 0.5 && rep.void_ratio < 0.9, "{rep:?}");
}

fn loaded(threads: Option<usize>) -> Simulation {
    let pk = Packing::random(500, 0.25e-3, 0.30e-3, 5, 0.3).unwrap();
    let opts = SimOptions {
        threads,
        ..Default::default()
    };
    let mut sim = Simulation::new(&pk, table1(), opts).unwrap();
    // Fast compaction (not quasi-static): contacts form within ~1000 steps.
    sim.set_max_strain_rate(300.0).unwrap();
    for k in 0..3 {
        sim.set_axis_control(k, AxisControl::Stress(10e3)).unwrap();
    }
    sim
}

fn assert_same(a: &Simulation, b: &Simulation) {
    assert_eq!(a.step_count(), b.step_count());
    assert_eq!(a.cell(), b.cell());
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.velocities(), b.velocities());
    assert_eq!(a.angular_velocities(), b.angular_velocities());
    assert_eq!(a.forces(), b.forces());
    assert_eq!(a.stress(), b.stress());
    assert_eq!(
        a.interactions("contact", false).unwrap(),
        b.interactions("contact", false).unwrap()
    );
}

#[test]
fn results_identical_with_one_and_two_threads() {
    let mut a = loaded(Some(1));
    let mut b = loaded(Some(2));
    a.run(4000).unwrap();
    b.run(4000).unwrap();
    assert!(a.neighbor_builds() > 3 && a.contact_count() > 100);
    assert_same(&a, &b);
}

#[test]
fn save_and_resume_is_bit_identical() {
    let mut a = loaded(None);
    a.run(3000).unwrap();
    a.set_axis_control(1, AxisControl::StrainRate(-20.0))
        .unwrap();
    let mut b = a.clone();
    a.run(1500).unwrap();
    b.run(700).unwrap();
    let path =
        std::env::temp_dir().join(format!("pendular-engine-test-{}.state", std::process::id()));
    b.save(&path).unwrap();
    let mut c = Simulation::load(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    c.run(800).unwrap();
    assert!(a.contact_count() > 100);
    assert_same(&a, &c);
    assert_eq!(a.controller(), c.controller());
}

/// Rebuild a copy of `a` now and check every contact survives with its force (and its
/// shift), flipped or not; returns how many pairs changed orientation.
fn check_rebuild_keeps_contacts(a: &Simulation) -> (Simulation, usize) {
    let before = a.interactions("contact", true).unwrap();
    let sheared = before
        .iter()
        .filter(|r| r.force.force[1].abs() > 0.0)
        .count();
    assert!(sheared > 100);
    let mut b = a.clone();
    b.rebuild_neighbors();
    let mut after = b.interactions("contact", true).unwrap();
    // Same interactions (user indices, shift for the user's positions), same forces. The
    // forces are rebuilt from the carried histories and the current geometry, whose branch
    // vector a rebuild recomputes from re-wrapped (and, for a flipped pair, swapped)
    // positions: equal to rounding, ~1e-15 relative; 1e-12 is far below what a lost or
    // wrongly flipped shear history would change (the shear force itself, ~10 % of |F|).
    let key = |r: &pendular_core::simulation::InteractionRecord| (r.i.min(r.j), r.i.max(r.j));
    let mut bsorted = before.clone();
    bsorted.sort_by_key(key);
    after.sort_by_key(key);
    assert_eq!(bsorted.len(), after.len());
    let close = |f: [f64; 3], g: [f64; 3]| {
        let m = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        (0..3).all(|k| (f[k] - g[k]).abs() <= 1e-12 * m)
    };
    let mut flipped = 0;
    for (x, y) in bsorted.iter().zip(&after) {
        assert_eq!(key(x), key(y));
        if x.i == y.i {
            assert!(
                close(x.force.force, y.force.force),
                "{:?} vs {:?}",
                x.force.force,
                y.force.force
            );
            assert_eq!(x.shift, y.shift);
        } else {
            assert!(
                close(x.force.force.map(|v| -v), y.force.force),
                "{:?} vs {:?}",
                x.force.force,
                y.force.force
            );
            assert_eq!(x.shift.map(|v| -v), y.shift);
            flipped += 1;
        }
    }
    (b, flipped)
}

#[test]
fn histories_survive_neighbour_rebuilds() {
    let mut a = loaded(None);
    a.run(3000).unwrap();
    a.set_axis_control(1, AxisControl::StrainRate(-20.0))
        .unwrap();
    a.run(300).unwrap();
    let (mut b, _) = check_rebuild_keeps_contacts(&a);
    // And the dynamics continue from them: only rounding differs (positions re-wrapped),
    // so the stress agrees to 1e-8 relative after 200 steps; a lost shear history would
    // change it by percents.
    let mut a2 = a.clone();
    a2.run(200).unwrap();
    b.run(200).unwrap();
    let (sa, sb) = (a2.stress(), b.stress());
    for p in 0..3 {
        for q in 0..3 {
            assert!(
                (sa[p][q] - sb[p][q]).abs() < 1e-8 * sa[1][1].abs(),
                "{sa:?} vs {sb:?}"
            );
        }
    }
    // Keep deforming until a rebuild reorders some contact's particles (particles that
    // crossed a sort cell since the last automatic rebuild), so the flipped branch, where
    // the shear history is carried reversed, is checked too.
    let mut flipped = 0;
    for _ in 0..40 {
        a.run(25).unwrap();
        flipped += check_rebuild_keeps_contacts(&a).1;
        if flipped > 0 {
            break;
        }
    }
    assert!(
        flipped > 0,
        "no contact changed orientation in 1000 steps: the flip is untested"
    );
}

#[test]
fn search_range_beyond_contact_lists_distant_pairs() {
    let pk = Packing::random(400, 0.25e-3, 0.30e-3, 6, 0.3).unwrap();
    let near = Simulation::new(
        &pk,
        table1(),
        SimOptions {
            skin: Some(1e-6),
            ..Default::default()
        },
    )
    .unwrap();
    let far = Simulation::new(
        &pk,
        table1(),
        SimOptions {
            skin: Some(1e-6),
            search_fraction: 0.25,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(far.pair_count() > near.pair_count() + 50);
    let radii = far.radii();
    let recs = far.interactions("contact", false).unwrap();
    let widest = recs
        .iter()
        .map(|r| r.gap / (radii[r.i as usize] + radii[r.j as usize]))
        .fold(0.0, f64::max);
    assert!(widest > 0.2 && widest < 0.25 + 1e-6 / 0.25e-3, "{widest}");
}

#[test]
fn bad_options_name_the_parameter() {
    let pk = Packing::random(20, 0.25e-3, 0.30e-3, 1, 0.3).unwrap();
    let e = Simulation::new(
        &pk,
        table1(),
        SimOptions {
            damping: 1.5,
            ..Default::default()
        },
    )
    .err()
    .unwrap();
    assert_eq!(e.parameter, "damping");
    let e = Simulation::new(
        &pk,
        table1(),
        SimOptions {
            threads: Some(0),
            ..Default::default()
        },
    )
    .err()
    .unwrap();
    assert_eq!(e.parameter, "threads");
    let mut sim = Simulation::new(&pk, table1(), SimOptions::default()).unwrap();
    assert_eq!(
        sim.set_friction(90.0).unwrap_err().parameter,
        "friction_deg"
    );
    assert_eq!(
        sim.set_axis_control(3, AxisControl::Stress(1.0))
            .unwrap_err()
            .parameter,
        "axis"
    );
    assert_eq!(sim.stress_part("capillary").unwrap_err().parameter, "part");
}
