//! Bindings of the capillary bridge solver and table (filled by the capillary work).
use pyo3::prelude::*;

pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
