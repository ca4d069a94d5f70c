//! Conversion of core errors into Python exceptions, and the panic guard.
//!
//! | core | Python |
//! |---|---|
//! | `Error::Invalid` (`InvalidInput`) | `ValueError` |
//! | `Error::Io` | `OSError` (the subclass of its errno: `FileNotFoundError`, `PermissionError`, ...), with `filename` |
//! | `Error::Corrupt` | `pendular.CorruptFileError` (a `ValueError`), with `path` and `what` |
//! | `Error::Numerical` | `pendular.SimulationError` (a `RuntimeError`), with `step`, `item`, `quantity`, `value`, `limit`, `hint` |
//! | a panic in Rust | `pendular.SimulationError` naming the call that failed (the process lives on) |
//!
//! Every `#[pyfunction]` and `#[pymethods]` body runs inside [`entry`], so that no panic
//! reaches Python as PyO3's `PanicException` (a `BaseException`, which `except
//! Exception` misses); `tests/test_robustness.py` checks the sources for it.
use pendular_core::{Error, NumericalTrouble};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The class `name` of `pendular.errors`, or `fallback` when that module cannot be
/// imported (the extension used on its own).
fn error_class<'py>(
    py: Python<'py>,
    name: &str,
    fallback: Bound<'py, pyo3::types::PyType>,
) -> Bound<'py, PyAny> {
    py.import("pendular.errors")
        .and_then(|m| m.getattr(name))
        .unwrap_or_else(|_| fallback.into_any())
}

fn raise(
    py: Python<'_>,
    class: &str,
    fallback: Bound<'_, pyo3::types::PyType>,
    msg: String,
    attrs: &Bound<'_, PyDict>,
) -> PyErr {
    let cls = error_class(py, class, fallback);
    match cls.call1((msg.clone(),)) {
        Ok(exc) => {
            for (k, v) in attrs.iter() {
                if let Ok(k) = k.extract::<String>() {
                    let _ = exc.setattr(k.as_str(), v);
                }
            }
            PyErr::from_value(exc)
        }
        Err(_) => PyRuntimeError::new_err(msg),
    }
}

fn simulation_error(py: Python<'_>, t: &NumericalTrouble, msg: String) -> PyErr {
    let d = PyDict::new(py);
    let _ = d.set_item("step", t.step);
    let _ = d.set_item("item", &t.item);
    let _ = d.set_item("quantity", &t.quantity);
    let _ = d.set_item("value", t.value);
    let _ = d.set_item("limit", t.limit);
    let _ = d.set_item("hint", &t.hint);
    raise(
        py,
        "SimulationError",
        py.get_type::<PyRuntimeError>(),
        msg,
        &d,
    )
}

/// A core error (or anything that converts into one) as the Python exception of the
/// table in the module documentation.
pub fn invalid(e: impl Into<Error>) -> PyErr {
    let e: Error = e.into();
    Python::attach(|py| match &e {
        Error::Invalid(v) => PyValueError::new_err(v.to_string()),
        Error::Io { path, source } => {
            let errno = source.raw_os_error().unwrap_or(match source.kind() {
                std::io::ErrorKind::NotFound => 2,
                std::io::ErrorKind::PermissionDenied => 13,
                std::io::ErrorKind::IsADirectory => 21,
                std::io::ErrorKind::NotADirectory => 20,
                _ => 5,
            });
            // Python prints the errno itself: drop Rust's " (os error N)" suffix.
            let mut text = source.to_string();
            if let Some(at) = text.find(" (os error") {
                text.truncate(at);
            }
            PyOSError::new_err((errno, text, path.display().to_string()))
        }
        Error::Corrupt { path, what } => {
            let d = PyDict::new(py);
            let _ = d.set_item("path", path.display().to_string());
            let _ = d.set_item("what", what);
            raise(
                py,
                "CorruptFileError",
                py.get_type::<PyValueError>(),
                e.to_string(),
                &d,
            )
        }
        Error::Numerical(t) => simulation_error(py, t, e.to_string()),
    })
}

/// A panic caught at the boundary, or the core's error.
pub enum Failure {
    /// The core returned an error.
    Core(Error),
    /// Rust panicked; the message of the panic.
    Panic(String),
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run `f`, catching a panic (which must never reach Python as `PanicException`).
pub fn catch<T, E: Into<Error>>(f: impl FnOnce() -> Result<T, E>) -> Result<T, Failure> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(|e| Failure::Core(e.into())),
        Err(payload) => Err(Failure::Panic(panic_message(payload))),
    }
}

/// The Python exception of a [`Failure`] in the call `what` (e.g. `"Simulation.run"`).
pub fn failed(what: &str) -> impl Fn(Failure) -> PyErr + '_ {
    move |f| match f {
        Failure::Core(e) => invalid(e),
        Failure::Panic(msg) => Python::attach(|py| {
            let t = NumericalTrouble {
                step: 0,
                item: what.into(),
                quantity: "internal error".into(),
                value: f64::NAN,
                limit: f64::NAN,
                hint: String::new(),
            };
            simulation_error(
                py,
                &t,
                format!("{what} failed inside the engine: {msg}. This is a bug in pendular (please report it with the inputs); the object may be left inconsistent: reload it from a file"),
            )
        }),
    }
}

/// [`catch`] and [`failed`] together, for calls made while attached to Python.
pub fn guard<T, E: Into<Error>>(what: &str, f: impl FnOnce() -> Result<T, E>) -> PyResult<T> {
    catch(f).map_err(failed(what))
}

/// Whether an entry is armed to panic (`_panic_on_entry`): one relaxed load per call
/// when not.
static ARMED: AtomicBool = AtomicBool::new(false);
static ARMED_NAME: Mutex<String> = Mutex::new(String::new());

/// The body `f` of the binding `what` (`"Class.method"`, `"Class()"` for a constructor,
/// `"function"`), with any Rust panic inside it turned into `pendular.SimulationError`
/// naming `what`.
pub fn entry<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    let body = || {
        if ARMED.load(Ordering::Relaxed) {
            let mut name = ARMED_NAME.lock().unwrap_or_else(|e| e.into_inner());
            if *name == what {
                name.clear();
                ARMED.store(false, Ordering::Relaxed);
                drop(name);
                panic!("panic injected by _panic_on_entry");
            }
        }
        f()
    };
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(r) => r,
        Err(payload) => Err(failed(what)(Failure::Panic(panic_message(payload)))),
    }
}

/// Panics inside the guard, to test that a panic reaches Python as a
/// `pendular.SimulationError` naming the call (`_core._panic_for_tests`).
#[pyfunction]
pub fn _panic_for_tests(message: &str) -> PyResult<()> {
    entry("_panic_for_tests", || {
        guard("_panic_for_tests", || -> Result<(), Error> {
            panic!("{message}")
        })
    })
}

/// Arms the binding named `what` (as [`entry`] names it) to panic at its next call, or
/// disarms with `None`: tests prove with it that an entry is guarded.
#[pyfunction]
#[pyo3(signature = (what=None))]
pub fn _panic_on_entry(what: Option<String>) -> PyResult<()> {
    entry("_panic_on_entry", || {
        let mut name = ARMED_NAME.lock().unwrap_or_else(|e| e.into_inner());
        ARMED.store(what.is_some(), Ordering::Relaxed);
        *name = what.unwrap_or_default();
        Ok(())
    })
}
