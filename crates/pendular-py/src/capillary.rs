//! Bindings of the capillary bridge solver and table: conversions only, no physics.
//! Arrays arrive flattened and already broadcast by `pendular.capillary`.
use crate::errors::{entry, invalid};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pendular_core::capillary::laplace_young::{Branch, Bridge, LaplaceYoung};
use pendular_core::capillary::table::{BridgeTable as CoreTable, TableSpec, QUANTITY_NAMES};
use pendular_core::io::table_cache;
use pendular_core::InvalidInput;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// Names of the per-bridge outputs, in the order `bridges_to_dict` fills them.
const FIELDS: [&str; 14] = [
    "delta1",
    "delta2",
    "volume",
    "area",
    "neck_radius",
    "force",
    "force2",
    "wetted_area1",
    "wetted_area2",
    "contact_line1",
    "contact_line2",
    "nn11",
    "nn33",
    "exists",
];

fn fields(b: &Bridge) -> [f64; 13] {
    [
        b.delta1,
        b.delta2,
        b.volume,
        b.area,
        b.neck_radius,
        b.force,
        b.force2,
        b.wetted_area1,
        b.wetted_area2,
        b.contact_line1,
        b.contact_line2,
        b.nn11,
        b.nn33,
    ]
}

fn bridges_to_dict<'py>(py: Python<'py>, bridges: &[Bridge]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = bridges.len();
    let mut cols: Vec<Vec<f64>> = (0..13).map(|_| Vec::with_capacity(n)).collect();
    for b in bridges {
        for (c, v) in cols.iter_mut().zip(fields(b)) {
            c.push(v);
        }
    }
    for (name, c) in FIELDS.iter().zip(cols) {
        d.set_item(*name, c.into_pyarray(py))?;
    }
    let exists: Vec<bool> = bridges.iter().map(|b| b.exists).collect();
    d.set_item("exists", exists.into_pyarray(py))?;
    Ok(d)
}

fn slices<'a>(arrays: &'a [&'a PyReadonlyArray1<'a, f64>]) -> PyResult<Vec<&'a [f64]>> {
    let s: Vec<&[f64]> = arrays
        .iter()
        .map(|a| a.as_slice())
        .collect::<Result<_, _>>()?;
    if s.windows(2).any(|w| w[0].len() != w[1].len()) {
        return Err(PyValueError::new_err(
            "internal: inputs must be broadcast to one length",
        ));
    }
    Ok(s)
}

/// Run `f` on every element in parallel, keeping the first error (by index).
fn par_map<T: Send>(
    py: Python<'_>,
    n: usize,
    f: impl Fn(usize) -> Result<T, InvalidInput> + Sync,
) -> PyResult<Vec<T>> {
    py.detach(|| {
        (0..n)
            .into_par_iter()
            .map(&f)
            .collect::<Result<Vec<T>, InvalidInput>>()
    })
    .map_err(invalid)
}

/// Exact solve of broadcast 1-D arrays (SI units, angles in rad). Returns a dict of arrays.
#[pyfunction]
#[pyo3(signature = (r1, r2, distance, contact_angle, suction, surface_tension, stable=true, tol=None))]
#[allow(clippy::too_many_arguments)]
fn solve_exact<'py>(
    py: Python<'py>,
    r1: PyReadonlyArray1<'py, f64>,
    r2: PyReadonlyArray1<'py, f64>,
    distance: PyReadonlyArray1<'py, f64>,
    contact_angle: PyReadonlyArray1<'py, f64>,
    suction: PyReadonlyArray1<'py, f64>,
    surface_tension: PyReadonlyArray1<'py, f64>,
    stable: bool,
    tol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("solve_exact", || {
        let ly = match tol {
            Some(t) => LaplaceYoung::with_tolerance(t).map_err(invalid)?,
            None => LaplaceYoung::default(),
        };
        let arrs = [
            &r1,
            &r2,
            &distance,
            &contact_angle,
            &suction,
            &surface_tension,
        ];
        let s = slices(&arrs)?;
        let branch = if stable {
            Branch::Stable
        } else {
            Branch::Unstable
        };
        let out = par_map(py, s[0].len(), |i| {
            ly.solve_branch(s[0][i], s[1][i], s[2][i], s[3][i], s[4][i], s[5][i], branch)
        })?;
        bridges_to_dict(py, &out)
    })
}

/// Rupture distance [m] of broadcast 1-D arrays; NaN where no rupture maximum exists
/// (possible only for strongly negative suction).
#[pyfunction]
fn rupture_distance_exact<'py>(
    py: Python<'py>,
    r1: PyReadonlyArray1<'py, f64>,
    r2: PyReadonlyArray1<'py, f64>,
    contact_angle: PyReadonlyArray1<'py, f64>,
    suction: PyReadonlyArray1<'py, f64>,
    surface_tension: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    entry("rupture_distance_exact", || {
        let ly = LaplaceYoung::default();
        let arrs = [&r1, &r2, &contact_angle, &suction, &surface_tension];
        let s = slices(&arrs)?;
        let out = par_map(py, s[0].len(), |i| {
            ly.rupture_distance(s[0][i], s[1][i], s[2][i], s[3][i], s[4][i])
                .map(|d| d.unwrap_or(f64::NAN))
        })?;
        Ok(out.into_pyarray(py))
    })
}

/// Meridian profile of one stable bridge: `(z, y)` arrays [m], empty if none exists.
#[pyfunction]
fn profile_exact<'py>(
    py: Python<'py>,
    r1: f64,
    r2: f64,
    distance: f64,
    contact_angle: f64,
    suction: f64,
    surface_tension: f64,
) -> PyResult<(
    Bound<'py, numpy::PyArray1<f64>>,
    Bound<'py, numpy::PyArray1<f64>>,
)> {
    entry("profile_exact", || {
        let pts = LaplaceYoung::default()
            .profile(r1, r2, distance, contact_angle, suction, surface_tension)
            .map_err(invalid)?;
        let z: Vec<f64> = pts.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = pts.iter().map(|p| p[1]).collect();
        Ok((z.into_pyarray(py), y.into_pyarray(py)))
    })
}

/// A bridge table for one contact angle (see `pendular.capillary.BridgeTable`).
#[pyclass(name = "BridgeTable", module = "pendular._core", frozen)]
struct PyBridgeTable {
    table: CoreTable,
    from_cache: bool,
}

#[pymethods]
impl PyBridgeTable {
    #[new]
    #[pyo3(signature = (contact_angle, ratio, suction_star, cache_dir=None, use_cache=true))]
    fn new(
        py: Python<'_>,
        contact_angle: f64,
        ratio: (f64, f64),
        suction_star: (f64, f64),
        cache_dir: Option<std::path::PathBuf>,
        use_cache: bool,
    ) -> PyResult<Self> {
        entry("BridgeTable()", || {
            let spec = TableSpec::new(contact_angle, ratio, suction_star);
            let (table, from_cache) = py
                .detach(|| {
                    if use_cache {
                        table_cache::load_or_build(spec, cache_dir.as_deref())
                    } else {
                        CoreTable::build(spec).map(|t| (t, false))
                    }
                })
                .map_err(invalid)?;
            Ok(Self { table, from_cache })
        })
    }

    /// Contact angle [rad].
    #[getter]
    fn contact_angle(&self) -> PyResult<f64> {
        entry("BridgeTable.contact_angle", || Ok(self.table.spec.theta))
    }
    /// Radius ratio range R2/R1.
    #[getter]
    fn ratio(&self) -> PyResult<(f64, f64)> {
        entry("BridgeTable.ratio", || Ok(self.table.spec.ratio))
    }
    /// Dimensionless suction range uc R1 / gamma.
    #[getter]
    fn suction_star(&self) -> PyResult<(f64, f64)> {
        entry("BridgeTable.suction_star", || {
            Ok(self.table.spec.suction_star)
        })
    }
    /// Grid nodes (ratio, ln suction, t).
    #[getter]
    fn nodes(&self) -> PyResult<(usize, usize, usize)> {
        entry("BridgeTable.nodes", || Ok(self.table.spec.nodes))
    }
    /// Seconds the build took (0.0 when loaded from the cache).
    #[getter]
    fn build_seconds(&self) -> PyResult<f64> {
        entry("BridgeTable.build_seconds", || Ok(self.table.build_seconds))
    }
    /// Whether the table was read from the disk cache.
    #[getter]
    fn from_cache(&self) -> PyResult<bool> {
        entry("BridgeTable.from_cache", || Ok(self.from_cache))
    }
    /// Measured max relative error per quantity (dict), plus `rupture_distance`, `points`.
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        entry("BridgeTable.errors", || {
            let d = PyDict::new(py);
            let e = &self.table.max_relative_error;
            for (n, v) in QUANTITY_NAMES.iter().zip(e.max) {
                d.set_item(*n, v)?;
            }
            d.set_item("rupture_distance", e.rupture_distance)?;
            d.set_item("points", e.points)?;
            Ok(d)
        })
    }
    /// Largest measured relative error of force and volume.
    #[getter]
    fn max_relative_error(&self) -> PyResult<f64> {
        entry("BridgeTable.max_relative_error", || {
            let e = &self.table.max_relative_error;
            Ok(e.force().max(e.volume()))
        })
    }

    /// Table solve of broadcast 1-D arrays; exact fallback outside the domain.
    fn solve<'py>(
        &self,
        py: Python<'py>,
        r1: PyReadonlyArray1<'py, f64>,
        r2: PyReadonlyArray1<'py, f64>,
        distance: PyReadonlyArray1<'py, f64>,
        suction: PyReadonlyArray1<'py, f64>,
        surface_tension: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        entry("BridgeTable.solve", || {
            let arrs = [&r1, &r2, &distance, &suction, &surface_tension];
            let s = slices(&arrs)?;
            let t = &self.table;
            let out = par_map(py, s[0].len(), |i| {
                t.solve(s[0][i], s[1][i], s[2][i], s[3][i], s[4][i])
            })?;
            bridges_to_dict(py, &out)
        })
    }

    /// Interpolated rupture distance [m]; NaN outside the ratio/suction range.
    fn rupture_distance<'py>(
        &self,
        py: Python<'py>,
        r1: PyReadonlyArray1<'py, f64>,
        r2: PyReadonlyArray1<'py, f64>,
        suction: PyReadonlyArray1<'py, f64>,
        surface_tension: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        entry("BridgeTable.rupture_distance", || {
            let arrs = [&r1, &r2, &suction, &surface_tension];
            let s = slices(&arrs)?;
            let out: Vec<f64> = (0..s[0].len())
                .map(|i| {
                    self.table
                        .rupture_distance(s[0][i], s[1][i], s[2][i], s[3][i])
                        .unwrap_or(f64::NAN)
                })
                .collect();
            Ok(out.into_pyarray(py))
        })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_exact, m)?)?;
    m.add_function(wrap_pyfunction!(rupture_distance_exact, m)?)?;
    m.add_function(wrap_pyfunction!(profile_exact, m)?)?;
    m.add_class::<PyBridgeTable>()?;
    Ok(())
}
