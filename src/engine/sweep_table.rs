//! The rows of a sweep as a table: what each value gave, in columns that
//! depend only on the model and the swept command, so the tables of slices
//! of a sweep concatenate to the whole (the CSV of `sweep … to FILE`, the
//! text table and the JSON rows are this table).
//!
//! - `equilibria`: one row per equilibrium found at a value (a value with
//!   none has one row with empty cells): `P, equilibrium, q…, stability,
//!   omega_1…omega_n`;
//! - `modes`: `P, equilibrium, omega_1…omega_n`;
//! - `simulate`: `P, q…, q'…, energy, energy_drift, steps, stop`, the state
//!   and energy at the end (the drift is max |h − h₀|/|h₀|);
//! - `simulate … period`: the same, then `period, cycles`;
//! - `lyapunov`: `P, lambda_1…lambda_k, steps, stop` (k = 1, or 2n with
//!   `spectrum`).
//!
//! Every table ends with `error`: the code of the error at a value where the
//! command failed (the other cells then empty), else empty.

use crate::analysis::Stability;
use crate::numeric::ode::StopReason;

use super::sweep::{SweepKind, SweepOutcome, SweepReport, SweepRow};

/// One cell of a sweep table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A number.
    Number(f64),
    /// A word (a stability, a stop reason, an error code).
    Word(&'static str),
    /// Nothing (a value where the command failed, a missing frequency).
    Empty,
}

/// A sweep's rows as a table.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepTable {
    /// The column names.
    pub header: Vec<String>,
    /// The rows, in parameter order.
    pub rows: Vec<Vec<Cell>>,
}

/// What the rows of a sweep hold, from the first row that is not a failure.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Shape {
    Equilibria,
    Modes,
    Simulation,
    Period,
    Lyapunov,
}

/// The table of a sweep (see the module documentation).
pub fn table(report: &SweepReport) -> SweepTable {
    let n = report.names.len();
    let shape = shape(report);
    let mut header = vec![report.parameter.clone()];
    let frequencies = |header: &mut Vec<String>, count: usize| header.extend((1..=count).map(|k| format!("omega_{k}")));
    match shape {
        Shape::Equilibria => {
            header.push("equilibrium".into());
            header.extend(report.names.iter().cloned());
            header.push("stability".into());
            frequencies(&mut header, n);
        }
        Shape::Modes => {
            header.push("equilibrium".into());
            frequencies(&mut header, n);
        }
        Shape::Simulation | Shape::Period => {
            header.extend(report.names.iter().cloned());
            header.extend(["energy", "energy_drift", "steps", "stop"].map(String::from));
            if shape == Shape::Period {
                header.extend(["period", "cycles"].map(String::from));
            }
        }
        Shape::Lyapunov => {
            header.extend(report.names.iter().cloned());
            header.extend(["steps", "stop"].map(String::from));
        }
    }
    header.push("error".into());
    let width = header.len();
    let mut rows = Vec::new();
    for row in &report.rows {
        rows.extend(rows_of(row, n, width));
    }
    SweepTable { header, rows }
}

/// The shape of the rows: what the command is, whatever failed.
fn shape(report: &SweepReport) -> Shape {
    match &report.kind {
        SweepKind::Equilibria => Shape::Equilibria,
        SweepKind::Modes => Shape::Modes,
        SweepKind::Simulate => Shape::Simulation,
        SweepKind::Period => Shape::Period,
        SweepKind::Lyapunov => Shape::Lyapunov,
    }
}

/// The table rows of one value.
fn rows_of(row: &SweepRow, n: usize, width: usize) -> Vec<Vec<Cell>> {
    let p = Cell::Number(row.value);
    let padded = |mut cells: Vec<Cell>| {
        cells.resize(width - 1, Cell::Empty);
        cells.push(Cell::Empty);
        cells
    };
    let omegas = |values: &mut Vec<Cell>, omegas: &[f64]| {
        for k in 0..n {
            values.push(omegas.get(k).map_or(Cell::Empty, |&w| Cell::Number(w)));
        }
    };
    match &row.outcome {
        SweepOutcome::Equilibria(report) => {
            // Points, then each family's representative, numbered as `equilibria` lists them.
            let listed: Vec<&crate::analysis::Equilibrium> = report
                .points
                .iter()
                .map(|e| &e.point)
                .chain(report.families.iter().map(|f| &f.branch.representative))
                .collect();
            if listed.is_empty() {
                return vec![padded(vec![p])];
            }
            listed
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    let mut cells = vec![p.clone(), Cell::Number((i + 1) as f64)];
                    cells.extend(e.q.iter().map(|&x| Cell::Number(x)));
                    cells.push(Cell::Word(stability_word(e.stability)));
                    omegas(&mut cells, &e.frequencies);
                    padded(cells)
                })
                .collect()
        }
        SweepOutcome::Modes(modes) => {
            let mut cells = vec![p, Cell::Number(modes.number as f64)];
            let values: Vec<f64> = modes.modes.modes.iter().map(|m| m.omega).collect();
            omegas(&mut cells, &values);
            vec![padded(cells)]
        }
        SweepOutcome::Simulation(sim) => vec![padded(run_cells(p, sim))],
        SweepOutcome::Period(sim, period) => {
            let mut cells = run_cells(p, sim);
            cells.push(Cell::Number(period.period));
            cells.push(Cell::Number(period.cycles as f64));
            vec![padded(cells)]
        }
        SweepOutcome::Lyapunov(l) => {
            let mut cells = vec![p];
            cells.extend(l.exponents.iter().map(|&x| Cell::Number(x)));
            cells.push(Cell::Number(l.run.steps as f64));
            cells.push(Cell::Word(stop_word(&l.run.stop)));
            vec![padded(cells)]
        }
        SweepOutcome::Failed(error) => {
            let mut cells = vec![p];
            cells.resize(width - 1, Cell::Empty);
            cells.push(Cell::Word(error.code().0));
            vec![cells]
        }
    }
}

/// The cells of a run: the parameter, the final state, the energy, the steps and why it stopped.
fn run_cells(p: Cell, sim: &super::report::SimReport) -> Vec<Cell> {
    let mut cells = vec![p];
    cells.extend(sim.state.iter().map(|(_, x)| Cell::Number(*x)));
    match &sim.energy {
        Some(e) => cells.extend([Cell::Number(e.final_), Cell::Number(e.max_rel_drift)]),
        None => cells.extend([Cell::Empty, Cell::Empty]),
    }
    cells.push(Cell::Number(sim.steps as f64));
    cells.push(Cell::Word(stop_word(&sim.stop)));
    cells
}

/// A stability as one word.
pub fn stability_word(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Marginal => "marginal",
        Stability::Unstable => "unstable",
    }
}

/// Why a run stopped, as one word.
fn stop_word(stop: &StopReason) -> &'static str {
    match stop {
        StopReason::Reached => "reached",
        StopReason::NonFinite { .. } => "non-finite",
        StopReason::StepSizeTooSmall { .. } => "step-too-small",
        StopReason::RhsFailed { .. } => "rhs-failed",
        StopReason::Interrupted { .. } => "interrupted",
        StopReason::TooManySteps { .. } => "too-many-steps",
        _ => "stopped",
    }
}

/// The values of column `name` against the parameter, where it has a number.
pub fn column(table: &SweepTable, name: &str) -> Option<Vec<(f64, f64)>> {
    let c = table.header.iter().position(|h| h == name)?;
    let points = table
        .rows
        .iter()
        .filter_map(|row| match (&row[0], &row[c]) {
            (Cell::Number(p), Cell::Number(y)) => Some((*p, *y)),
            _ => None,
        })
        .collect();
    Some(points)
}
