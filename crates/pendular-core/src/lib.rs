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
pub mod geometry;
pub mod integrate;
pub mod io;
pub mod neighbor;
pub mod packing;
pub mod simulation;

/// Errors raised by the core for invalid input. The message names the parameter, its
/// value and the valid range; the bindings turn it into a Python `ValueError`.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidInput {
    /// Name of the offending parameter, as the user spelled it.
    pub parameter: String,
    /// Human-readable message: value and valid range.
    pub message: String,
}

impl InvalidInput {
    /// Build an error for `parameter` with a message that gives its value and valid range.
    pub fn new(parameter: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            parameter: parameter.into(),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.parameter, self.message)
    }
}

impl std::error::Error for InvalidInput {}
