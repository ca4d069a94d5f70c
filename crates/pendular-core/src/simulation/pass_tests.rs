//! The coloured pair pass against a serial reference sum on states with contacts and
//! bridges, its schedule's invariant, and its independence of the thread count.
use super::*;
use crate::contact::{PairGeometry, PairLaw};
use crate::geometry::{norm, scale};
use crate::neighbor::SlabSchedule;

/// A central attraction within 10 % of the radii sum, no torques (like a bridge).
/// `K` tells the laws apart (a simulation takes each law name once).
#[derive(Debug, Clone)]
struct Pull<const K: usize> {
    f0: f64,
}

impl<const K: usize> PairLaw for Pull<K> {
    type History = ();
    const NAME: &'static str = ["pull0", "pull1", "pull2"][K];
    const HISTORY_LEN: usize = 0;
    const HAS_TORQUE: bool = false;
    fn range(&self, r1: f64, r2: f64) -> f64 {
        0.1 * (r1 + r2)
    }
    fn evaluate(&self, g: &PairGeometry, _h: &mut ()) -> PairForce {
        PairForce {
            force: scale(g.normal, -self.f0 * (1.0 + g.gap / g.r1)),
            active: true,
            ..Default::default()
        }
    }
    fn flip_history(_h: &()) {}
    fn history_to_f64(_h: &(), _out: &mut Vec<f64>) {}
    fn history_from_f64(_v: &[f64]) {}
    fn params_to_f64(&self) -> Vec<f64> {
        vec![self.f0]
    }
}

/// The committed 1000-sphere packing (7 grid layers: a 6-slab schedule), compacted to
/// 10 kPa with `extra` pull laws (contacts and bridges present).
fn state(extra: usize) -> Simulation {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/packings/table1_N1000.csv");
    let pk = crate::io::load_packing(&path, 1e-2).unwrap();
    let mut sim = Simulation::new(
        &pk,
        Material::new(10e6, 0.21, 20.0, 2500.0).unwrap(),
        SimOptions::default(),
    )
    .unwrap();
    let parts: [Box<dyn PairPart>; 3] = [
        Box::new(LawSlot::new(Pull::<0> { f0: 1e-4 })),
        Box::new(LawSlot::new(Pull::<1> { f0: 2e-4 })),
        Box::new(LawSlot::new(Pull::<2> { f0: 3e-4 })),
    ];
    for part in parts.into_iter().take(extra) {
        sim.add_pair_part(part).unwrap();
    }
    sim.set_max_strain_rate(300.0).unwrap();
    for k in 0..3 {
        sim.set_axis_control(k, AxisControl::Stress(10e3)).unwrap();
    }
    sim.run(600).unwrap();
    sim
}

/// Serial reference: every law's per-pair force (and the torques recomputed from it) added
/// pair after pair, law after law; and the sum of the magnitudes of every force term into
/// each particle [N].
fn reference(sim: &Simulation) -> (Vec<Vec3>, Vec<Vec3>, Vec<f64>) {
    let n = sim.p.force.len();
    let (mut f, mut t, mut sc) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![0.0; n]);
    let ctx = sim.context();
    for part in
        std::iter::once(&sim.contact as &dyn PairPart).chain(sim.extras.iter().map(|e| e.as_ref()))
    {
        for (k, p) in sim.nl.pairs.iter().enumerate() {
            let pf = part.pair_force(k, &law_slot::pair_geometry(&ctx, p));
            let (i, j) = (p.i as usize, p.j as usize);
            for x in 0..3 {
                f[i][x] -= pf.force[x];
                f[j][x] += pf.force[x];
                t[i][x] += pf.torque1[x];
                t[j][x] += pf.torque2[x];
            }
            sc[i] += norm(pf.force);
            sc[j] += norm(pf.force);
        }
    }
    (f, t, sc)
}

/// A copy of `sim` after one more pass from its state, with `threads` workers (the pass
/// updates histories, so each call starts from the same copy).
fn pass(sim: &Simulation, threads: usize) -> Simulation {
    let mut s = sim.clone();
    team::with_team(threads, |t| s.compute_forces(t));
    s
}

fn sums(s: &Simulation) -> (Vec<Vec3>, Vec<Vec3>) {
    (s.p.force.clone(), s.p.torque.clone())
}

#[test]
fn the_schedule_has_parallel_slabs_and_keeps_its_invariant() {
    let sim = state(1);
    let sc = &sim.nl.schedule;
    assert_eq!(sc.slabs() % 3, 0);
    assert!(sc.slabs() >= 6, "{} slabs", sc.slabs());
    assert_eq!(sc.colours(), 3);
    let ns = sc.slabs();
    let slab = |q: u32| sc.particle_offsets.partition_point(|&o| o <= q) - 1;
    for s in 0..ns {
        assert!(
            sc.particle_offsets[s] < sc.particle_offsets[s + 1],
            "slab {s} is empty"
        );
        assert_eq!(
            sc.pair_offsets[s],
            sim.nl.i_offsets[sc.particle_offsets[s] as usize]
        );
    }
    for (k, p) in sim.nl.pairs.iter().enumerate() {
        let (si, sj) = (slab(p.i), slab(p.j));
        assert!(sc.pair_offsets[si] as usize <= k && k < sc.pair_offsets[si + 1] as usize);
        let d = (sj + ns - si) % ns;
        assert!(
            d == 0 || d == 1 || d == ns - 1,
            "pair {k} joins slabs {si} and {sj} of {ns}"
        );
    }
}

#[test]
fn an_unsorted_particle_order_falls_back_to_one_slab() {
    let sim = state(0);
    let nl = &sim.nl;
    let good = SlabSchedule::new(
        &nl.pairs,
        &nl.i_offsets,
        &nl.ref_positions,
        nl.ref_cell.widths(),
        nl.max_cutoff,
    );
    assert_eq!(good, nl.schedule);
    // Reverse the particle order: z-layers now descend, so no slab split is valid.
    let n = nl.ref_positions.len() as u32;
    let rev: Vec<Vec3> = nl.ref_positions.iter().rev().copied().collect();
    let mut pairs: Vec<Pair> = nl
        .pairs
        .iter()
        .map(|p| Pair::new(n - 1 - p.j, n - 1 - p.i, p.shift().map(|x| -x)))
        .collect();
    pairs.sort_by_key(|p| (p.i, p.j, p.shift));
    let mut off = vec![0u32; n as usize + 1];
    for p in &pairs {
        off[p.i as usize + 1] += 1;
    }
    for k in 0..n as usize {
        off[k + 1] += off[k];
    }
    let s = SlabSchedule::new(&pairs, &off, &rev, nl.ref_cell.widths(), nl.max_cutoff);
    assert_eq!(s, SlabSchedule::single(n as usize, pairs.len()));
}

#[test]
fn coloured_pass_adds_every_pair_once_for_one_to_four_laws() {
    for extra in 0..=3 {
        let sim = state(extra);
        let active: usize = sim
            .extras
            .iter()
            .map(|e| e.active_count(&sim.context()))
            .sum();
        assert!(
            sim.contact_count() > 1000 && (extra == 0 || active > 2000),
            "{} contacts, {active} bridges",
            sim.contact_count()
        );
        let after = pass(&sim, 1);
        let (fr, tr, sc) = reference(&after);
        let (f1, t1) = sums(&after);
        // Deterministic for any thread count (2, and an odd 3), histories included.
        for threads in [2, 3] {
            let other = pass(&sim, threads);
            assert_eq!((f1.clone(), t1.clone()), sums(&other));
            assert_eq!(after.contact.history, other.contact.history);
            assert_eq!(after.contact_stress(), other.contact_stress());
        }
        // Reordering a sum of n terms changes it by at most ~n eps sum|terms| (eps =
        // 1.1e-16, n < 60 here); 1e-13 sum|terms| is that bound with margin, far below
        // any physical difference (a missing or doubled term is of order sum|terms| / n).
        // Torques: the reference recomputes them from the force (`n x F` instead of
        // `n x F_t`), a rounding-level difference of the same size.
        for q in 0..f1.len() {
            for x in 0..3 {
                assert!(
                    (f1[q][x] - fr[q][x]).abs() <= 1e-13 * sc[q],
                    "particle {q}: {:?} vs {:?}",
                    f1[q],
                    fr[q]
                );
                assert!(
                    (t1[q][x] - tr[q][x]).abs() <= 1e-13 * sc[q] * 2.0 * sim.p.radius[q],
                    "particle {q}: {:?} vs {:?}",
                    t1[q],
                    tr[q]
                );
            }
        }
        // The net force on the whole packing is zero (Newton's third law, per pair).
        let tot: f64 = (0..3)
            .map(|x| f1.iter().map(|f| f[x]).sum::<f64>().abs())
            .sum();
        assert!(tot <= 1e-12 * sc.iter().sum::<f64>(), "net force {tot}");
    }
}

#[test]
fn one_slab_and_many_slabs_agree_to_rounding() {
    let sim = state(1);
    let mut one = sim.clone();
    one.nl.schedule = SlabSchedule::single(one.len(), one.nl.pairs.len());
    let (fs, _) = sums(&pass(&one, 2));
    let (fm, _) = sums(&pass(&sim, 2));
    let (_, _, sc) = reference(&pass(&sim, 1));
    for q in 0..fs.len() {
        for x in 0..3 {
            assert!((fs[q][x] - fm[q][x]).abs() <= 1e-13 * sc[q]);
        }
    }
}

/// The whole step loop with a team (integration and pass in parallel regions) against
/// one thread, on 8000 spheres (above the particle count where `run` starts a team),
/// with a neighbour rebuild inside the run: the same bits.
#[test]
fn a_team_of_two_or_three_runs_the_step_loop_with_the_bits_of_one_thread() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/packings/table1_N8000.csv");
    let pk = crate::io::load_packing(&path, 1e-2).unwrap();
    let mk = |threads| {
        let mut s = Simulation::new(
            &pk,
            Material::new(10e6, 0.21, 20.0, 2500.0).unwrap(),
            SimOptions {
                threads: Some(threads),
                ..SimOptions::default()
            },
        )
        .unwrap();
        s.add_pair_part(Box::new(LawSlot::new(Pull::<0> { f0: 1e-4 })))
            .unwrap();
        // Compress fast so the list is rebuilt during the run.
        for k in 0..3 {
            s.set_axis_control(k, AxisControl::StrainRate(-200.0))
                .unwrap();
        }
        s
    };
    let mut one = mk(1);
    assert!(one.nl.schedule.slabs() >= 6 && one.len() >= MIN_TEAM_PARTICLES);
    let b0 = one.neighbor_builds();
    one.run(120).unwrap();
    assert!(one.neighbor_builds() > b0, "no rebuild in the run");
    for threads in [2, 3] {
        let mut other = mk(threads);
        other.run(120).unwrap();
        assert_eq!(one.p.pos, other.p.pos);
        assert_eq!(one.p.vel, other.p.vel);
        assert_eq!(one.p.angvel, other.p.angvel);
        assert_eq!(one.p.force, other.p.force);
        assert_eq!(one.stress(), other.stress());
        assert_eq!(one.contact.history, other.contact.history);
    }
}
