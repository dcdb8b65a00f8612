//! A whole mech script (model statements and commands, as `mech run` takes
//! it) run in a session of its own: what the Jupyter cell magic `%%mech`
//! executes. Each command's report is rendered as the command line renders
//! it; the files the commands wrote (figures, CSV) are listed so that the
//! magic can show the figures inline.

use std::collections::HashMap;

use mech::session::output::text;
use mech::session::{Mode, Report, Session};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert;

/// Runs `source` as a script named `name`, with `values` (parameters,
/// initial values) set first. Returns `{"text": [...], "files": [...]}`; a
/// failing command raises `MechError`, whose `outputs` attribute holds what
/// the commands before it printed.
#[pyfunction]
#[pyo3(signature = (source, name = "<cell>", values = None))]
pub fn run_script<'py>(
    py: Python<'py>,
    source: &str,
    name: &str,
    values: Option<HashMap<String, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source(name, source);
    let values = values.unwrap_or_default();
    if !values.is_empty() {
        let mut given: Vec<(&String, &f64)> = values.iter().collect();
        given.sort_by(|a, b| a.0.cmp(b.0));
        session.load_model_only(id).map_err(|d| convert::located(session.sources(), &d))?;
        for (name, value) in given {
            session.set_override(name, *value).map_err(|d| convert::located(session.sources(), &d))?;
        }
        session.clear_model();
    }
    let mut texts: Vec<String> = Vec::new();
    let mut files: Vec<String> = Vec::new();
    let result = session.run_source(id, &mut |_, report: Report| {
        files.extend(written_files(&report));
        texts.push(text::render(&report));
    });
    if let Err(diagnostics) = result {
        let err = convert::located(session.sources(), &diagnostics);
        err.value(py).setattr("outputs", texts)?;
        return Err(err);
    }
    let out = PyDict::new(py);
    out.set_item("text", texts)?;
    out.set_item("files", files)?;
    Ok(out)
}

/// The paths of the files a command wrote.
fn written_files(report: &Report) -> Vec<String> {
    match report {
        Report::Wrote { path, .. } => vec![path.clone()],
        Report::Section { wrote: Some((path, _)), .. } => vec![path.clone()],
        Report::Swept { files, .. } => files.iter().map(|(path, _)| path.clone()).collect(),
        _ => Vec::new(),
    }
}
