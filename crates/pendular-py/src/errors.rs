//! Conversion of core errors into Python exceptions.
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

/// `InvalidInput` from the core becomes a `ValueError` whose message names the parameter.
pub fn invalid(e: pendular_core::InvalidInput) -> PyErr {
    PyValueError::new_err(e.to_string())
}
