//! Bindings of the wet engine: the capillary analysis of a packing and the suction of a
//! simulation. Conversions only; the physics is in `pendular-core`.
use crate::engine::{PyPacking, PySimulation};
use crate::errors::{catch, entry, failed, invalid};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray2};
use pendular_core::analysis::capillary_state as cs;
use pendular_core::analysis::capillary_state::{CapillaryState, Solver};
use pendular_core::capillary::law::{BridgeRule, CapillarySettings, OverlapRule};
use pendular_core::geometry::Mat3;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

fn mat3<'py>(py: Python<'py>, m: &Mat3) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = m.iter().flatten().copied().collect();
    Array2::from_shape_vec((3, 3), flat)
        .expect("3 x 3")
        .into_pyarray(py)
}

fn settings(
    suction: f64,
    surface_tension: f64,
    contact_angle: f64,
    rule: &str,
    overlap: &str,
) -> PyResult<CapillarySettings> {
    let rule = BridgeRule::parse(rule).map_err(invalid)?;
    let overlap = OverlapRule::parse(overlap).map_err(invalid)?;
    CapillarySettings::new(suction, surface_tension, contact_angle, rule, overlap).map_err(invalid)
}

/// The capillary settings into `d`: `suction` [Pa], `surface_tension` [N/m],
/// `contact_angle` [rad], `rule`, `overlap`.
fn settings_items(d: &Bound<'_, PyDict>, s: &CapillarySettings) -> PyResult<()> {
    d.set_item("suction", s.suction)?;
    d.set_item("surface_tension", s.surface_tension)?;
    d.set_item("contact_angle", s.contact_angle)?;
    d.set_item("rule", s.rule.name())?;
    d.set_item("overlap", s.overlap.name())?;
    Ok(())
}

fn state_dict<'py>(py: Python<'py>, st: &CapillaryState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let s = &st.settings;
    settings_items(&d, s)?;
    d.set_item("exact", st.exact)?;
    d.set_item("n_bridges", st.bridges.len())?;
    d.set_item("n_contact_bridges", st.n_contact_bridges)?;
    d.set_item("n_distant_bridges", st.n_distant_bridges)?;
    d.set_item("n_contacts", st.n_contacts)?;
    d.set_item("volume", st.volume)?;
    d.set_item("solid_volume", st.solid_volume)?;
    d.set_item("overlap_volume", st.overlap_volume)?;
    d.set_item("void_volume", st.void_volume)?;
    d.set_item("liquid_volume", st.liquid_volume)?;
    d.set_item("saturation", st.saturation)?;
    d.set_item("max_overlap_ratio", st.max_overlap_ratio)?;
    d.set_item("mu_vw", mat3(py, &st.mu_vw))?;
    d.set_item("mu_ssw", mat3(py, &st.mu_ssw))?;
    d.set_item("mu_snw", mat3(py, &st.mu_snw))?;
    d.set_item("mu_gamma", mat3(py, &st.mu_gamma))?;
    d.set_item("sigma_cap", mat3(py, &st.sigma_cap))?;
    d.set_item("sigma_cap_dem", mat3(py, &st.sigma_cap_dem))?;
    d.set_item("fabric", mat3(py, &st.fabric))?;
    match &st.sigma_cont {
        Some(m) => d.set_item("sigma_cont", mat3(py, m))?,
        None => d.set_item("sigma_cont", py.None())?,
    }
    let b = &st.bridges;
    let n = b.len();
    let cols = PyDict::new(py);
    cols.set_item(
        "i",
        Array1::from_iter(b.iter().map(|r| r.i as i64)).into_pyarray(py),
    )?;
    cols.set_item(
        "j",
        Array1::from_iter(b.iter().map(|r| r.j as i64)).into_pyarray(py),
    )?;
    let sh: Vec<i64> = b.iter().flat_map(|r| r.shift.map(|s| s as i64)).collect();
    cols.set_item(
        "shift",
        Array2::from_shape_vec((n, 3), sh)
            .expect("n x 3")
            .into_pyarray(py),
    )?;
    let br: Vec<f64> = b.iter().flat_map(|r| r.branch).collect();
    cols.set_item(
        "branch",
        Array2::from_shape_vec((n, 3), br)
            .expect("n x 3")
            .into_pyarray(py),
    )?;
    let f =
        |g: &dyn Fn(&cs::BridgeRecord) -> f64| Array1::from_iter(b.iter().map(g)).into_pyarray(py);
    cols.set_item("gap", f(&|r| r.gap))?;
    cols.set_item("distance", f(&|r| r.distance))?;
    cols.set_item("delta1", f(&|r| r.bridge.delta1))?;
    cols.set_item("delta2", f(&|r| r.bridge.delta2))?;
    cols.set_item("volume", f(&|r| r.bridge.volume))?;
    cols.set_item("force", f(&|r| r.bridge.force))?;
    cols.set_item("area", f(&|r| r.bridge.area))?;
    cols.set_item("wetted_area1", f(&|r| r.bridge.wetted_area1))?;
    cols.set_item("wetted_area2", f(&|r| r.bridge.wetted_area2))?;
    cols.set_item("contact_line1", f(&|r| r.bridge.contact_line1))?;
    cols.set_item("contact_line2", f(&|r| r.bridge.contact_line2))?;
    cols.set_item("nn11", f(&|r| r.bridge.nn11))?;
    cols.set_item("nn33", f(&|r| r.bridge.nn33))?;
    cols.set_item("neck_radius", f(&|r| r.bridge.neck_radius))?;
    cols.set_item(
        "at_contact",
        Array1::from_iter(b.iter().map(|r| r.at_contact())).into_pyarray(py),
    )?;
    d.set_item("bridges", cols)?;
    Ok(d)
}

/// Capillary analysis of a packing (see `pendular.capillary_state`).
#[pyfunction]
#[pyo3(signature = (packing, suction, surface_tension, contact_angle, rule, overlap, exact, cache_dir=None))]
#[allow(clippy::too_many_arguments)]
fn capillary_state<'py>(
    py: Python<'py>,
    packing: &PyPacking,
    suction: f64,
    surface_tension: f64,
    contact_angle: f64,
    rule: &str,
    overlap: &str,
    exact: bool,
    cache_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("capillary_state", || {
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
        state_dict(py, &st)
    })
}

/// Impose or change the suction of a simulation (see `Simulation.set_suction`).
#[pyfunction]
#[pyo3(signature = (sim, suction, surface_tension, contact_angle, rule, overlap, cache_dir=None))]
#[allow(clippy::too_many_arguments)]
fn sim_set_suction(
    py: Python<'_>,
    mut sim: PyRefMut<'_, PySimulation>,
    suction: f64,
    surface_tension: f64,
    contact_angle: f64,
    rule: &str,
    overlap: &str,
    cache_dir: Option<PathBuf>,
) -> PyResult<()> {
    entry("sim_set_suction", || {
        let s = settings(suction, surface_tension, contact_angle, rule, overlap)?;
        let inner = &mut sim.inner;
        py.detach(move || catch(|| inner.set_suction(s, cache_dir.as_deref())))
            .map_err(failed("Simulation.set_suction"))
    })
}

/// Remove the suction (dry again); returns whether one was set.
#[pyfunction]
fn sim_remove_suction(py: Python<'_>, mut sim: PyRefMut<'_, PySimulation>) -> PyResult<bool> {
    entry("sim_remove_suction", || {
        let inner = &mut sim.inner;
        Ok(py.detach(move || inner.remove_suction()))
    })
}

/// The capillary settings of a simulation as a dict, or None when dry.
#[pyfunction]
fn sim_capillary_settings<'py>(
    py: Python<'py>,
    sim: PyRef<'_, PySimulation>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    entry("sim_capillary_settings", || {
        let Some(law) = sim.inner.capillary_law() else {
            return Ok(None);
        };
        let s = &law.settings;
        let d = PyDict::new(py);
        settings_items(&d, s)?;
        d.set_item("max_rupture_distance", law.max_rupture_distance)?;
        d.set_item("table_force_error", law.table.max_relative_error.force())?;
        d.set_item("table_volume_error", law.table.max_relative_error.volume())?;
        d.set_item("n_bridges", sim.inner.bridge_count())?;
        Ok(Some(d))
    })
}

/// Capillary analysis of a simulation's current bridges (see `Simulation.capillary_state`).
#[pyfunction]
#[pyo3(signature = (sim, exact=true))]
fn sim_capillary_state<'py>(
    py: Python<'py>,
    sim: PyRef<'_, PySimulation>,
    exact: bool,
) -> PyResult<Bound<'py, PyDict>> {
    entry("sim_capillary_state", || {
        let inner = &sim.inner;
        let st = py
            .detach(|| {
                catch(|| {
                    let solver = if exact {
                        Solver::default()
                    } else {
                        match inner.capillary_law() {
                            Some(l) => Solver::Table(l.table.clone()),
                            None => Solver::default(),
                        }
                    };
                    inner.capillary_state(&solver)
                })
            })
            .map_err(failed("Simulation.capillary_state"))?;
        state_dict(py, &st)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Wet state files reload with their capillary law.
    crate::engine::register_part_factory(pendular_core::capillary::law::part_factory);
    m.add_function(wrap_pyfunction!(capillary_state, m)?)?;
    m.add_function(wrap_pyfunction!(sim_set_suction, m)?)?;
    m.add_function(wrap_pyfunction!(sim_remove_suction, m)?)?;
    m.add_function(wrap_pyfunction!(sim_capillary_settings, m)?)?;
    m.add_function(wrap_pyfunction!(sim_capillary_state, m)?)?;
    Ok(())
}
