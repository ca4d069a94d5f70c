//! The generic pair loop: [`LawSlot`] holds one pair law, its per-pair histories and
//! forces and its stress part; [`PairPart`] is the object-safe face the simulation
//! drives, so laws of different types (contact, capillary) sit side by side.
use crate::contact::{PairForce, PairGeometry, PairLaw};
use crate::geometry::{add_outer, dot, Mat3, Vec3, ZERO_MAT};
use crate::neighbor::Pair;
use crate::InvalidInput;
use rayon::prelude::*;
use std::any::Any;

/// Pairs per work item of the parallel pair loop. Fixed (not derived from the thread
/// count) so partial sums, hence stresses, are the same bits for any number of threads.
pub const PAIR_CHUNK: usize = 2048;

/// What one pass over the pairs reads: particle state and the cell.
#[derive(Clone, Copy)]
pub struct PassContext<'a> {
    /// Listed pairs.
    pub pairs: &'a [Pair],
    /// Reduced positions.
    pub positions: &'a [Vec3],
    /// Fluctuating velocities [m/s].
    pub velocities: &'a [Vec3],
    /// Angular velocities [rad/s].
    pub angvels: &'a [Vec3],
    /// Radii [m].
    pub radii: &'a [f64],
    /// Cell edges [m].
    pub lengths: Vec3,
    /// Cell strain rates `d ln L / dt` [1/s].
    pub strain_rate: Vec3,
    /// Cell volume [m³].
    pub volume: f64,
    /// Time step [s].
    pub dt: f64,
}

/// Geometry of pair `p` in the context `c`.
#[inline(always)]
pub fn pair_geometry(c: &PassContext<'_>, p: &Pair) -> PairGeometry {
    let (si, sj) = (c.positions[p.i as usize], c.positions[p.j as usize]);
    let l = c.lengths;
    let b = [
        (sj[0] - si[0] + p.shift[0] as f64) * l[0],
        (sj[1] - si[1] + p.shift[1] as f64) * l[1],
        (sj[2] - si[2] + p.shift[2] as f64) * l[2],
    ];
    geometry_from_branch(c, p, b)
}

/// Geometry of pair `p` whose branch vector `b` [m] is already known.
#[inline(always)]
pub fn geometry_from_branch(c: &PassContext<'_>, p: &Pair, b: Vec3) -> PairGeometry {
    let (i, j) = (p.i as usize, p.j as usize);
    let dist = dot(b, b).sqrt();
    let inv = 1.0 / dist;
    let vi = c.velocities[i];
    let vj = c.velocities[j];
    let e = c.strain_rate;
    PairGeometry {
        r1: c.radii[i],
        r2: c.radii[j],
        branch: b,
        distance: dist,
        normal: [b[0] * inv, b[1] * inv, b[2] * inv],
        gap: dist - c.radii[i] - c.radii[j],
        rel_velocity: [vj[0] - vi[0] + e[0] * b[0], vj[1] - vi[1] + e[1] * b[1], vj[2] - vi[2] + e[2] * b[2]],
        angvel1: c.angvels[i],
        angvel2: c.angvels[j],
        dt: c.dt,
    }
}

/// The object-safe face of a pair law in the simulation. Implemented by [`LawSlot`];
/// a new law needs only [`PairLaw`] and `LawSlot::new(law)`.
pub trait PairPart: Send + Sync {
    /// Name of the law and of its stress part.
    fn name(&self) -> &'static str;
    /// Interaction range beyond contact [m] for radii `r1`, `r2` [m].
    fn range(&self, r1: f64, r2: f64) -> f64;
    /// Evaluate every pair: forces, histories, stress part and stiffness.
    fn compute(&mut self, c: &PassContext<'_>);
    /// Per-pair results of the last pass (same order as the pair list).
    fn forces(&self) -> &[PairForce];
    /// This part's Love-Weber stress `(1/V) sum f ⊗ l` from the last pass [Pa].
    fn stress(&self) -> Mat3;
    /// This part's affine stiffness per axis `(1/V) sum k l_a^4 / |l|^2` [Pa].
    fn stiffness(&self) -> Vec3;
    /// Carry histories over a neighbour-list rebuild: `mapping[new] = Some((old, flipped))`.
    fn remap(&mut self, mapping: &[Option<(u32, bool)>]);
    /// Whether pair `k` carries a non-default history.
    fn has_state(&self, k: usize) -> bool;
    /// Values per pair in [`Self::histories_to_f64`].
    fn history_len(&self) -> usize;
    /// All histories, pair after pair.
    fn histories_to_f64(&self) -> Vec<f64>;
    /// Restore histories (and the results of the last pass) from a state file.
    fn restore(&mut self, histories: &[f64], forces: Vec<PairForce>, stress: Mat3, stiffness: Vec3) -> Result<(), InvalidInput>;
    /// The law's parameters (for state files).
    fn params_to_f64(&self) -> Vec<f64>;
    /// For downcasting to the concrete `LawSlot<L>`.
    fn as_any(&self) -> &dyn Any;
    /// For downcasting to the concrete `LawSlot<L>`.
    fn as_any_mut(&mut self) -> &mut dyn Any;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn PairPart>;
}

/// One pair law with its per-pair storage. The pass runs in parallel over fixed chunks
/// of pairs; each chunk writes its own forces and a partial stress sum, and the partial
/// sums are added in chunk order.
#[derive(Debug, Clone)]
pub struct LawSlot<L: PairLaw> {
    /// The law and its parameters.
    pub law: L,
    /// Per-pair histories (pair-list order).
    pub history: Vec<L::History>,
    /// Per-pair results of the last pass.
    pub forces: Vec<PairForce>,
    partials: Vec<[f64; 12]>,
    stress: Mat3,
    stiffness: Vec3,
}

impl<L: PairLaw> LawSlot<L> {
    /// A slot for `law` with no pairs yet.
    pub fn new(law: L) -> Self {
        Self { law, history: Vec::new(), forces: Vec::new(), partials: Vec::new(), stress: ZERO_MAT, stiffness: [0.0; 3] }
    }
}

impl<L: PairLaw> PairPart for LawSlot<L> {
    fn name(&self) -> &'static str {
        L::NAME
    }
    fn range(&self, r1: f64, r2: f64) -> f64 {
        self.law.range(r1, r2)
    }

    fn compute(&mut self, c: &PassContext<'_>) {
        let n = c.pairs.len();
        self.history.resize(n, L::History::default());
        self.forces.resize(n, PairForce::default());
        self.partials.resize(n.div_ceil(PAIR_CHUNK), [0.0; 12]);
        let law = &self.law;
        c.pairs
            .par_chunks(PAIR_CHUNK)
            .zip(self.forces.par_chunks_mut(PAIR_CHUNK))
            .zip(self.history.par_chunks_mut(PAIR_CHUNK))
            .zip(self.partials.par_iter_mut())
            .for_each(|(((pairs, forces), hist), acc)| {
                let mut a = [0.0f64; 12];
                for k in 0..pairs.len() {
                    // Pairs in the skin beyond the law's range are skipped before any
                    // square root: the law contract says nothing acts there.
                    let pr = &pairs[k];
                    let (i, j) = (pr.i as usize, pr.j as usize);
                    let (r1, r2) = (c.radii[i], c.radii[j]);
                    let reach = r1 + r2 + law.range(r1, r2);
                    let (si, sj) = (c.positions[i], c.positions[j]);
                    let l = c.lengths;
                    let b = [
                        (sj[0] - si[0] + pr.shift[0] as f64) * l[0],
                        (sj[1] - si[1] + pr.shift[1] as f64) * l[1],
                        (sj[2] - si[2] + pr.shift[2] as f64) * l[2],
                    ];
                    if dot(b, b) >= reach * reach {
                        hist[k] = L::History::default();
                        forces[k] = PairForce::default();
                        continue;
                    }
                    let g = geometry_from_branch(c, pr, b);
                    let out = law.evaluate(&g, &mut hist[k]);
                    forces[k] = out;
                    if out.active {
                        let f = out.force;
                        let b = g.branch;
                        for p in 0..3 {
                            for q in 0..3 {
                                a[3 * p + q] += f[p] * b[q];
                            }
                        }
                        let w = out.stiffness / (g.distance * g.distance);
                        for p in 0..3 {
                            a[9 + p] += w * b[p] * b[p] * b[p] * b[p];
                        }
                    }
                }
                *acc = a;
            });
        let mut sum = [0.0f64; 12];
        for a in &self.partials {
            for k in 0..12 {
                sum[k] += a[k];
            }
        }
        let inv_v = 1.0 / c.volume;
        for p in 0..3 {
            for q in 0..3 {
                self.stress[p][q] = sum[3 * p + q] * inv_v;
            }
            self.stiffness[p] = sum[9 + p] * inv_v;
        }
    }

    fn forces(&self) -> &[PairForce] {
        &self.forces
    }
    fn stress(&self) -> Mat3 {
        self.stress
    }
    fn stiffness(&self) -> Vec3 {
        self.stiffness
    }

    fn remap(&mut self, mapping: &[Option<(u32, bool)>]) {
        let old = std::mem::take(&mut self.history);
        self.history = mapping
            .iter()
            .map(|m| match m {
                // A slot added since the last pass has no history yet: fresh pairs.
                Some((k, false)) => old.get(*k as usize).copied().unwrap_or_default(),
                Some((k, true)) => old.get(*k as usize).map(L::flip_history).unwrap_or_default(),
                None => L::History::default(),
            })
            .collect();
        // Results of the last pass are per pair too; keep them aligned for analysis
        // (a flipped pair's force on "particle 2" reverses, torques swap).
        let oldf = std::mem::take(&mut self.forces);
        self.forces = mapping
            .iter()
            .map(|m| match m {
                Some((k, false)) => oldf.get(*k as usize).copied().unwrap_or_default(),
                Some((k, true)) => {
                    let f = oldf.get(*k as usize).copied().unwrap_or_default();
                    PairForce {
                        force: [-f.force[0], -f.force[1], -f.force[2]],
                        torque1: f.torque2,
                        torque2: f.torque1,
                        ..f
                    }
                }
                None => PairForce::default(),
            })
            .collect();
    }

    fn has_state(&self, k: usize) -> bool {
        self.history.get(k).is_some_and(|h| *h != L::History::default())
    }
    fn history_len(&self) -> usize {
        L::HISTORY_LEN
    }
    fn histories_to_f64(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.history.len() * L::HISTORY_LEN);
        for h in &self.history {
            L::history_to_f64(h, &mut out);
        }
        out
    }
    fn restore(&mut self, histories: &[f64], forces: Vec<PairForce>, stress: Mat3, stiffness: Vec3) -> Result<(), InvalidInput> {
        if histories.len() != forces.len() * L::HISTORY_LEN {
            return Err(InvalidInput::new(
                "state",
                format!("law {}: {} history values for {} pairs; expected {} per pair", L::NAME, histories.len(), forces.len(), L::HISTORY_LEN),
            ));
        }
        self.history = histories.chunks(L::HISTORY_LEN.max(1)).take(forces.len()).map(L::history_from_f64).collect();
        if L::HISTORY_LEN == 0 {
            self.history = vec![L::History::default(); forces.len()];
        }
        self.forces = forces;
        self.stress = stress;
        self.stiffness = stiffness;
        Ok(())
    }
    fn params_to_f64(&self) -> Vec<f64> {
        self.law.params_to_f64()
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn clone_box(&self) -> Box<dyn PairPart> {
        Box::new(self.clone())
    }
}

/// `sum f ⊗ l` helper for analysis of one pair list (unscaled) [N m].
pub fn moment_sum(forces: &[PairForce], branches: &[Vec3]) -> Mat3 {
    let mut m = ZERO_MAT;
    for (f, b) in forces.iter().zip(branches) {
        if f.active {
            add_outer(&mut m, f.force, *b);
        }
    }
    m
}
