//! Conversions between core values and numpy arrays, and the deprecated dict-style access
//! of the result classes. Written once here, used by every binding file.
use crate::errors::invalid;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray2};
use pendular_core::geometry::{Mat3, Vec3};
use pendular_core::InvalidInput;
use pyo3::exceptions::{PyDeprecationWarning, PyKeyError};
use pyo3::prelude::*;
use std::ffi::CString;

/// `(n, 3)` array of vectors.
pub fn vec3s<'py>(py: Python<'py>, v: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("n x 3")
        .into_pyarray(py)
}

/// `(n, 3)` array of integer image shifts.
pub fn shifts<'py>(py: Python<'py>, v: &[[i32; 3]]) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = v.iter().flat_map(|s| s.map(i64::from)).collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("n x 3")
        .into_pyarray(py)
}

/// `(3, 3)` array of a tensor.
pub fn mat3<'py>(py: Python<'py>, m: &Mat3) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = m.iter().flatten().copied().collect();
    Array2::from_shape_vec((3, 3), flat)
        .expect("3 x 3")
        .into_pyarray(py)
}

/// `(n, 3, 3)` array of tensors.
pub fn mat3s<'py>(py: Python<'py>, v: &[Mat3]) -> Bound<'py, PyArray3<f64>> {
    let flat: Vec<f64> = v.iter().flatten().flatten().copied().collect();
    Array3::from_shape_vec((v.len(), 3, 3), flat)
        .expect("n x 3 x 3")
        .into_pyarray(py)
}

/// Vectors from an `(N, 3)` array; the error names the argument `name`.
pub fn read_vec3s(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec3>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(invalid(InvalidInput::new(
            name,
            format!("has shape {:?}; expected (N, 3)", v.shape()),
        )));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// `obj[key]` of a result class that was a dict before it became a declared type: the
/// attribute the old key names (`renamed`: `(old key, attribute)`; keys not listed are
/// attribute names already), with a `DeprecationWarning`. Kept for one release.
pub fn deprecated_item<'py>(
    obj: &Bound<'py, PyAny>,
    class: &str,
    key: &str,
    renamed: &[(&str, &str)],
) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    let attr = renamed
        .iter()
        .find(|(old, _)| *old == key)
        .map_or(key, |(_, new)| *new);
    if attr.starts_with('_') || !obj.hasattr(attr)? {
        return Err(PyKeyError::new_err(key.to_string()));
    }
    let msg = CString::new(format!(
        "{class}[{key:?}] is deprecated (it was a dict) and goes in the next release: \
         use the attribute .{attr}"
    ))
    .expect("no NUL in a key");
    PyErr::warn(py, &py.get_type::<PyDeprecationWarning>(), &msg, 1)?;
    obj.getattr(attr)
}
