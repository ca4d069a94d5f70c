//! Bindings of the wet engine: the capillary analysis of a packing and the suction of a
//! simulation (its methods are in `engine.rs`, which calls these). Conversions only; the
//! physics is in `pendular-core`.
use crate::convert::{deprecated_item, mat3, shifts, vec3s};
use crate::engine::PyPacking;
use crate::errors::{catch, failed, invalid};
use numpy::{PyArray1, PyArray2};
use pendular_core::analysis::capillary_state as cs;
use pendular_core::analysis::capillary_state::{CapillaryState, Solver};
use pendular_core::capillary::law::{
    BridgeRule, CapillaryLaw, CapillarySettings, OverlapRule, DEFAULT_CONTACT_ANGLE,
    DEFAULT_SURFACE_TENSION,
};
use pendular_core::simulation::Simulation;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Validated settings; `None` takes the engine's default.
pub fn settings(
    suction: f64,
    surface_tension: Option<f64>,
    contact_angle: Option<f64>,
    rule: Option<&str>,
    overlap: Option<&str>,
) -> PyResult<CapillarySettings> {
    let rule = rule.map_or(Ok(BridgeRule::default()), BridgeRule::parse);
    let overlap = overlap.map_or(Ok(OverlapRule::default()), OverlapRule::parse);
    CapillarySettings::new(
        suction,
        surface_tension.unwrap_or(DEFAULT_SURFACE_TENSION),
        contact_angle.unwrap_or(DEFAULT_CONTACT_ANGLE),
        rule.map_err(invalid)?,
        overlap.map_err(invalid)?,
    )
    .map_err(invalid)
}

/// The capillary law of a wet simulation (`Simulation.capillary_settings`).
#[pyclass(name = "CapillarySettings", module = "pendular._core", frozen, get_all)]
pub struct PyCapillarySettings {
    /// Suction `uc = un - uw` [Pa].
    suction: f64,
    /// Surface tension [N/m].
    surface_tension: f64,
    /// Contact angle [rad].
    contact_angle: f64,
    /// Bridge rule: `"equilibrium"` or `"contact"`.
    rule: &'static str,
    /// Overlap convention: `"zero"` or `"geometric"`.
    overlap: &'static str,
    /// Largest rupture distance over the packing's radius pairs [m] (the neighbour range).
    max_rupture_distance: f64,
    /// Measured largest relative force error of the engine's bridge table [-].
    table_force_error: f64,
    /// Measured largest relative volume error of the engine's bridge table [-].
    table_volume_error: f64,
    /// Bridges of the last force pass.
    n_bridges: usize,
}

#[pymethods]
impl PyCapillarySettings {
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        deprecated_item(slf.as_any(), "CapillarySettings", key, &[])
    }
    fn __repr__(&self) -> String {
        format!(
            "CapillarySettings(suction={} Pa, surface_tension={} N/m, contact_angle={} rad, rule={:?}, overlap={:?}, n_bridges={})",
            self.suction, self.surface_tension, self.contact_angle, self.rule, self.overlap, self.n_bridges
        )
    }
}

impl PyCapillarySettings {
    pub fn of(law: &CapillaryLaw, n_bridges: usize) -> Self {
        let s = &law.settings;
        Self {
            suction: s.suction,
            surface_tension: s.surface_tension,
            contact_angle: s.contact_angle,
            rule: s.rule.name(),
            overlap: s.overlap.name(),
            max_rupture_distance: law.max_rupture_distance,
            table_force_error: law.table.max_relative_error.force(),
            table_volume_error: law.table.max_relative_error.volume(),
            n_bridges,
        }
    }
}

/// Per-bridge columns of a capillary analysis (numpy arrays, one entry per bridge).
#[pyclass(name = "BridgeColumns", module = "pendular._core", frozen, get_all)]
pub struct PyBridgeColumns {
    /// Particle 1 (packing order).
    i: Py<PyArray1<i64>>,
    /// Particle 2.
    j: Py<PyArray1<i64>>,
    /// Periodic image of j, in cell edges, (n, 3).
    shift: Py<PyArray2<i64>>,
    /// Branch vector from centre i to centre j (n, 3) [m].
    branch: Py<PyArray2<f64>>,
    /// Geometric surface gap `|l| - R1 - R2` [m] (negative: overlap).
    gap: Py<PyArray1<f64>>,
    /// Distance the bridge was solved at [m] (0 for overlaps under `"zero"`).
    distance: Py<PyArray1<f64>>,
    /// Filling angle on sphere i [rad].
    delta1: Py<PyArray1<f64>>,
    /// Filling angle on sphere j [rad].
    delta2: Py<PyArray1<f64>>,
    /// Liquid volume [m^3].
    volume: Py<PyArray1<f64>>,
    /// Attractive force norm (Eq. 30) [N].
    force: Py<PyArray1<f64>>,
    /// Meniscus (fluid-fluid) area [m^2].
    area: Py<PyArray1<f64>>,
    /// Wetted area of sphere i [m^2].
    wetted_area1: Py<PyArray1<f64>>,
    /// Wetted area of sphere j [m^2].
    wetted_area2: Py<PyArray1<f64>>,
    /// Contact-line length on sphere i [m].
    contact_line1: Py<PyArray1<f64>>,
    /// Contact-line length on sphere j [m].
    contact_line2: Py<PyArray1<f64>>,
    /// Transverse moment of the meniscus normal [m^2].
    nn11: Py<PyArray1<f64>>,
    /// Axial moment of the meniscus normal [m^2].
    nn33: Py<PyArray1<f64>>,
    /// Neck radius [m].
    neck_radius: Py<PyArray1<f64>>,
    /// Whether the spheres touch or overlap (gap <= 0).
    at_contact: Py<PyArray1<bool>>,
}

#[pymethods]
impl PyBridgeColumns {
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        deprecated_item(slf.as_any(), "BridgeColumns", key, &[])
    }
    fn __len__(&self, py: Python<'_>) -> usize {
        numpy::PyUntypedArrayMethods::len(self.gap.bind(py))
    }
}

/// Result of a capillary analysis (wrapped by `pendular.wet.CapillaryState`). SI units,
/// compression positive.
#[pyclass(name = "CapillaryState", module = "pendular._core", frozen, get_all)]
pub struct PyCapillaryState {
    /// Suction [Pa].
    suction: f64,
    /// Surface tension [N/m].
    surface_tension: f64,
    /// Contact angle [rad].
    contact_angle: f64,
    /// Bridge rule.
    rule: &'static str,
    /// Overlap convention.
    overlap: &'static str,
    /// Whether the bridges were solved exactly (else by table).
    exact: bool,
    /// Bridges.
    n_bridges: usize,
    /// Bridges between touching or overlapping spheres.
    n_contact_bridges: usize,
    /// Bridges between separated spheres.
    n_distant_bridges: usize,
    /// Overlapping pairs.
    n_contacts: usize,
    /// Cell volume [m^3].
    volume: f64,
    /// Solid volume [m^3].
    solid_volume: f64,
    /// Sum of the pairwise overlap lenses [m^3].
    overlap_volume: f64,
    /// Void volume [m^3].
    void_volume: f64,
    /// Liquid volume [m^3].
    liquid_volume: f64,
    /// Degree of saturation [-].
    saturation: f64,
    /// Largest overlap / (R1 + R2) among the bridges [-].
    max_overlap_ratio: f64,
    /// mu_Vw (3, 3) [m^3].
    mu_vw: Py<PyArray2<f64>>,
    /// mu_Ssw (3, 3) [m^3].
    mu_ssw: Py<PyArray2<f64>>,
    /// mu_Snw (3, 3) [m^2].
    mu_snw: Py<PyArray2<f64>>,
    /// mu_Gamma (3, 3) [m^2].
    mu_gamma: Py<PyArray2<f64>>,
    /// Capillary stress from the microstructure, Eq. 25 (3, 3) [Pa].
    sigma_cap: Py<PyArray2<f64>>,
    /// Capillary stress from the bridge forces, Eq. 32 (3, 3) [Pa].
    sigma_cap_dem: Py<PyArray2<f64>>,
    /// Fabric of the overlapping pairs (3, 3) [-].
    fabric: Py<PyArray2<f64>>,
    /// A simulation's contact stress (3, 3) [Pa]; None for a bare packing.
    sigma_cont: Option<Py<PyArray2<f64>>>,
    /// Per-bridge columns.
    bridges: Py<PyBridgeColumns>,
}

fn bridge_columns(py: Python<'_>, b: &[cs::BridgeRecord]) -> PyResult<Py<PyBridgeColumns>> {
    let f =
        |g: &dyn Fn(&cs::BridgeRecord) -> f64| PyArray1::from_iter(py, b.iter().map(g)).unbind();
    let ids = |g: &dyn Fn(&cs::BridgeRecord) -> u32| {
        PyArray1::from_iter(py, b.iter().map(|r| i64::from(g(r)))).unbind()
    };
    Py::new(
        py,
        PyBridgeColumns {
            i: ids(&|r| r.i),
            j: ids(&|r| r.j),
            shift: shifts(py, &b.iter().map(|r| r.shift).collect::<Vec<_>>()).unbind(),
            branch: vec3s(py, &b.iter().map(|r| r.branch).collect::<Vec<_>>()).unbind(),
            gap: f(&|r| r.gap),
            distance: f(&|r| r.distance),
            delta1: f(&|r| r.bridge.delta1),
            delta2: f(&|r| r.bridge.delta2),
            volume: f(&|r| r.bridge.volume),
            force: f(&|r| r.bridge.force),
            area: f(&|r| r.bridge.area),
            wetted_area1: f(&|r| r.bridge.wetted_area1),
            wetted_area2: f(&|r| r.bridge.wetted_area2),
            contact_line1: f(&|r| r.bridge.contact_line1),
            contact_line2: f(&|r| r.bridge.contact_line2),
            nn11: f(&|r| r.bridge.nn11),
            nn33: f(&|r| r.bridge.nn33),
            neck_radius: f(&|r| r.bridge.neck_radius),
            at_contact: PyArray1::from_iter(py, b.iter().map(|r| r.at_contact())).unbind(),
        },
    )
}

fn state(py: Python<'_>, st: &CapillaryState) -> PyResult<PyCapillaryState> {
    let s = &st.settings;
    let m = |x| mat3(py, x).unbind();
    Ok(PyCapillaryState {
        suction: s.suction,
        surface_tension: s.surface_tension,
        contact_angle: s.contact_angle,
        rule: s.rule.name(),
        overlap: s.overlap.name(),
        exact: st.exact,
        n_bridges: st.bridges.len(),
        n_contact_bridges: st.n_contact_bridges,
        n_distant_bridges: st.n_distant_bridges,
        n_contacts: st.n_contacts,
        volume: st.volume,
        solid_volume: st.solid_volume,
        overlap_volume: st.overlap_volume,
        void_volume: st.void_volume,
        liquid_volume: st.liquid_volume,
        saturation: st.saturation,
        max_overlap_ratio: st.max_overlap_ratio,
        mu_vw: m(&st.mu_vw),
        mu_ssw: m(&st.mu_ssw),
        mu_snw: m(&st.mu_snw),
        mu_gamma: m(&st.mu_gamma),
        sigma_cap: m(&st.sigma_cap),
        sigma_cap_dem: m(&st.sigma_cap_dem),
        fabric: m(&st.fabric),
        sigma_cont: st.sigma_cont.as_ref().map(m),
        bridges: bridge_columns(py, &st.bridges)?,
    })
}

/// Capillary analysis of a packing (see `pendular.capillary_state`).
#[pyfunction]
#[pyo3(signature = (packing, suction, *, surface_tension=None, contact_angle=None, rule=None, overlap=None, exact=true, cache_dir=None))]
#[allow(clippy::too_many_arguments)]
fn capillary_state(
    py: Python<'_>,
    packing: &PyPacking,
    suction: f64,
    surface_tension: Option<f64>,
    contact_angle: Option<f64>,
    rule: Option<&str>,
    overlap: Option<&str>,
    exact: bool,
    cache_dir: Option<PathBuf>,
) -> PyResult<PyCapillaryState> {
    let s = settings(suction, surface_tension, contact_angle, rule, overlap)?;
    let pk = &packing.inner;
    let st = py
        .detach(|| {
            catch(|| {
                let solver = if exact {
                    Solver::default()
                } else {
                    cs::table_solver(pk, &s, cache_dir.as_deref())?
                };
                cs::analyse(pk, &s, &solver)
            })
        })
        .map_err(failed("capillary_state"))?;
    state(py, &st)
}

/// `Simulation.set_suction`.
pub fn set_suction(
    py: Python<'_>,
    sim: &mut Simulation,
    s: CapillarySettings,
    cache_dir: Option<PathBuf>,
) -> PyResult<()> {
    py.detach(move || catch(|| sim.set_suction(s, cache_dir.as_deref())))
        .map_err(failed("Simulation.set_suction"))
}

/// `Simulation.capillary_settings`.
pub fn capillary_settings(sim: &Simulation) -> Option<PyCapillarySettings> {
    sim.capillary_law()
        .map(|law| PyCapillarySettings::of(law, sim.bridge_count()))
}

/// `Simulation.capillary_state`: the engine's bridges, re-solved exactly or by its table.
pub fn sim_capillary_state(
    py: Python<'_>,
    sim: &Simulation,
    exact: bool,
) -> PyResult<PyCapillaryState> {
    let st = py
        .detach(|| {
            catch(|| {
                let solver = match (exact, sim.capillary_law()) {
                    (false, Some(l)) => Solver::Table(l.table.clone()),
                    _ => Solver::default(),
                };
                sim.capillary_state(&solver)
            })
        })
        .map_err(failed("Simulation.capillary_state"))?;
    state(py, &st)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCapillarySettings>()?;
    m.add_class::<PyCapillaryState>()?;
    m.add_class::<PyBridgeColumns>()?;
    m.add_function(wrap_pyfunction!(capillary_state, m)?)?;
    Ok(())
}
