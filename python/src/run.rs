//! A finished (or stopped) run as NumPy arrays: the sample times and the
//! states, one row per sample, handed to NumPy without a copy; the columns
//! Python asks for by name are views of the state array.

use mech::{Engine, SimReport, StopReason};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert;

/// One run: `t`, the states (q then q', one row per sample), their names,
/// why it stopped and what it cost.
#[pyclass(module = "mech._native", frozen)]
pub struct Run {
    /// Sample times.
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// States, samples × (q, q').
    #[pyo3(get)]
    states: Py<PyArray2<f64>>,
    /// The state's names (`theta1`, …, `theta1'`, …).
    #[pyo3(get)]
    names: Vec<String>,
    /// `"reached"`, or why the run stopped early.
    #[pyo3(get)]
    stop: String,
    /// The time reached.
    #[pyo3(get)]
    t_reached: f64,
    /// Steps, right-hand-side evaluations, the method and the stage times.
    #[pyo3(get)]
    stats: Py<PyDict>,
}

impl Run {
    /// The engine's last run with its report.
    pub fn from_engine(py: Python<'_>, engine: &mut Engine, report: &SimReport) -> PyResult<Run> {
        let samples = engine.samples(0, usize::MAX).map_err(|e| convert::error(Some(engine), &e))?;
        let width = 2 * samples.n;
        let rows = samples.t.len();
        let names: Vec<String> = report.state.iter().map(|(name, _)| name.clone()).collect();
        let stats = PyDict::new(py);
        stats.set_item("method", report.method.name())?;
        stats.set_item("rtol", report.rtol)?;
        stats.set_item("atol", report.atol)?;
        stats.set_item("steps", report.steps)?;
        stats.set_item("rhs_evals", report.rhs_evals)?;
        stats.set_item("compile_s", report.timing.compile)?;
        stats.set_item("integrate_s", report.timing.integrate)?;
        if let Some(energy) = &report.energy {
            stats.set_item("energy_drift", energy.max_rel_drift)?;
        }
        Ok(Run {
            t: samples.t.into_pyarray(py).unbind(),
            states: convert::matrix(py, samples.y, rows, width)?.unbind(),
            names,
            stop: stop_name(&report.stop).to_string(),
            t_reached: report.t,
            stats: stats.unbind(),
        })
    }
}

/// A short name for why a run ended.
fn stop_name(stop: &StopReason) -> &'static str {
    match stop {
        StopReason::Reached => "reached",
        StopReason::Interrupted { .. } => "interrupted",
        StopReason::Event { .. } => "event",
        _ => "failed",
    }
}
