//! Bindings of the general periodic cell: the six-component control, the cell matrix, the
//! flips (their methods are in `engine.rs`, which calls these). Conversions only; the
//! physics is in `pendular-core`.
use crate::errors::invalid;
use pendular_core::control::cell::CellControl;
use pendular_core::control::{AxisControl, COMPONENT_NAMES};
use pendular_core::geometry::Mat3;
use pendular_core::simulation::Simulation;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::HashMap;

fn component_index(name: &str, what: &str) -> PyResult<usize> {
    // "yx" names the same symmetric component as "xy", and so on.
    let alias = match name {
        "zy" => "yz",
        "xz" => "zx",
        "yx" => "xy",
        n => n,
    };
    COMPONENT_NAMES
        .iter()
        .position(|c| *c == alias)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "{what}: component '{name}' is not one of xx, yy, zz, yz, zx, xy"
            ))
        })
}

/// The control from the keyword dictionaries of `Simulation.set_cell_control`: each
/// component in at most one of `stress` [Pa] and `strain_rate` [1/s] (absent: strain rate
/// 0); `spin` by its components `yz`, `zx`, `xy` [1/s].
pub fn control(
    stress: Option<HashMap<String, f64>>,
    strain_rate: Option<HashMap<String, f64>>,
    spin: Option<HashMap<String, f64>>,
    max_strain_rate: Option<f64>,
) -> PyResult<CellControl> {
    let mut c = CellControl {
        max_strain_rate,
        ..Default::default()
    };
    let mut given: [Option<&'static str>; 6] = [None; 6];
    for (what, map) in [("stress", &stress), ("strain_rate", &strain_rate)] {
        let Some(map) = map else { continue };
        let mut keys: Vec<&String> = map.keys().collect();
        keys.sort();
        for k in keys {
            let i = component_index(k, what)?;
            if let Some(prev) = given[i] {
                return Err(PyValueError::new_err(format!(
                    "set_cell_control: component {} is given both in {prev} and in {what}; give each component one control",
                    COMPONENT_NAMES[i]
                )));
            }
            given[i] = Some(what);
            let v = map[k];
            c.components[i] = if what == "stress" {
                AxisControl::Stress(v)
            } else {
                AxisControl::StrainRate(v)
            };
        }
    }
    if let Some(map) = spin {
        for (k, v) in map {
            let i = component_index(&k, "spin")?;
            if i < 3 {
                return Err(PyValueError::new_err(format!(
                    "spin: component '{k}' has no spin; give yz, zx or xy (the antisymmetric part W_ab) [1/s]"
                )));
            }
            // "yx" is W_yx = -W_xy.
            let sign = if COMPONENT_NAMES[i] == k { 1.0 } else { -1.0 };
            c.spin[i - 3] = sign * v;
        }
    }
    c.check().map_err(invalid)?;
    Ok(c)
}

/// `(components, spin, max_strain_rate)` of the current control: per component
/// `(name, "stress" | "strain_rate", value)`.
pub type ControlTuple = (Vec<(String, String, f64)>, [f64; 3], f64);

/// The current control as plain values.
pub fn control_tuple(sim: &Simulation) -> ControlTuple {
    let c = sim.cell_control();
    let comps = c
        .components
        .iter()
        .enumerate()
        .map(|(i, a)| match a {
            AxisControl::Stress(s) => (COMPONENT_NAMES[i].to_string(), "stress".to_string(), *s),
            AxisControl::StrainRate(r) => (
                COMPONENT_NAMES[i].to_string(),
                "strain_rate".to_string(),
                *r,
            ),
        })
        .collect();
    (comps, c.spin, c.max_strain_rate.unwrap_or(f64::NAN))
}

/// A 3x3 matrix from a nested sequence.
pub fn read_mat3(name: &str, m: Vec<Vec<f64>>) -> PyResult<Mat3> {
    if m.len() != 3 || m.iter().any(|r| r.len() != 3) {
        return Err(PyValueError::new_err(format!(
            "{name}: needs a 3x3 matrix [m] (columns = cell edge vectors)"
        )));
    }
    Ok(std::array::from_fn(|a| std::array::from_fn(|b| m[a][b])))
}
