//! A sweep's report as text (its table, the bifurcations located, the
//! files written), as JSON, and its table as CSV.

use std::fmt::Write;

use serde_json::{Map, Value, json};

use super::json::{NonFinite, finite};
use super::text::number;
use crate::analysis::BifurcationKind;
use crate::engine::SweepReport;
use crate::engine::sweep_table::{Cell, SweepTable, stability_word, table};
use crate::plot::modes::significant;
use crate::session::report::Written;

/// The table as CSV: a header row, then the rows; numbers read back to the same `f64`.
pub fn csv(table: &SweepTable) -> String {
    let mut out = table.header.join(",") + "\n";
    for row in &table.rows {
        let cells: Vec<String> = row.iter().map(cell_text).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// A cell as CSV text.
fn cell_text(cell: &Cell) -> String {
    match cell {
        Cell::Number(x) => format!("{x}"),
        Cell::Word(w) => (*w).to_string(),
        Cell::Empty => String::new(),
    }
}

/// The kind of a bifurcation, in words.
pub fn bifurcation_word(kind: BifurcationKind) -> &'static str {
    match kind {
        BifurcationKind::Fold => "fold",
        BifurcationKind::Pitchfork => "pitchfork",
        BifurcationKind::Transcritical => "transcritical",
        BifurcationKind::Hopf => "Hopf",
        BifurcationKind::StabilityChange => "change of stability",
    }
}

/// The sweep as text: the table, the bifurcations, and the files written.
pub fn text(out: &mut String, report: &SweepReport, files: &[(String, Written)]) {
    let table = table(report);
    let slice = match report.shard {
        Some(s) => format!(" (slice {} of {})", s.index, s.count),
        None => String::new(),
    };
    let _ = writeln!(
        out,
        "sweep of {} over {} values{slice}: {} done on {} threads in {:.3} s",
        report.parameter,
        report.steps,
        report.rows.len(),
        report.threads,
        report.seconds
    );
    let cells: Vec<Vec<String>> = table
        .rows
        .iter()
        .map(|row| {
            row.iter()
                .map(|c| match c {
                    Cell::Number(x) => number(*x),
                    Cell::Word(w) => (*w).to_string(),
                    Cell::Empty => String::new(),
                })
                .collect()
        })
        .collect();
    // The error column is shown only when some value failed.
    let shown = if cells.iter().any(|r| r.last().is_some_and(|e| !e.is_empty())) {
        table.header.len()
    } else {
        table.header.len() - 1
    };
    let widths: Vec<usize> = (0..shown)
        .map(|c| cells.iter().map(|r| r[c].chars().count()).chain([table.header[c].chars().count()]).max().unwrap_or(0))
        .collect();
    let line = |cells: &[String]| {
        let padded: Vec<String> = cells.iter().take(shown).zip(&widths).map(|(c, &w)| format!("{c:>w$}")).collect();
        format!("  {}", padded.join("  ").trim_end())
    };
    let _ = writeln!(out, "{}", line(&table.header));
    for row in &cells {
        let _ = writeln!(out, "{}", line(row));
    }
    if let Some(continuation) = &report.continuation {
        let _ = writeln!(out, "{} branches", continuation.branches.len());
        for b in &continuation.bifurcations {
            let q: Vec<String> = report.names.iter().zip(&b.q).map(|(n, &x)| format!("{n} = {}", number(x))).collect();
            let stabilities = if b.kind == BifurcationKind::Fold {
                format!("{} and {} branches meet", stability_word(b.below), stability_word(b.above))
            } else {
                format!("{} → {}", stability_word(b.below), stability_word(b.above))
            };
            let _ = writeln!(
                out,
                "  {} at {} = {} ({}): {stabilities}",
                bifurcation_word(b.kind),
                report.parameter,
                precise(b.p),
                q.join(", ")
            );
        }
    }
    if report.interrupted {
        let _ = writeln!(out, "interrupted: {} of {} values done", report.rows.len(), report.asked);
    }
    for (path, content) in files {
        let _ = writeln!(out, "wrote {path} ({})", super::text::written(content));
    }
}

/// A located value with twelve significant digits.
fn precise(x: f64) -> String {
    format!("{}", significant(x, 12))
}

/// The sweep as JSON: the table's columns and rows, the branches and bifurcations, the files written.
pub fn json(report: &SweepReport, files: &[(String, Written)]) -> Result<Value, NonFinite> {
    let table = table(report);
    let mut rows = Vec::with_capacity(table.rows.len());
    for row in &table.rows {
        let mut values = Vec::with_capacity(row.len());
        for (cell, name) in row.iter().zip(&table.header) {
            values.push(match cell {
                Cell::Number(x) => finite(*x, name)?,
                Cell::Word(w) => json!(w),
                Cell::Empty => Value::Null,
            });
        }
        rows.push(Value::Array(values));
    }
    let mut doc = Map::new();
    doc.insert("parameter".into(), json!(report.parameter));
    doc.insert("steps".into(), json!(report.steps));
    doc.insert("shard".into(), report.shard.map_or(Value::Null, |s| json!([s.index, s.count])));
    doc.insert("interrupted".into(), json!(report.interrupted));
    doc.insert("threads".into(), json!(report.threads));
    doc.insert("seconds".into(), finite(report.seconds, "seconds")?);
    doc.insert("columns".into(), json!(table.header));
    doc.insert("rows".into(), Value::Array(rows));
    if let Some(continuation) = &report.continuation {
        let configuration = |q: &[f64]| -> Result<Value, NonFinite> {
            let mut m = Map::new();
            for (name, &x) in report.names.iter().zip(q) {
                m.insert(name.clone(), finite(x, name)?);
            }
            Ok(Value::Object(m))
        };
        let mut branches = Vec::new();
        for branch in &continuation.branches {
            let mut points = Vec::new();
            for p in &branch.points {
                points.push(json!({
                    "value": finite(p.p, &report.parameter)?,
                    "q": configuration(&p.q)?,
                    "stability": stability_word(p.stability),
                }));
            }
            branches.push(json!({"points": points}));
        }
        let mut bifurcations = Vec::new();
        for b in &continuation.bifurcations {
            bifurcations.push(json!({
                "kind": bifurcation_word(b.kind),
                "value": finite(b.p, &report.parameter)?,
                "q": configuration(&b.q)?,
                "branch": b.branch + 1,
                "others": b.others.iter().map(|o| o + 1).collect::<Vec<_>>(),
                "below": stability_word(b.below),
                "above": stability_word(b.above),
            }));
        }
        doc.insert("branches".into(), Value::Array(branches));
        doc.insert("bifurcations".into(), Value::Array(bifurcations));
    }
    let wrote: Vec<Value> =
        files.iter().map(|(path, content)| json!({"wrote": path, "contents": super::text::written(content)})).collect();
    doc.insert("files".into(), Value::Array(wrote));
    Ok(json!({ "sweep": Value::Object(doc) }))
}
