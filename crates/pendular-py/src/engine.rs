//! Bindings of the DEM engine: `Material`, `Packing`, `Simulation`. Conversions and
//! wrappers only; the physics is in `pendular-core`.
use crate::errors::{catch, entry, failed, guard, invalid};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pendular_core::contact::Material;
use pendular_core::control::AxisControl;
use pendular_core::geometry::{Mat3, Vec3};
use pendular_core::io;
use pendular_core::packing::Packing;
use pendular_core::simulation::experiments::{IsotropicOptions, Progress, TriaxialOptions};
use pendular_core::simulation::PairPart;
use pendular_core::simulation::{SimOptions, Simulation, StabilityLimits};
use pendular_core::InvalidInput;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;

/// Builds an extra pair law from its name and parameters when a state file is loaded
/// (see `pendular_core::io::PartFactory`); `None` for names it does not know.
pub type PartFactory = fn(&str, &[f64]) -> Option<Result<Box<dyn PairPart>, InvalidInput>>;

static PART_FACTORIES: Mutex<Vec<PartFactory>> = Mutex::new(Vec::new());

/// Register a factory for `Simulation.load` (binding files of other pair laws call this
/// from their `register`, e.g. the capillary bridge law).
#[allow(dead_code)]
pub fn register_part_factory(f: PartFactory) {
    PART_FACTORIES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(f);
}

fn registered_parts(name: &str, params: &[f64]) -> Option<Result<Box<dyn PairPart>, InvalidInput>> {
    let list = PART_FACTORIES.lock().unwrap_or_else(|e| e.into_inner());
    list.iter().find_map(|f| f(name, params))
}

fn vec3s<'py>(py: Python<'py>, v: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("n x 3")
        .into_pyarray(py)
}

pub(crate) fn mat3<'py>(py: Python<'py>, m: &Mat3) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = m.iter().flatten().copied().collect();
    Array2::from_shape_vec((3, 3), flat)
        .expect("3 x 3")
        .into_pyarray(py)
}

fn mat3s<'py>(py: Python<'py>, v: &[Mat3]) -> Bound<'py, PyArray3<f64>> {
    let flat: Vec<f64> = v.iter().flatten().flatten().copied().collect();
    Array3::from_shape_vec((v.len(), 3, 3), flat)
        .expect("n x 3 x 3")
        .into_pyarray(py)
}

fn read_vec3s(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec3>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(invalid(InvalidInput::new(
            name,
            format!("has shape {:?}; expected (N, 3)", v.shape()),
        )));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// The limits `Simulation.run` checks to stop an unstable run (see
/// `pendular_core::simulation::StabilityLimits`): `max_step_displacement` (|v| dt / R, -),
/// `max_overlap` ((R1 + R2 - |l|) / (R1 + R2), -), `max_kinetic_growth` (factor between
/// two checks with no driven axis, -), `check_every` (steps; 0: off).
#[pyclass(name = "StabilityLimits", module = "pendular._core", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct PyStabilityLimits {
    pub max_step_displacement: f64,
    pub max_overlap: f64,
    pub max_kinetic_growth: f64,
    pub check_every: u64,
}

impl From<StabilityLimits> for PyStabilityLimits {
    fn from(l: StabilityLimits) -> Self {
        Self {
            max_step_displacement: l.max_step_displacement,
            max_overlap: l.max_overlap,
            max_kinetic_growth: l.max_kinetic_growth,
            check_every: l.check_every,
        }
    }
}

#[pymethods]
impl PyStabilityLimits {
    #[new]
    #[pyo3(signature = (*, max_step_displacement=None, max_overlap=None, max_kinetic_growth=None, check_every=None))]
    fn new(
        max_step_displacement: Option<f64>,
        max_overlap: Option<f64>,
        max_kinetic_growth: Option<f64>,
        check_every: Option<u64>,
    ) -> PyResult<Self> {
        entry("StabilityLimits()", || {
            let d = StabilityLimits::default();
            let l = StabilityLimits {
                max_step_displacement: max_step_displacement.unwrap_or(d.max_step_displacement),
                max_overlap: max_overlap.unwrap_or(d.max_overlap),
                max_kinetic_growth: max_kinetic_growth.unwrap_or(d.max_kinetic_growth),
                check_every: check_every.unwrap_or(d.check_every),
            };
            l.check().map_err(invalid)?;
            Ok(l.into())
        })
    }
    fn __repr__(&self) -> PyResult<String> {
        entry("StabilityLimits.__repr__", || {
            Ok(format!(
            "StabilityLimits(max_step_displacement={}, max_overlap={}, max_kinetic_growth={}, check_every={})",
            self.max_step_displacement, self.max_overlap, self.max_kinetic_growth, self.check_every
        ))
        })
    }
}

/// Material parameters (Table 1 of Duriez et al. 2017 plus a density).
#[pyclass(name = "Material", module = "pendular._core", frozen)]
#[derive(Clone)]
pub struct PyMaterial {
    pub inner: Material,
}

#[pymethods]
impl PyMaterial {
    #[new]
    #[pyo3(signature = (kn_over_d=10e6, kt_over_kn=0.21, friction_deg=20.0, density=2500.0))]
    fn new(kn_over_d: f64, kt_over_kn: f64, friction_deg: f64, density: f64) -> PyResult<Self> {
        entry("Material()", || {
            Ok(Self {
                inner: Material::new(kn_over_d, kt_over_kn, friction_deg, density)
                    .map_err(invalid)?,
            })
        })
    }
    /// kn / D [Pa].
    #[getter]
    fn kn_over_d(&self) -> PyResult<f64> {
        entry("Material.kn_over_d", || Ok(self.inner.kn_over_d))
    }
    /// kt / kn [-].
    #[getter]
    fn kt_over_kn(&self) -> PyResult<f64> {
        entry("Material.kt_over_kn", || Ok(self.inner.kt_over_kn))
    }
    /// Friction angle [deg].
    #[getter]
    fn friction_deg(&self) -> PyResult<f64> {
        entry("Material.friction_deg", || Ok(self.inner.friction_deg))
    }
    /// Density [kg/m3].
    #[getter]
    fn density(&self) -> PyResult<f64> {
        entry("Material.density", || Ok(self.inner.density))
    }
    fn __repr__(&self) -> PyResult<String> {
        entry("Material.__repr__", || {
            let m = self.inner;
            Ok(format!(
                "Material(kn_over_d={}, kt_over_kn={}, friction_deg={}, density={})",
                m.kn_over_d, m.kt_over_kn, m.friction_deg, m.density
            ))
        })
    }
}

/// A packing: centres [m], radii [m], periodic box [m].
#[pyclass(name = "Packing", module = "pendular._core")]
#[derive(Clone)]
pub struct PyPacking {
    pub inner: Packing,
}

#[pymethods]
impl PyPacking {
    #[staticmethod]
    #[pyo3(signature = (n, d_min, d_max, seed, solid_fraction=0.3))]
    fn random(
        py: Python<'_>,
        n: usize,
        d_min: f64,
        d_max: f64,
        seed: u64,
        solid_fraction: f64,
    ) -> PyResult<Self> {
        entry("Packing.random", || {
            let p = py
                .detach(|| catch(|| Packing::random(n, d_min, d_max, seed, solid_fraction)))
                .map_err(failed("Packing.random"))?;
            Ok(Self { inner: p })
        })
    }
    #[staticmethod]
    #[pyo3(signature = (centers, radii, cell, overlap_tolerance=0.02))]
    fn from_arrays(
        centers: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        cell: PyReadonlyArray1<'_, f64>,
        overlap_tolerance: f64,
    ) -> PyResult<Self> {
        entry("Packing.from_arrays", || {
            let c = read_vec3s("centers", &centers)?;
            let r: Vec<f64> = radii.as_array().to_vec();
            let l = cell.as_array();
            if l.len() != 3 {
                return Err(invalid(InvalidInput::new(
                    "cell",
                    format!("has {} entries; expected 3 edge lengths (m)", l.len()),
                )));
            }
            let p = guard("Packing.from_arrays", || {
                Packing::from_arrays(c, r, [l[0], l[1], l[2]], overlap_tolerance)
            })?;
            Ok(Self { inner: p })
        })
    }
    #[staticmethod]
    #[pyo3(signature = (path, overlap_tolerance=0.02))]
    fn load(path: PathBuf, overlap_tolerance: f64) -> PyResult<Self> {
        entry("Packing.load", || {
            Ok(Self {
                inner: guard("Packing.load", || {
                    io::load_packing(&path, overlap_tolerance)
                })?,
            })
        })
    }
    fn save(&self, path: PathBuf) -> PyResult<()> {
        entry("Packing.save", || {
            guard("Packing.save", || io::save_packing(&self.inner, &path))
        })
    }
    #[getter]
    fn centers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Packing.centers", || Ok(vec3s(py, &self.inner.centers)))
    }
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        entry("Packing.radii", || {
            Ok(PyArray1::from_slice(py, &self.inner.radii))
        })
    }
    #[getter]
    fn cell<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        entry("Packing.cell", || {
            Ok(PyArray1::from_slice(py, &self.inner.cell))
        })
    }
    fn solid_volume(&self) -> PyResult<f64> {
        entry("Packing.solid_volume", || Ok(self.inner.solid_volume()))
    }
    fn __len__(&self) -> PyResult<usize> {
        entry("Packing.__len__", || Ok(self.inner.len()))
    }
}

fn progress_dict<'py>(py: Python<'py>, p: &Progress<'_>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("stage", p.stage)?;
    d.set_item("step", p.step)?;
    d.set_item("mean_stress_Pa", p.mean_stress)?;
    d.set_item("void_ratio", p.void_ratio)?;
    d.set_item("unbalanced_force", p.unbalanced)?;
    d.set_item("friction_deg", p.friction_deg)?;
    if p.fraction >= 0.0 {
        d.set_item("fraction", p.fraction)?;
    }
    Ok(d)
}

/// Calls the Python callback (if any) with a progress dict and checks for Ctrl-C; the
/// first Python error stops the experiment and is raised afterwards.
pub(crate) struct PyCallback<'py> {
    pub py: Python<'py>,
    pub cb: Option<Bound<'py, PyAny>>,
    pub err: Option<PyErr>,
}

impl<'py> PyCallback<'py> {
    pub fn call(&mut self, p: &Progress<'_>) -> bool {
        if let Err(e) = self.py.check_signals() {
            self.err = Some(e);
            return false;
        }
        let Some(cb) = &self.cb else { return true };
        let res = progress_dict(self.py, p).and_then(|d| cb.call1((d,)));
        match res {
            // Only an explicit False stops; None (no return value) goes on.
            Ok(v) => !v.is_instance_of::<pyo3::types::PyBool>() || v.is_truthy().unwrap_or(true),
            Err(e) => {
                self.err = Some(e);
                false
            }
        }
    }
}

/// A DEM simulation in a deformable periodic cell.
#[pyclass(name = "Simulation", module = "pendular._core")]
pub struct PySimulation {
    pub inner: Simulation,
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (packing, material, *, damping=0.2, dt_safety=0.3, dt=None, density_scaling=1.0, skin=None, search_gap=0.0, search_fraction=0.0, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        packing: &PyPacking,
        material: &PyMaterial,
        damping: f64,
        dt_safety: f64,
        dt: Option<f64>,
        density_scaling: f64,
        skin: Option<f64>,
        search_gap: f64,
        search_fraction: f64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        entry("Simulation()", || {
            let opts = SimOptions {
                damping,
                dt_safety,
                dt,
                density_scaling,
                skin,
                search_gap,
                search_fraction,
                threads,
            };
            let (pk, m) = (packing.inner.clone(), material.inner);
            let sim = py
                .detach(move || catch(|| Simulation::new(&pk, m, opts)))
                .map_err(failed("Simulation"))?;
            Ok(Self { inner: sim })
        })
    }

    fn run(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        entry("Simulation.run", || {
            let sim = &mut self.inner;
            py.detach(move || catch(|| sim.run(steps)))
                .map_err(failed("Simulation.run"))
        })
    }

    #[pyo3(signature = (stress, void_ratio=None, compaction_friction_deg=None, unbalanced_tol=0.01, stress_tol=0.005, friction_factor=0.9, void_ratio_tol=0.002, inertial_number=0.01, check_every=200, max_steps=3_000_000, callback=None))]
    #[allow(clippy::too_many_arguments)]
    fn compress_isotropic<'py>(
        &mut self,
        py: Python<'py>,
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
        callback: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        entry("Simulation.compress_isotropic", || {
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
            let mut pc = PyCallback {
                py,
                cb: callback,
                err: None,
            };
            let mut f = |p: &Progress<'_>| pc.call(p);
            let inner = &mut self.inner;
            let rep = guard("Simulation.compress_isotropic", || {
                inner.compress_isotropic(&opts, Some(&mut f))
            })?;
            if let Some(e) = pc.err {
                return Err(e);
            }
            crate::isotropic::report_dict(py, &rep, &self.inner)
        })
    }

    #[pyo3(signature = (axial_strain=0.45, lateral_stress=10e3, strain_rate=None, inertial_number=1e-3, record_every=None, callback=None))]
    #[allow(clippy::too_many_arguments)]
    fn triaxial<'py>(
        &mut self,
        py: Python<'py>,
        axial_strain: f64,
        lateral_stress: f64,
        strain_rate: Option<f64>,
        inertial_number: f64,
        record_every: Option<u64>,
        callback: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        entry("Simulation.triaxial", || {
            let opts = TriaxialOptions {
                axial_strain,
                lateral_stress,
                strain_rate,
                inertial_number,
                record_every,
            };
            let mut pc = PyCallback {
                py,
                cb: callback,
                err: None,
            };
            let mut f = |p: &Progress<'_>| pc.call(p);
            let inner = &mut self.inner;
            let ts = guard("Simulation.triaxial", || {
                inner.triaxial(&opts, Some(&mut f))
            })?;
            if let Some(e) = pc.err {
                return Err(e);
            }
            let d = PyDict::new(py);
            d.set_item("step", Array1::from(ts.step.clone()).into_pyarray(py))?;
            d.set_item("time_s", PyArray1::from_slice(py, &ts.time))?;
            d.set_item("axial_strain", PyArray1::from_slice(py, &ts.axial_strain))?;
            d.set_item(
                "volumetric_strain",
                PyArray1::from_slice(py, &ts.volumetric_strain),
            )?;
            d.set_item("stress_Pa", mat3s(py, &ts.stress))?;
            d.set_item("contact_stress_Pa", mat3s(py, &ts.contact_stress))?;
            d.set_item("void_ratio", PyArray1::from_slice(py, &ts.void_ratio))?;
            d.set_item("coordination", PyArray1::from_slice(py, &ts.coordination))?;
            d.set_item("fabric", mat3s(py, &ts.fabric))?;
            d.set_item("unbalanced_force", PyArray1::from_slice(py, &ts.unbalanced))?;
            d.set_item("cell_m", vec3s(py, &ts.cell))?;
            d.set_item("strain_rate_per_s", ts.strain_rate)?;
            d.set_item("interrupted", ts.interrupted)?;
            d.set_item("density_scaling", self.inner.options().density_scaling)?;
            Ok(d)
        })
    }

    /// Set the control of one axis: exactly one of `stress` [Pa] or `strain_rate` [1/s].
    #[pyo3(signature = (axis, *, stress=None, strain_rate=None))]
    fn set_axis_control(
        &mut self,
        axis: usize,
        stress: Option<f64>,
        strain_rate: Option<f64>,
    ) -> PyResult<()> {
        entry("Simulation.set_axis_control", || {
            let c =
                match (stress, strain_rate) {
                    (Some(s), None) => AxisControl::Stress(s),
                    (None, Some(r)) => AxisControl::StrainRate(r),
                    _ => return Err(PyValueError::new_err(
                        "set_axis_control: give exactly one of stress (Pa) or strain_rate (1/s)",
                    )),
                };
            self.inner.set_axis_control(axis, c).map_err(invalid)
        })
    }
    fn axis_controls(&self) -> PyResult<Vec<(String, f64)>> {
        entry("Simulation.axis_controls", || {
            Ok(self
                .inner
                .controller()
                .axes
                .iter()
                .map(|a| match a {
                    AxisControl::Stress(s) => ("stress".to_string(), *s),
                    AxisControl::StrainRate(r) => ("strain_rate".to_string(), *r),
                })
                .collect())
        })
    }
    fn set_max_strain_rate(&mut self, rate: f64) -> PyResult<()> {
        entry("Simulation.set_max_strain_rate", || {
            self.inner.set_max_strain_rate(rate).map_err(invalid)
        })
    }
    #[getter]
    fn stability_limits(&self) -> PyResult<PyStabilityLimits> {
        entry("Simulation.stability_limits", || {
            Ok(self.inner.stability_limits().into())
        })
    }
    #[setter]
    fn set_stability_limits(&mut self, l: PyRef<'_, PyStabilityLimits>) -> PyResult<()> {
        entry("Simulation.set_stability_limits", || {
            self.inner
                .set_stability_limits(StabilityLimits {
                    max_step_displacement: l.max_step_displacement,
                    max_overlap: l.max_overlap,
                    max_kinetic_growth: l.max_kinetic_growth,
                    check_every: l.check_every,
                })
                .map_err(invalid)
        })
    }
    #[getter]
    fn max_strain_rate(&self) -> PyResult<f64> {
        entry("Simulation.max_strain_rate", || {
            Ok(self.inner.controller().max_strain_rate)
        })
    }
    #[getter]
    fn strain_rate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        entry("Simulation.strain_rate", || {
            Ok(PyArray1::from_slice(py, &self.inner.controller().rates))
        })
    }
    #[getter]
    fn friction_deg(&self) -> PyResult<f64> {
        entry("Simulation.friction_deg", || Ok(self.inner.friction_deg()))
    }
    #[setter]
    fn set_friction_deg(&mut self, v: f64) -> PyResult<()> {
        entry("Simulation.set_friction_deg", || {
            self.inner.set_friction(v).map_err(invalid)
        })
    }
    #[getter]
    fn damping(&self) -> PyResult<f64> {
        entry("Simulation.damping", || Ok(self.inner.options().damping))
    }
    #[setter]
    fn set_damping(&mut self, v: f64) -> PyResult<()> {
        entry("Simulation.set_damping", || {
            self.inner.set_damping(v).map_err(invalid)
        })
    }
    #[getter]
    fn density_scaling(&self) -> PyResult<f64> {
        entry("Simulation.density_scaling", || {
            Ok(self.inner.options().density_scaling)
        })
    }
    #[getter]
    fn threads(&self) -> PyResult<Option<usize>> {
        entry("Simulation.threads", || Ok(self.inner.options().threads))
    }
    #[setter]
    fn set_threads(&mut self, t: Option<usize>) -> PyResult<()> {
        entry("Simulation.set_threads", || {
            self.inner.set_threads(t).map_err(invalid)
        })
    }
    #[getter]
    fn material(&self) -> PyResult<PyMaterial> {
        entry("Simulation.material", || {
            Ok(PyMaterial {
                inner: self.inner.material(),
            })
        })
    }

    #[pyo3(signature = (part="total"))]
    fn stress<'py>(&self, py: Python<'py>, part: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Simulation.stress", || {
            let s = if part == "total" {
                self.inner.stress()
            } else {
                self.inner.stress_part(part).map_err(invalid)?
            };
            Ok(mat3(py, &s))
        })
    }
    fn part_names(&self) -> PyResult<Vec<&'static str>> {
        entry("Simulation.part_names", || Ok(self.inner.part_names()))
    }
    fn void_ratio(&self) -> PyResult<f64> {
        entry("Simulation.void_ratio", || Ok(self.inner.void_ratio()))
    }
    fn coordination(&self) -> PyResult<f64> {
        entry("Simulation.coordination", || Ok(self.inner.coordination()))
    }
    fn contact_count(&self) -> PyResult<usize> {
        entry("Simulation.contact_count", || {
            Ok(self.inner.contact_count())
        })
    }
    fn fabric<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Simulation.fabric", || Ok(mat3(py, &self.inner.fabric())))
    }
    fn unbalanced_force(&self) -> PyResult<f64> {
        entry("Simulation.unbalanced_force", || {
            Ok(self.inner.unbalanced_force())
        })
    }
    fn kinetic_energy(&self) -> PyResult<f64> {
        entry("Simulation.kinetic_energy", || {
            Ok(self.inner.kinetic_energy())
        })
    }
    fn packing(&self) -> PyResult<PyPacking> {
        entry("Simulation.packing", || {
            Ok(PyPacking {
                inner: self.inner.packing(),
            })
        })
    }
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Simulation.positions", || {
            Ok(vec3s(py, &self.inner.positions()))
        })
    }
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Simulation.velocities", || {
            Ok(vec3s(py, &self.inner.velocities()))
        })
    }
    fn angular_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Simulation.angular_velocities", || {
            Ok(vec3s(py, &self.inner.angular_velocities()))
        })
    }
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        entry("Simulation.forces", || Ok(vec3s(py, &self.inner.forces())))
    }
    fn radii<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        entry("Simulation.radii", || {
            Ok(PyArray1::from_vec(py, self.inner.radii()))
        })
    }
    fn set_velocities(&mut self, v: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        entry("Simulation.set_velocities", || {
            let v = read_vec3s("velocities", &v)?;
            self.inner.set_velocities(&v).map_err(invalid)
        })
    }
    #[pyo3(signature = (part="contact", active_only=true))]
    fn interactions<'py>(
        &self,
        py: Python<'py>,
        part: &str,
        active_only: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        entry("Simulation.interactions", || {
            let recs = self
                .inner
                .interactions(part, active_only)
                .map_err(invalid)?;
            let n = recs.len();
            let d = PyDict::new(py);
            d.set_item(
                "i",
                Array1::from_iter(recs.iter().map(|r| r.i as i64)).into_pyarray(py),
            )?;
            d.set_item(
                "j",
                Array1::from_iter(recs.iter().map(|r| r.j as i64)).into_pyarray(py),
            )?;
            let sh: Vec<i64> = recs
                .iter()
                .flat_map(|r| r.shift.map(|s| s as i64))
                .collect();
            d.set_item(
                "shift",
                Array2::from_shape_vec((n, 3), sh)
                    .expect("n x 3")
                    .into_pyarray(py),
            )?;
            d.set_item(
                "branch_m",
                vec3s(py, &recs.iter().map(|r| r.branch).collect::<Vec<_>>()),
            )?;
            d.set_item(
                "gap_m",
                Array1::from_iter(recs.iter().map(|r| r.gap)).into_pyarray(py),
            )?;
            let forces: Vec<Vec3> = recs.iter().map(|r| r.force.force).collect();
            let normals: Vec<Vec3> = recs
                .iter()
                .map(|r| {
                    let l = (r.branch[0] * r.branch[0]
                        + r.branch[1] * r.branch[1]
                        + r.branch[2] * r.branch[2])
                        .sqrt();
                    [r.branch[0] / l, r.branch[1] / l, r.branch[2] / l]
                })
                .collect();
            let fn_: Vec<f64> = forces
                .iter()
                .zip(&normals)
                .map(|(f, n)| f[0] * n[0] + f[1] * n[1] + f[2] * n[2])
                .collect();
            let ft: Vec<Vec3> = forces
                .iter()
                .zip(&normals)
                .zip(&fn_)
                .map(|((f, n), s)| [f[0] - s * n[0], f[1] - s * n[1], f[2] - s * n[2]])
                .collect();
            d.set_item("force_N", vec3s(py, &forces))?;
            d.set_item("normal_force_N", PyArray1::from_vec(py, fn_))?;
            d.set_item("tangential_force_N", vec3s(py, &ft))?;
            d.set_item(
                "active",
                Array1::from_iter(recs.iter().map(|r| r.force.active)).into_pyarray(py),
            )?;
            Ok(d)
        })
    }
    #[getter]
    fn step_count(&self) -> PyResult<u64> {
        entry("Simulation.step_count", || Ok(self.inner.step_count()))
    }
    #[getter]
    fn time(&self) -> PyResult<f64> {
        entry("Simulation.time", || Ok(self.inner.time()))
    }
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        entry("Simulation.dt", || Ok(self.inner.dt()))
    }
    #[getter]
    fn cell<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        entry("Simulation.cell", || {
            Ok(PyArray1::from_slice(py, &self.inner.cell()))
        })
    }
    #[getter]
    fn n_particles(&self) -> PyResult<usize> {
        entry("Simulation.n_particles", || Ok(self.inner.len()))
    }
    #[getter]
    fn neighbor_builds(&self) -> PyResult<u64> {
        entry("Simulation.neighbor_builds", || {
            Ok(self.inner.neighbor_builds())
        })
    }
    #[getter]
    fn pair_count(&self) -> PyResult<usize> {
        entry("Simulation.pair_count", || Ok(self.inner.pair_count()))
    }
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        entry("Simulation.save", || {
            let sim = &self.inner;
            py.detach(move || catch(|| sim.save(&path)))
                .map_err(failed("Simulation.save"))
        })
    }
    #[staticmethod]
    #[pyo3(signature = (path, threads=None))]
    fn load(py: Python<'_>, path: PathBuf, threads: Option<usize>) -> PyResult<Self> {
        entry("Simulation.load", || {
            let sim = py
                .detach(move || catch(|| io::load_state(&path, &registered_parts, threads)))
                .map_err(failed("Simulation.load"))?;
            Ok(Self { inner: sim })
        })
    }
    fn copy(&self) -> PyResult<Self> {
        entry("Simulation.copy", || {
            Ok(Self {
                inner: self.inner.clone(),
            })
        })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStabilityLimits>()?;
    m.add_class::<PyMaterial>()?;
    m.add_class::<PyPacking>()?;
    m.add_class::<PySimulation>()?;
    Ok(())
}
