//! The fused gather against the law-after-law reference gather on a state with contacts
//! and bridges.
use super::*;
use crate::contact::{PairGeometry, PairLaw};
use crate::geometry::{norm, scale};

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
        PairForce { force: scale(g.normal, -self.f0 * (1.0 + g.gap / g.r1)), active: true, ..Default::default() }
    }
    fn flip_history(_h: &()) {}
    fn history_to_f64(_h: &(), _out: &mut Vec<f64>) {}
    fn history_from_f64(_v: &[f64]) {}
    fn params_to_f64(&self) -> Vec<f64> {
        vec![self.f0]
    }
}

/// A compacted 400-sphere packing with `extra` pull laws (contacts and bridges present).
fn state(extra: usize) -> Simulation {
    let pk = Packing::random(400, 0.25e-3, 0.30e-3, 11, 0.3).unwrap();
    let mut sim = Simulation::new(&pk, Material::new(10e6, 0.21, 20.0, 2500.0).unwrap(), SimOptions::default()).unwrap();
    let parts: [Box<dyn PairPart>; 3] =
        [Box::new(LawSlot::new(Pull::<0> { f0: 1e-4 })), Box::new(LawSlot::new(Pull::<1> { f0: 2e-4 })), Box::new(LawSlot::new(Pull::<2> { f0: 3e-4 }))];
    for part in parts.into_iter().take(extra) {
        sim.add_pair_part(part).unwrap();
    }
    sim.set_max_strain_rate(300.0).unwrap();
    for k in 0..3 {
        sim.set_axis_control(k, AxisControl::Stress(10e3)).unwrap();
    }
    sim.run(1500).unwrap();
    sim
}

fn gather(sim: &Simulation, fused: bool, threads: usize) -> (Vec<Vec3>, Vec<Vec3>) {
    let n = sim.p.force.len();
    let (mut f, mut t) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let cf = sim.contact.columns();
    pool.install(|| match (fused, sim.extras.as_slice()) {
        (true, []) => gather_fused(&sim.nl, [cf], &mut f, &mut t),
        (true, [e1]) => gather_fused(&sim.nl, [cf, e1.columns()], &mut f, &mut t),
        (true, [e1, e2]) => gather_fused(&sim.nl, [cf, e1.columns(), e2.columns()], &mut f, &mut t),
        (true, [e1, e2, e3]) => gather_fused(&sim.nl, [cf, e1.columns(), e2.columns(), e3.columns()], &mut f, &mut t),
        (true, _) => unreachable!("cases used below"),
        (false, extras) => gather_laws(&sim.nl, cf, extras, &mut f, &mut t),
    });
    (f, t)
}

/// Sum of the magnitudes of every force term gathered into each particle [N].
fn term_scale(sim: &Simulation) -> Vec<f64> {
    let mut s = vec![0.0; sim.p.force.len()];
    for part in std::iter::once(&sim.contact as &dyn PairPart).chain(sim.extras.iter().map(|e| e.as_ref())) {
        for (p, f) in sim.nl.pairs.iter().zip(part.columns().force) {
            s[p.i as usize] += norm(*f);
            s[p.j as usize] += norm(*f);
        }
    }
    s
}

#[test]
fn one_law_fused_gather_has_the_bits_of_the_reference() {
    let sim = state(0);
    assert!(sim.contact_count() > 300, "{} contacts", sim.contact_count());
    assert_eq!(gather(&sim, true, 1), gather(&sim, false, 1));
    assert_eq!(gather(&sim, true, 2), gather(&sim, false, 1));
    // The step itself uses the fused gather.
    assert_eq!(gather(&sim, true, 1).0, sim.p.force);
}

#[test]
fn fused_gather_of_several_laws_agrees_with_the_reference_to_rounding() {
    for extra in [1, 2, 3] {
        let sim = state(extra);
        let active: usize = sim.extras.iter().map(|e| e.columns().active.iter().filter(|a| **a).count()).sum();
        assert!(sim.contact_count() > 300 && active > 1000, "{} contacts, {active} bridges", sim.contact_count());
        let (ff, tf) = gather(&sim, true, 1);
        let (fr, tr) = gather(&sim, false, 1);
        // Deterministic for any thread count.
        assert_eq!((ff.clone(), tf.clone()), gather(&sim, true, 2));
        // Only the contact law has torques, summed in the same order: same bits.
        assert_eq!(tf, tr);
        assert_eq!(ff, sim.p.force);
        // Reordering a sum of n terms changes it by at most ~n eps sum|terms| (eps =
        // 1.1e-16, n < 60 here); 1e-13 sum|terms| is that bound with margin, far below
        // any physical difference (a missing or doubled term is of order sum|terms| / n).
        let sc = term_scale(&sim);
        let mut differ = 0;
        for q in 0..ff.len() {
            for x in 0..3 {
                assert!((ff[q][x] - fr[q][x]).abs() <= 1e-13 * sc[q], "particle {q}: {:?} vs {:?}", ff[q], fr[q]);
            }
            differ += (ff[q] != fr[q]) as usize;
        }
        // The net force on the whole packing is zero in both (Newton's third law).
        let tot: f64 = (0..3).map(|x| ff.iter().map(|f| f[x]).sum::<f64>().abs()).sum();
        assert!(tot <= 1e-12 * sc.iter().sum::<f64>(), "net force {tot}");
        eprintln!("{extra} extra laws: {differ} of {} particles differ in the last bits", ff.len());
    }
}
