//! `mech._native`: the typed engine ([`mech::Engine`]) bound for Python.
//!
//! This layer only converts: sources and settings in, the engine's typed
//! reports out as plain Python values (dicts, lists, NumPy arrays), errors
//! as `mech.MechError` with their code and place. The Python package
//! (`python/mech/`) wraps these values in dataclasses; nothing here parses
//! the text output.
//!
//! Integration runs with the GIL released; Ctrl-C is seen every few
//! milliseconds (the run stops, keeping what it computed, and
//! `KeyboardInterrupt` is raised with the partial run kept as
//! `Model.last_run`).

mod convert;
mod run;
mod script;

use std::time::{Duration, Instant};

use mech::{Engine, FileLoader, Method, Monitor, RunSettings, SearchSettings, Target};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use run::Run;

create_exception!(_native, MechError, PyException, "An error in a mech model or command, located in its source.");

/// A mech model: the source compiled, ready for analyses and runs.
#[pyclass(module = "mech._native")]
pub struct Model {
    engine: Engine,
    /// The last run, also when it was interrupted.
    last_run: Option<Py<Run>>,
}

#[pymethods]
impl Model {
    /// Compiles `source`; `name` is the file name errors are located in.
    #[new]
    #[pyo3(signature = (source, name = "<model>"))]
    fn new(source: &str, name: &str) -> PyResult<Model> {
        let mut engine = Engine::new();
        let id = engine.add_source(name, source);
        engine.load_source(id, &mut FileLoader).map_err(|e| convert::error(Some(&engine), &e))?;
        Ok(Model { engine, last_run: None })
    }

    /// Reads and compiles a `.mech` file.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Model> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            PyErr::new::<pyo3::exceptions::PyOSError, _>(format!("cannot read `{}`: {e}", path.display()))
        })?;
        Model::new(&text, &path.display().to_string())
    }

    /// The generalized coordinates, in order.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.engine.system().map(|s| s.model.coords.iter().map(|c| c.name.clone()).collect()).unwrap_or_default()
    }

    /// The parameters and their current values.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        if let Some(system) = self.engine.system() {
            for (p, v) in system.model.params.iter().zip(self.engine.parameter_values()) {
                dict.set_item(&p.name, v)?;
            }
        }
        Ok(dict)
    }

    /// The equations of motion M q'' = F, as mech prints them.
    fn eom<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let report = self.engine.eom().map_err(|e| convert::error(Some(&self.engine), &e.into()))?;
        convert::eom(py, &report)
    }

    /// The equilibria (or steady motions) found by the global search.
    fn equilibria<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let report =
            self.engine.equilibria(&SearchSettings::default()).map_err(|e| convert::error(Some(&self.engine), &e))?;
        convert::equilibria(py, &report)
    }

    /// The normal modes about equilibrium `number` (1-based, in the order of
    /// `equilibria()`; the first stable one by default).
    #[pyo3(signature = (number = None))]
    fn modes<'py>(&mut self, py: Python<'py>, number: Option<usize>) -> PyResult<Bound<'py, PyDict>> {
        let report = self
            .engine
            .modes(&SearchSettings::default(), number)
            .map_err(|e| convert::error(Some(&self.engine), &e))?;
        convert::modes(py, &report)
    }

    /// The linearization about equilibrium `number` (as `modes`), or about
    /// the state `at` (coordinate and velocity values by name, the rest
    /// from `init`): M, K, C, G and A = [[0, I], [−M⁻¹K, −M⁻¹(C + G)]].
    #[pyo3(signature = (number = None, at = None))]
    fn linearize<'py>(
        &mut self,
        py: Python<'py>,
        number: Option<usize>,
        at: Option<std::collections::HashMap<String, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let report = match at {
            Some(values) => {
                let mut values: Vec<(String, f64)> = values.into_iter().collect();
                values.sort_by(|a, b| a.0.cmp(&b.0));
                self.engine.linearize_at(&values)
            }
            None => self.engine.linearize(&SearchSettings::default(), number),
        }
        .map_err(|e| convert::error(Some(&self.engine), &e))?;
        convert::linearize(py, &report)
    }

    /// Integrates from the initial state to `t_end`. `params` and `init`
    /// hold values for this run only (no recompilation); `method` is one of
    /// mech's integrator names (`dop853`, `rk45`, `rk4`, …).
    #[pyo3(signature = (t_end, method = None, rtol = 1e-9, atol = 1e-9, dt = None, params = None, init = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &mut self,
        py: Python<'_>,
        t_end: f64,
        method: Option<&str>,
        rtol: f64,
        atol: f64,
        dt: Option<f64>,
        params: Option<std::collections::HashMap<String, f64>>,
        init: Option<std::collections::HashMap<String, f64>>,
    ) -> PyResult<Py<Run>> {
        let mut settings = RunSettings::new(t_end).with_tolerances(rtol, atol);
        if let Some(dt) = dt {
            settings = settings.with_dt(dt);
        }
        if let Some((name, v)) = settings.invalid_setting() {
            return Err(PyValueError::new_err(format!("`{name} = {v}` must be a positive finite number")));
        }
        if let Some(name) = method {
            let method = Method::from_name(name).ok_or_else(|| {
                let known: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                PyValueError::new_err(format!("unknown method `{name}`; known: {}", known.join(", ")))
            })?;
            settings = settings.with_method(method);
        }
        // The values given for this run, set now and put back afterwards.
        let mut given = Vec::new();
        for (name, value) in params.iter().flatten().chain(init.iter().flatten()) {
            let target = self.engine.set(name, *value).map_err(|e| convert::error(Some(&self.engine), &e.into()));
            match target {
                Ok(target) => given.push(target),
                Err(e) => {
                    self.unset(&given);
                    return Err(e);
                }
            }
        }
        let mut monitor = Interruptible::new();
        let engine = &mut self.engine;
        let outcome = py.detach(|| engine.simulate(&settings, &mut monitor));
        self.unset(&given);
        let report = outcome.map_err(|e| convert::error(Some(&self.engine), &e))?;
        let run = Py::new(py, Run::from_engine(py, &mut self.engine, &report)?)?;
        self.last_run = Some(run.clone_ref(py));
        if monitor.interrupted {
            return Err(PyKeyboardInterrupt::new_err("the run was interrupted; what it computed is `Model.last_run`"));
        }
        Ok(run)
    }

    /// Gives parameter or initial value `name` a value for every later
    /// command (the model's own value until then; no recompilation).
    fn set(&mut self, name: &str, value: f64) -> PyResult<()> {
        self.engine.set(name, value).map(|_| ()).map_err(|e| convert::error(Some(&self.engine), &e.into()))
    }

    /// The last run (also one interrupted by Ctrl-C), or `None`.
    #[getter]
    fn last_run(&self, py: Python<'_>) -> Option<Py<Run>> {
        self.last_run.as_ref().map(|r| r.clone_ref(py))
    }
}

impl Model {
    /// Puts back the values `simulate` was given for one run.
    fn unset(&mut self, targets: &[Target]) {
        for &target in targets.iter().rev() {
            // A target just set can always be unset; nothing to report.
            let _ = self.engine.unset(target);
        }
    }
}

/// Stops a run when Python has a pending signal (Ctrl-C), looking at most
/// every few milliseconds.
struct Interruptible {
    last_check: Instant,
    interrupted: bool,
}

impl Interruptible {
    /// How often pending signals are looked at.
    const PERIOD: Duration = Duration::from_millis(20);

    fn new() -> Interruptible {
        Interruptible { last_check: Instant::now(), interrupted: false }
    }
}

impl Monitor for Interruptible {
    fn on_step(&mut self, _t: f64) -> bool {
        if self.last_check.elapsed() < Self::PERIOD {
            return true;
        }
        self.last_check = Instant::now();
        if Python::attach(|py| py.check_signals()).is_err() {
            self.interrupted = true;
        }
        !self.interrupted
    }
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(script::run_script, m)?)?;
    m.add("MechError", m.py().get_type::<MechError>())?;
    Ok(())
}
