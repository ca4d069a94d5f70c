//! Homogenized quantities from the pair list: Love-Weber stress, fabric, coordination.
//!
//! Love-Weber (Duriez et al. 2017, Eq. 19): `sigma = (1/V) sum_pairs f ⊗ l`, with `f`
//! the force on particle 2 \[N\] and `l` the branch vector from centre 1 to centre 2
//! (periodic shift included) \[m\]; compression positive since repulsion is along `+l`.
//! The engine accumulates it per pair law during the force pass
//! ([`crate::simulation::LawSlot`]); the functions here recompute it from arrays, for
//! analysis of saved or imported states.
use crate::geometry::{add_outer, mat_scale, Mat3, Vec3, ZERO_MAT};

/// `(1/V) sum_k f_k ⊗ l_k` \[Pa\] over pairs with force `forces[k]` on particle 2 \[N\] and
/// branch `branches[k]` \[m\]; `volume` \[m³\].
///
/// ```
/// let s = pendular_core::analysis::stress::love_weber(&[[1.0, 0.0, 0.0]], &[[2.0, 0.0, 0.0]], 4.0);
/// assert_eq!(s[0][0], 0.5);
/// ```
pub fn love_weber(forces: &[Vec3], branches: &[Vec3], volume: f64) -> Mat3 {
    let mut m = ZERO_MAT;
    for (f, l) in forces.iter().zip(branches) {
        add_outer(&mut m, *f, *l);
    }
    mat_scale(&m, 1.0 / volume)
}

/// Fabric tensor `F = (1/nc) sum_c n ⊗ n` (Eq. 46) over contact normals (unit vectors);
/// zero when there is no contact.
pub fn fabric(normals: &[Vec3]) -> Mat3 {
    if normals.is_empty() {
        return ZERO_MAT;
    }
    let mut m = ZERO_MAT;
    for n in normals {
        add_outer(&mut m, *n, *n);
    }
    mat_scale(&m, 1.0 / normals.len() as f64)
}

/// Coordination number `Z = 2 nc / N` (all particles counted, rattlers included).
pub fn coordination(n_contacts: usize, n_particles: usize) -> f64 {
    if n_particles == 0 {
        0.0
    } else {
        2.0 * n_contacts as f64 / n_particles as f64
    }
}

/// Mean stress `p = tr(sigma) / 3` \[Pa\].
pub fn mean_stress(s: &Mat3) -> f64 {
    (s[0][0] + s[1][1] + s[2][2]) / 3.0
}
