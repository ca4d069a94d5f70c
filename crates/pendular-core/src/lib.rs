//! # pendular-core
//!
//! The pure-Rust core of pendular: a discrete element (DEM) engine for wet granular
//! media in the pendular regime. Rigid spheres interact by linear elastic-frictional
//! contacts and by capillary bridges whose shape is solved exactly from the
//! Laplace-Young equation; stresses are decomposed as in Duriez, Eghbalian, Wan & Darve,
//! *J. Mech. Phys. Solids* (2017), doi:10.1016/j.jmps.2017.03.006.
//!
//! Modules follow the physics stages. SI units everywhere; compression positive.
//! This crate has no Python in it: the bindings live in `pendular-py`.
#![warn(missing_docs)]
// Range checks are written `!(x > lo)` on purpose: NaN fails them (a `x <= lo` would let
// it through), which the suggested rewrites would hide.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

pub mod analysis;
pub mod capillary;
pub mod contact;
pub mod control;
pub mod error;
pub mod geometry;
pub mod integrate;
pub mod io;
pub mod neighbor;
pub mod packing;
pub mod simulation;

pub use error::{Error, InvalidInput, NumericalTrouble};
