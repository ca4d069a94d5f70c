//! Capillary bridges between two spheres in the pendular regime.
//!
//! - [`laplace_young`]: the exact axisymmetric Laplace-Young solver.
//! - [`table`]: an error-controlled bridge table built from the exact solver.
pub mod laplace_young;
pub mod table;
