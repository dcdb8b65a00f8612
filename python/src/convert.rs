//! The engine's typed values as Python values: reports as dicts of plain
//! values and NumPy arrays, errors as `mech.MechError` carrying the
//! rendered message (file:line:column, the source underlined) and the
//! fields `code`, `file`, `line`, `column`, `hints`.

use mech::engine::{EomReport, EquilibriaReport, LinearizeReport, ModesReport};
use mech::syntax::render::render;
use mech::syntax::source::Sources;
use mech::{Diagnostics, Engine, Error};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::MechError;

/// `error` as a `MechError`, located against the engine's sources when it
/// has them.
pub fn error(engine: Option<&Engine>, error: &Error) -> PyErr {
    let diagnostics = error.to_diagnostics(None);
    match engine {
        Some(engine) => located(engine.sources(), &diagnostics),
        None => raise(error.to_string(), None, &diagnostics),
    }
}

/// Diagnostics as a `MechError`: the message rendered against `sources`,
/// the place of the first located one.
pub fn located(sources: &Sources, diagnostics: &Diagnostics) -> PyErr {
    let place = diagnostics.0.iter().find_map(|d| d.span).map(|span| {
        let (line, column) = sources.line_col(span.source, span.start as usize);
        (sources.get(span.source).name.clone(), line, column)
    });
    raise(render(sources, diagnostics, false), place, diagnostics)
}

/// The `MechError` with its fields.
fn raise(message: String, place: Option<(String, usize, usize)>, diagnostics: &Diagnostics) -> PyErr {
    let hints: Vec<String> = diagnostics.0.iter().flat_map(|d| d.hints.iter().cloned()).collect();
    let code = diagnostics.0.iter().find_map(|d| d.code).map_or("invalid-model", |c| c.0).to_string();
    Python::attach(|py| {
        let err = MechError::new_err(message.trim_end().to_string());
        let value = err.value(py);
        let (file, line, column) = match place {
            Some((file, line, column)) => (Some(file), Some(line), Some(column)),
            None => (None, None, None),
        };
        // Setting attributes on a fresh exception cannot fail short of
        // memory exhaustion; the error is still raised without them then.
        let _ = value.setattr("code", code);
        let _ = value.setattr("file", file);
        let _ = value.setattr("line", line);
        let _ = value.setattr("column", column);
        let _ = value.setattr("hints", hints);
        err
    })
}

/// A row-major `rows × cols` matrix as a 2-D array (the vector moved in, not copied).
pub fn matrix<'py>(py: Python<'py>, data: Vec<f64>, rows: usize, cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    data.into_pyarray(py).reshape([rows, cols])
}

/// The `eom` report.
pub fn eom<'py>(py: Python<'py>, report: &EomReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("coordinates", &report.coordinates)?;
    d.set_item("parameters", report.parameters.iter().cloned().collect::<std::collections::BTreeMap<_, _>>())?;
    let rows = PyList::empty(py);
    for row in &report.rows {
        let r = PyDict::new(py);
        r.set_item("coordinate", &row.coord)?;
        r.set_item("lhs", &row.lhs)?;
        r.set_item("rhs", &row.rhs)?;
        r.set_item("latex", &row.latex)?;
        r.set_item("sympy", &row.sympy)?;
        r.set_item("solved", &row.solved)?;
        rows.append(r)?;
    }
    d.set_item("equations", rows)?;
    d.set_item("mass_matrix", &report.mass_matrix)?;
    d.set_item("forcing", &report.forcing)?;
    d.set_item("cyclic", &report.cyclic)?;
    d.set_item("autonomous", report.autonomous)?;
    Ok(d)
}

/// One equilibrium: configuration, stability, eigenvalues (complex) and frequencies.
fn equilibrium<'py>(py: Python<'py>, point: &mech::analysis::Equilibrium) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q", point.q.clone().into_pyarray(py))?;
    d.set_item("stability", format!("{:?}", point.stability).to_lowercase())?;
    let eigenvalues: Vec<numpy::Complex64> =
        point.eigenvalues.iter().map(|&(re, im)| numpy::Complex64::new(re, im)).collect();
    d.set_item("eigenvalues", eigenvalues.into_pyarray(py))?;
    d.set_item("frequencies", point.frequencies.clone().into_pyarray(py))?;
    Ok(d)
}

/// The `equilibria` report.
pub fn equilibria<'py>(py: Python<'py>, report: &EquilibriaReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("coordinates", &report.coordinates)?;
    d.set_item("cyclic", &report.cyclic)?;
    d.set_item("momenta", &report.momenta)?;
    let points = PyList::empty(py);
    for row in &report.points {
        let p = equilibrium(py, &row.point)?;
        p.set_item("velocities", row.velocities.clone().into_pyarray(py))?;
        p.set_item("multipliers", row.multipliers.clone().into_pyarray(py))?;
        points.append(p)?;
    }
    d.set_item("points", points)?;
    let families = PyList::empty(py);
    for row in &report.families {
        let f = equilibrium(py, &row.branch.representative)?;
        f.set_item("free_coordinates", &row.branch.free_coords)?;
        f.set_item("velocities", row.velocities.clone().into_pyarray(py))?;
        f.set_item("multipliers", row.multipliers.clone().into_pyarray(py))?;
        families.append(f)?;
    }
    d.set_item("families", families)?;
    d.set_item("singular", &report.singular)?;
    Ok(d)
}

/// The `modes` report: ω, frequency, period and damping per mode, the
/// shapes as the columns of an n × k matrix.
pub fn modes<'py>(py: Python<'py>, report: &ModesReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let modes = &report.modes;
    let n = report.coordinates.len();
    let k = modes.modes.len();
    d.set_item("number", report.number)?;
    d.set_item("coordinates", &report.coordinates)?;
    d.set_item("equilibrium", modes.equilibrium.clone().into_pyarray(py))?;
    d.set_item("omega", modes.modes.iter().map(|m| m.omega).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("frequency", modes.modes.iter().map(|m| m.frequency).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item(
        "period",
        modes.modes.iter().map(|m| m.period.unwrap_or(f64::INFINITY)).collect::<Vec<_>>().into_pyarray(py),
    )?;
    d.set_item("damping_rate", modes.modes.iter().map(|m| m.damping_rate).collect::<Vec<_>>().into_pyarray(py))?;
    let mut shapes = vec![0.0; n * k];
    let mut normalized = vec![0.0; n * k];
    for (j, mode) in modes.modes.iter().enumerate() {
        for a in 0..n.min(mode.shape.len()) {
            shapes[a * k + j] = mode.shape[a];
            normalized[a * k + j] = mode.mass_normalized[a];
        }
    }
    d.set_item("shapes", matrix(py, shapes, n, k)?)?;
    d.set_item("mass_normalized", matrix(py, normalized, n, k)?)?;
    d.set_item("exponents", modes.real_modes.iter().map(|m| m.exponent).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(d)
}

/// Rows of equal length as a 2-D array (`0 × 0` when there are none).
fn rows<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let width = rows.first().map_or(0, Vec::len);
    matrix(py, rows.concat(), rows.len(), width)
}

/// The `linearize` report: M, K, C, G, A (and B with inputs) as 2-D arrays.
pub fn linearize<'py>(py: Python<'py>, report: &LinearizeReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("coordinates", &report.coordinates)?;
    d.set_item("q", report.q.clone().into_pyarray(py))?;
    d.set_item("v", report.v.clone().into_pyarray(py))?;
    d.set_item("mass", rows(py, &report.mass)?)?;
    d.set_item("stiffness", rows(py, &report.stiffness)?)?;
    d.set_item("damping", rows(py, &report.damping)?)?;
    d.set_item("gyroscopic", rows(py, &report.gyroscopic)?)?;
    d.set_item("first_order", rows(py, &report.first_order)?)?;
    let eigenvalues: Vec<numpy::Complex64> =
        report.eigenvalues.iter().map(|&(re, im)| numpy::Complex64::new(re, im)).collect();
    d.set_item("eigenvalues", eigenvalues.into_pyarray(py))?;
    d.set_item("stability", format!("{:?}", report.stability).to_lowercase())?;
    d.set_item("natural", report.natural)?;
    d.set_item("omega_squared", report.omega_squared.clone().into_pyarray(py))?;
    d.set_item("inputs", &report.inputs)?;
    d.set_item("input_matrix", rows(py, &report.input_matrix)?)?;
    d.set_item("directions", report.directions.as_ref().map(|z| rows(py, z)).transpose()?)?;
    Ok(d)
}
