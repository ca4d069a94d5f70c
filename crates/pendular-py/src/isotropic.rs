//! Bindings of the resumable isotropic compression (`IsotropicCompression`,
//! `IsotropicState`) and the report dict shared with `Simulation.compress_isotropic`.
use crate::engine::{mat3, PyCallback, PySimulation};
use crate::errors::{entry, guard};
use pendular_core::simulation::experiments::{
    IsotropicCompression, IsotropicOptions, IsotropicReport, IsotropicState, Progress,
};
use pendular_core::simulation::Simulation;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The report of an isotropic compression as the dict `compress_isotropic` documents.
pub(crate) fn report_dict<'py>(
    py: Python<'py>,
    rep: &IsotropicReport,
    sim: &Simulation,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", rep.steps)?;
    d.set_item("void_ratio", rep.void_ratio)?;
    d.set_item("coordination", rep.coordination)?;
    d.set_item("stress_Pa", mat3(py, &rep.stress))?;
    d.set_item("unbalanced_force", rep.unbalanced)?;
    d.set_item("compaction_friction_deg", rep.compaction_friction_deg)?;
    d.set_item("converged", rep.converged)?;
    d.set_item("interrupted", rep.interrupted)?;
    d.set_item("stop_reason", rep.stop.describe())?;
    d.set_item("density_scaling", sim.options().density_scaling)?;
    Ok(d)
}

/// Where an isotropic compression stands between two checks (see
/// `pendular_core::simulation::experiments::IsotropicState`); with the simulation saved
/// at the same moment and the undo snapshot, it resumes the compression exactly.
#[pyclass(name = "IsotropicState", module = "pendular._core", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct PyIsotropicState {
    /// Step count when the compression began.
    start_step: u64,
    /// Friction restored after compaction [deg].
    working_friction_deg: f64,
    /// Current compaction friction [deg].
    friction_deg: f64,
    /// Current factor on tan(phi) of a friction decrease [-].
    factor: f64,
    /// Undos of an overshooting decrease so far.
    refinements: u32,
    /// The target void ratio was found out of reach.
    unreachable: bool,
    /// Compaction over, working friction restored, finding equilibrium.
    equilibrium: bool,
    /// Friction of the undo snapshot [deg], when one is held.
    undo_friction_deg: Option<f64>,
    /// Undo snapshots taken so far (a new value: a new snapshot to save).
    undo_count: u64,
}

impl From<PyIsotropicState> for IsotropicState {
    fn from(s: PyIsotropicState) -> Self {
        Self {
            start_step: s.start_step,
            working_friction_deg: s.working_friction_deg,
            friction_deg: s.friction_deg,
            factor: s.factor,
            refinements: s.refinements,
            unreachable: s.unreachable,
            equilibrium: s.equilibrium,
            undo_friction_deg: s.undo_friction_deg,
            undo_count: s.undo_count,
        }
    }
}

impl From<IsotropicState> for PyIsotropicState {
    fn from(s: IsotropicState) -> Self {
        Self {
            start_step: s.start_step,
            working_friction_deg: s.working_friction_deg,
            friction_deg: s.friction_deg,
            factor: s.factor,
            refinements: s.refinements,
            unreachable: s.unreachable,
            equilibrium: s.equilibrium,
            undo_friction_deg: s.undo_friction_deg,
            undo_count: s.undo_count,
        }
    }
}

#[pymethods]
impl PyIsotropicState {
    #[new]
    #[pyo3(signature = (*, start_step, working_friction_deg, friction_deg, factor, refinements, unreachable, equilibrium, undo_friction_deg, undo_count))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        start_step: u64,
        working_friction_deg: f64,
        friction_deg: f64,
        factor: f64,
        refinements: u32,
        unreachable: bool,
        equilibrium: bool,
        undo_friction_deg: Option<f64>,
        undo_count: u64,
    ) -> PyResult<Self> {
        entry("IsotropicState()", || {
            Ok(Self {
                start_step,
                working_friction_deg,
                friction_deg,
                factor,
                refinements,
                unreachable,
                equilibrium,
                undo_friction_deg,
                undo_count,
            })
        })
    }
}

/// An isotropic compression that can pause between checks and resume from a checkpoint.
#[pyclass(name = "IsotropicCompression", module = "pendular._core")]
pub struct PyIsotropicCompression {
    inner: IsotropicCompression,
}

#[pymethods]
impl PyIsotropicCompression {
    /// Begin on `sim` (setting its servo-control and compaction friction), or, with
    /// `state`, continue a checkpointed one (`undo` given exactly when the state holds one).
    #[new]
    #[pyo3(signature = (sim, stress, void_ratio=None, compaction_friction_deg=None, unbalanced_tol=0.01, stress_tol=0.005, friction_factor=0.9, void_ratio_tol=0.002, inertial_number=0.01, check_every=200, max_steps=3_000_000, *, state=None, undo=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mut sim: PyRefMut<'_, PySimulation>,
        stress: f64,
        void_ratio: Option<f64>,
        compaction_friction_deg: Option<f64>,
        unbalanced_tol: f64,
        stress_tol: f64,
        friction_factor: f64,
        void_ratio_tol: f64,
        inertial_number: f64,
        check_every: u64,
        max_steps: u64,
        state: Option<PyRef<'_, PyIsotropicState>>,
        undo: Option<PyRef<'_, PySimulation>>,
    ) -> PyResult<Self> {
        entry("IsotropicCompression()", || {
            let opts = IsotropicOptions {
                stress,
                void_ratio,
                compaction_friction_deg,
                unbalanced_tol,
                stress_tol,
                friction_factor,
                void_ratio_tol,
                inertial_number,
                check_every,
                max_steps,
            };
            let inner = guard("IsotropicCompression()", || match state {
                None => sim.inner.begin_isotropic(&opts),
                Some(s) => {
                    IsotropicCompression::resume(&opts, (*s).into(), undo.map(|u| u.inner.clone()))
                }
            })?;
            Ok(Self { inner })
        })
    }

    /// Run on `sim` until the compression ends (its report dict) or `max_checks` more
    /// checks are done (None: paused, checkpointable).
    #[pyo3(signature = (sim, max_checks=None, callback=None))]
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        mut sim: PyRefMut<'py, PySimulation>,
        max_checks: Option<u64>,
        callback: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        entry("IsotropicCompression.advance", || {
            let mut pc = PyCallback {
                py,
                cb: callback,
                err: None,
            };
            let mut f = |p: &Progress<'_>| pc.call(p);
            let inner = &mut self.inner;
            let s = &mut sim.inner;
            let rep = guard("IsotropicCompression.advance", || {
                inner.advance(s, Some(&mut f), max_checks)
            })?;
            if let Some(e) = pc.err {
                return Err(e);
            }
            rep.map(|r| report_dict(py, &r, &sim.inner)).transpose()
        })
    }

    /// The state to checkpoint with the simulation.
    #[getter]
    fn state(&self) -> PyResult<PyIsotropicState> {
        entry("IsotropicCompression.state", || {
            Ok(self.inner.state().into())
        })
    }

    /// The undo snapshot (a copy), when one is held.
    #[getter]
    fn undo(&self) -> PyResult<Option<PySimulation>> {
        entry("IsotropicCompression.undo", || {
            Ok(self.inner.undo().map(|s| PySimulation { inner: s.clone() }))
        })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyIsotropicState>()?;
    m.add_class::<PyIsotropicCompression>()?;
    Ok(())
}
