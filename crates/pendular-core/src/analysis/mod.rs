//! Homogenization: contact and capillary stresses, microstructure tensors, fabric.
//!
//! - [`stress`]: Love-Weber contact stress, fabric, coordination.
//! - [`microstructure`]: per-bridge microstructure tensors of Duriez et al. (2017),
//!   Eqs. 21-25 and 29.
//! - [`capillary_state`]: static capillary analysis of any packing (wet work).
pub mod capillary_state;
pub mod microstructure;
pub mod stress;
