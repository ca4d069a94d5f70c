//! Wet simulations: imposing a suction (the capillary law as an extra pair part) and the
//! capillary analysis of the current state.
//!
//! The capillary law's stress part `(1/V) sum f_cap ⊗ l` (Eq. 32) enters the total the
//! cell controller servoes on, so stress control acts on the total net stress
//! `sigma_cont + sigma_cap` (a wet sample held at 10 kPa total, not 10 kPa contact stress).
use super::{LawSlot, Simulation};
use crate::analysis::capillary_state::{self, CapillaryState, PairSpec, Solver};
use crate::capillary::law::{CapillaryLaw, CapillarySettings};
use crate::contact::PairLaw;
use crate::InvalidInput;
use std::path::Path;

impl Simulation {
    /// Impose (or change) the suction: the capillary law with `settings` and a bridge
    /// table for this packing's radii (from the disk cache in `cache_dir`, default
    /// [`crate::io::table_cache::default_cache_dir`], or built there). Bridges are updated
    /// by the rule at once; the neighbour list is rebuilt for the new rupture range and the
    /// forces re-evaluated (the state is otherwise untouched).
    pub fn set_suction(
        &mut self,
        settings: CapillarySettings,
        cache_dir: Option<&Path>,
    ) -> Result<(), InvalidInput> {
        let (r_min, r_max) = self
            .p
            .radius
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
        let law = match self.capillary_law() {
            // Same radii and angle: reuse the table when it still covers the new suction.
            Some(old) if old.settings.contact_angle == settings.contact_angle => {
                CapillaryLaw::with_table(settings, old.table.clone(), r_min, r_max)
                    .or_else(|_| CapillaryLaw::new(settings, r_min, r_max, cache_dir))?
            }
            _ => CapillaryLaw::new(settings, r_min, r_max, cache_dir)?,
        };
        self.set_capillary_law(law)
    }

    /// Install a ready-made capillary law (replacing the current one, histories kept).
    pub fn set_capillary_law(&mut self, law: CapillaryLaw) -> Result<(), InvalidInput> {
        if let Some(slot) = self.part_mut::<CapillaryLaw>() {
            slot.law = law;
            // The cached contact forces and lookup keys belong to the old law; the
            // bridge flags stay.
            for h in &mut slot.history {
                h.force_at_contact = 0.0;
                h.key = Default::default();
            }
            // A new range needs a new list; the rebuild carries the bridge histories over.
            self.nl.ref_positions.clear();
            self.in_pool(|s| {
                s.rebuild();
                s.compute_forces(&super::team::Team::serial());
            });
            Ok(())
        } else {
            // The rebuild asks every part about the old pairs' histories, so a new part
            // starts with one (empty) history per listed pair.
            let mut slot = LawSlot::new(law);
            let n = self.nl.pairs.len();
            slot.resize(n);
            self.add_pair_part(Box::new(slot))
        }
    }

    /// Remove the capillary law (back to a dry simulation). Returns whether there was one.
    pub fn remove_suction(&mut self) -> bool {
        let before = self.extras.len();
        self.extras.retain(|e| e.name() != CapillaryLaw::NAME);
        let removed = self.extras.len() != before;
        if removed {
            self.nl.ref_positions.clear();
            self.in_pool(|s| {
                s.rebuild();
                s.compute_forces(&super::team::Team::serial());
            });
        }
        removed
    }

    /// The capillary law, when a suction is imposed.
    pub fn capillary_law(&self) -> Option<&CapillaryLaw> {
        self.part::<CapillaryLaw>().map(|s| &s.law)
    }

    /// Number of bridges of the last force pass.
    pub fn bridge_count(&self) -> usize {
        self.extras
            .iter()
            .find(|e| e.name() == CapillaryLaw::NAME)
            .map_or(0, |e| e.active_count(&self.context()))
    }

    /// Capillary analysis of the current state: the bridges the DEM carries (its active
    /// capillary pairs) re-solved with `solver` (exact by default in the bindings), with
    /// microstructure tensors, both capillary stresses, liquid and void volumes,
    /// saturation, and the contact stress of the simulation. Error if no suction is set.
    pub fn capillary_state(&self, solver: &Solver) -> Result<CapillaryState, InvalidInput> {
        let law = self.capillary_law().ok_or_else(|| {
            InvalidInput::new(
                "suction",
                "no suction is set on this simulation (call set_suction first)",
            )
        })?;
        let recs = self.interactions(CapillaryLaw::NAME, true)?;
        let pairs: Vec<PairSpec> = recs
            .iter()
            .map(|r| PairSpec {
                i: r.i,
                j: r.j,
                shift: r.shift,
            })
            .collect();
        let mut st =
            capillary_state::analyse_pairs(&self.packing(), &law.settings, &pairs, solver)?;
        st.sigma_cont = Some(self.contact_stress());
        Ok(st)
    }
}
