//! Bindings of the resumable isotropic compression (`IsotropicCompression`,
//! `IsotropicState`) and the options shared with `Simulation.compress_isotropic`.
use crate::engine::{PyCallback, PyIsotropicReport, PySimulation};
use crate::errors::{entry, guard};
use pendular_core::simulation::experiments::{
    IsotropicCompression, IsotropicOptions, IsotropicState, Progress,
};
use pyo3::prelude::*;

/// The options of an isotropic compression, `None` taking the engine's default
/// (`pendular._core.DEFAULTS`); shared by `Simulation.compress_isotropic` and
/// `IsotropicCompression`, so both run the same compression.
#[allow(clippy::too_many_arguments)]
pub(crate) fn options(
    stress: f64,
    void_ratio: Option<f64>,
    compaction_friction_deg: Option<f64>,
    unbalanced_tol: Option<f64>,
    stress_tol: Option<f64>,
    friction_factor: Option<f64>,
    void_ratio_tol: Option<f64>,
    inertial_number: Option<f64>,
    check_every: Option<u64>,
    max_steps: Option<u64>,
) -> IsotropicOptions {
    let d = IsotropicOptions::new(stress);
    IsotropicOptions {
        stress,
        void_ratio,
        compaction_friction_deg,
        unbalanced_tol: unbalanced_tol.unwrap_or(d.unbalanced_tol),
        stress_tol: stress_tol.unwrap_or(d.stress_tol),
        friction_factor: friction_factor.unwrap_or(d.friction_factor),
        void_ratio_tol: void_ratio_tol.unwrap_or(d.void_ratio_tol),
        inertial_number: inertial_number.unwrap_or(d.inertial_number),
        check_every: check_every.unwrap_or(d.check_every),
        max_steps: max_steps.unwrap_or(d.max_steps),
    }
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
    #[pyo3(signature = (sim, stress, void_ratio=None, *, compaction_friction_deg=None, unbalanced_tol=None, stress_tol=None, friction_factor=None, void_ratio_tol=None, inertial_number=None, check_every=None, max_steps=None, state=None, undo=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mut sim: PyRefMut<'_, PySimulation>,
        stress: f64,
        void_ratio: Option<f64>,
        compaction_friction_deg: Option<f64>,
        unbalanced_tol: Option<f64>,
        stress_tol: Option<f64>,
        friction_factor: Option<f64>,
        void_ratio_tol: Option<f64>,
        inertial_number: Option<f64>,
        check_every: Option<u64>,
        max_steps: Option<u64>,
        state: Option<PyRef<'_, PyIsotropicState>>,
        undo: Option<PyRef<'_, PySimulation>>,
    ) -> PyResult<Self> {
        entry("IsotropicCompression()", || {
            let opts = options(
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
            );
            let inner = guard("IsotropicCompression()", || match state {
                None => sim.inner.begin_isotropic(&opts),
                Some(s) => {
                    IsotropicCompression::resume(&opts, (*s).into(), undo.map(|u| u.inner.clone()))
                }
            })?;
            Ok(Self { inner })
        })
    }

    /// Run on `sim` until the compression ends (its `IsotropicReport`) or `max_checks` more
    /// checks are done (None: paused, checkpointable).
    #[pyo3(signature = (sim, max_checks=None, callback=None))]
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        mut sim: PyRefMut<'py, PySimulation>,
        max_checks: Option<u64>,
        callback: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Option<PyIsotropicReport>> {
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
            let scaling = sim.inner.options().density_scaling;
            Ok(rep.map(|r| PyIsotropicReport::of(py, &r, scaling)))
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
