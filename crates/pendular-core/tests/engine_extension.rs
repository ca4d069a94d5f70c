//! The extension point for a second pair law, exercised with a toy bridge law: a constant
//! attractive force `F0` that forms at contact and breaks beyond `0.1 (R1 + R2)`.
//! This is the shape the capillary law takes (own range, own history, own stress part).
use pendular_core::contact::{Material, PairForce, PairGeometry, PairLaw};
use pendular_core::control::AxisControl;
use pendular_core::geometry::scale;
use pendular_core::io;
use pendular_core::packing::Packing;
use pendular_core::simulation::experiments::IsotropicOptions;
use pendular_core::simulation::{LawSlot, PairPart, SimOptions, Simulation};
use pendular_core::InvalidInput;

#[derive(Debug, Clone, Copy, PartialEq)]
struct ToyBridge {
    f0: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct ToyHistory {
    exists: bool,
}

impl PairLaw for ToyBridge {
    type History = ToyHistory;
    const NAME: &'static str = "toy";
    const HISTORY_LEN: usize = 1;
    fn range(&self, r1: f64, r2: f64) -> f64 {
        0.1 * (r1 + r2)
    }
    fn evaluate(&self, g: &PairGeometry, h: &mut ToyHistory) -> PairForce {
        if g.gap < 0.0 {
            h.exists = true; // forms at contact only (mechanical loading rule)
        }
        if !h.exists {
            return PairForce::default();
        }
        PairForce {
            force: scale(g.normal, -self.f0),
            active: true,
            ..Default::default()
        }
    }
    fn flip_history(h: &ToyHistory) -> ToyHistory {
        *h
    }
    fn history_to_f64(h: &ToyHistory, out: &mut Vec<f64>) {
        out.push(h.exists as u8 as f64);
    }
    fn history_from_f64(v: &[f64]) -> ToyHistory {
        ToyHistory {
            exists: v[0] != 0.0,
        }
    }
    fn params_to_f64(&self) -> Vec<f64> {
        vec![self.f0]
    }
}

fn factory(name: &str, params: &[f64]) -> Option<Result<Box<dyn PairPart>, InvalidInput>> {
    (name == "toy").then(|| match params {
        [f0] => Ok(Box::new(LawSlot::new(ToyBridge { f0: *f0 })) as Box<dyn PairPart>),
        _ => Err(InvalidInput::new(
            "params",
            format!("{} values; the toy law has 1", params.len()),
        )),
    })
}

fn wet_sim(f0: f64) -> Simulation {
    let pk = Packing::random(300, 0.25e-3, 0.30e-3, 8, 0.3).unwrap();
    let mut sim = Simulation::new(
        &pk,
        Material::new(10e6, 0.21, 20.0, 2500.0).unwrap(),
        SimOptions::default(),
    )
    .unwrap();
    sim.add_pair_part(Box::new(LawSlot::new(ToyBridge { f0 })))
        .unwrap();
    sim
}

#[test]
fn second_law_has_its_own_part_and_the_servo_targets_the_total() {
    // F0 = 1e-4 N: the attraction stress is about -(Z/2) N F0 d / V ~ -1 kPa, a tenth of
    // the target, so contact and total stresses differ clearly.
    let mut sim = wet_sim(1e-4);
    assert_eq!(sim.part_names(), vec!["contact", "toy"]);
    let rep = sim
        .compress_isotropic(&IsotropicOptions::new(10e3), None)
        .unwrap();
    assert!(rep.converged, "{rep:?}");
    let total = sim.stress();
    let contact = sim.stress_part("contact").unwrap();
    let toy = sim.stress_part("toy").unwrap();
    for p in 0..3 {
        for q in 0..3 {
            assert!((total[p][q] - contact[p][q] - toy[p][q]).abs() < 1e-9 * total[0][0].abs());
        }
        // The controller holds the total (within the equilibrium tolerance 0.5 %).
        assert!((total[p][p] / 10e3 - 1.0).abs() < 0.005 + 1e-12);
        // Attraction: a negative part, so contacts carry more than the target.
        assert!(
            toy[p][p] < -100.0 && contact[p][p] > 10e3 + 100.0,
            "{toy:?}"
        );
    }
    let bridges = sim.interactions("toy", true).unwrap();
    let contacts = sim.interactions("contact", true).unwrap();
    assert!(bridges.len() >= contacts.len());
    // Newton's third law over both laws together.
    let f = sim.forces();
    let sum: f64 = (0..3)
        .map(|k| f.iter().map(|v| v[k]).sum::<f64>().abs())
        .sum();
    let mag: f64 = f.iter().map(|v| v[0].abs() + v[1].abs() + v[2].abs()).sum();
    assert!(sum < 1e-12 * mag);
    // Typed access to the slot: histories aligned with the pair list.
    let slot = sim.part::<ToyBridge>().unwrap();
    assert_eq!(slot.history.len(), sim.pairs().len());
    assert_eq!(sim.pair_geometries().len(), sim.pairs().len());
    assert_eq!(
        slot.history.iter().filter(|h| h.exists).count(),
        bridges.len()
    );
}

#[test]
fn second_law_state_survives_rebuilds_and_save_load() {
    let mut a = wet_sim(1e-4);
    a.set_max_strain_rate(300.0).unwrap();
    for k in 0..3 {
        a.set_axis_control(k, AxisControl::Stress(10e3)).unwrap();
    }
    a.run(3000).unwrap();
    a.set_axis_control(1, AxisControl::StrainRate(20.0))
        .unwrap(); // extension: bridges stretch
    a.run(500).unwrap();
    let n_bridges = a.interactions("toy", true).unwrap().len();
    let n_contacts = a.interactions("contact", true).unwrap().len();
    // Stretched bridges persist beyond contact (history carried over rebuilds).
    assert!(
        n_bridges > n_contacts && a.neighbor_builds() > 3,
        "{n_bridges} vs {n_contacts}"
    );
    let mut b = a.clone();
    a.run(400).unwrap();
    b.run(150).unwrap();
    let path =
        std::env::temp_dir().join(format!("pendular-engine-ext-{}.state", std::process::id()));
    b.save(&path).unwrap();
    assert!(Simulation::load(&path)
        .err()
        .unwrap()
        .to_string()
        .contains("toy"));
    let mut c = io::load_state(&path, &factory, None).unwrap();
    std::fs::remove_file(&path).unwrap();
    c.run(250).unwrap();
    assert_eq!(a.positions(), c.positions());
    assert_eq!(a.stress(), c.stress());
    assert_eq!(a.stress_part("toy").unwrap(), c.stress_part("toy").unwrap());
    assert_eq!(
        a.interactions("toy", false).unwrap(),
        c.interactions("toy", false).unwrap()
    );
}
