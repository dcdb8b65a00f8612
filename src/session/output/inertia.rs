//! The `inertia` and `principal` reports, and a printed matrix, as text
//! and JSON: tensors as rows, the principal moments ascending with their
//! axes, and equal moments named (axially symmetric, spherical top).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::json::{NonFinite, finite};
use super::text::number;
use crate::analysis::principal::{PrincipalAxes, Symmetry};
use crate::engine::report::{InertiaReport, PrintReport};

/// `inertia …` as text.
pub fn inertia(out: &mut String, r: &InertiaReport) {
    let _ = writeln!(out, "inertia tensor about {}, mass {}:", vector(&r.point), number(r.mass));
    rows(out, &r.tensor);
    if r.shift.iter().flatten().all(|&x| x == 0.0) {
        let _ = writeln!(out, "no parallel-axis shift: the point is the centre of mass");
    } else {
        let d: Vec<f64> = r.centre.iter().zip(&r.point).map(|(c, p)| c - p).collect();
        let _ = writeln!(out, "about the centre of mass {}:", vector(&r.centre));
        rows(out, &r.about_centre);
        let _ = writeln!(out, "parallel-axis shift M (|d|² E − d dᵀ), d = centre − point = {}:", vector(&d));
        rows(out, &r.shift);
    }
    principal_text(out, &r.principal);
}

/// `principal I` as text.
pub fn principal(out: &mut String, tensor: &[[f64; 3]; 3], p: &PrincipalAxes) {
    let _ = writeln!(out, "tensor:");
    rows(out, tensor);
    principal_text(out, p);
}

/// `print` of a matrix: its entries by rows, and their values.
pub fn print_matrix(out: &mut String, p: &PrintReport) {
    let columns = p.columns.unwrap_or(1).max(1);
    let by_rows = |cells: Vec<String>| -> String {
        let rows: Vec<String> = cells.chunks(columns).map(|row| format!("[{}]", row.join(", "))).collect();
        format!("[{}]", rows.join(", "))
    };
    let shown = by_rows(p.expr.clone());
    match &p.value {
        Some(v) => {
            let _ = writeln!(out, "{shown} = {}", by_rows(v.iter().map(|&x| number(x)).collect()));
        }
        None => {
            let _ = writeln!(out, "{shown}");
        }
    }
}

/// The principal moments and axes, and which moments are equal.
fn principal_text(out: &mut String, p: &PrincipalAxes) {
    let _ = writeln!(out, "principal moments (ascending) and axes:");
    for (k, (moment, axis)) in p.moments.iter().zip(&p.axes).enumerate() {
        let _ = writeln!(out, "  I{} = {:<12} axis {}", k + 1, number(*moment), vector(axis));
    }
    match p.symmetry {
        Symmetry::Asymmetric => {
            let _ = writeln!(out, "asymmetric: three distinct moments");
        }
        Symmetry::Axial { axis } => {
            let (a, b) = if axis == 0 { (2, 3) } else { (1, 2) };
            let _ = writeln!(
                out,
                "axially symmetric (I{a} = I{b}): symmetry axis {}; every axis perpendicular to it is principal",
                vector(&p.axes[axis])
            );
        }
        Symmetry::Spherical => {
            let _ = writeln!(out, "spherical top (I1 = I2 = I3): every axis is principal");
        }
    }
}

/// A tensor's rows, aligned.
fn rows(out: &mut String, m: &[[f64; 3]; 3]) {
    let cells: Vec<Vec<String>> = m.iter().map(|row| row.iter().map(|&x| number(x)).collect()).collect();
    let width = cells.iter().flatten().map(|c| c.chars().count()).max().unwrap_or(1);
    for row in cells {
        let padded: Vec<String> = row.iter().map(|c| format!("{c:>width$}")).collect();
        let _ = writeln!(out, "  [ {} ]", padded.join("  "));
    }
}

/// `(x, y, z)`.
fn vector(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| number(x)).collect();
    format!("({})", parts.join(", "))
}

/// The principal axes as JSON.
pub fn principal_json(p: &PrincipalAxes) -> Result<Value, NonFinite> {
    let symmetry = match p.symmetry {
        Symmetry::Asymmetric => json!({"kind": "asymmetric"}),
        Symmetry::Axial { axis } => json!({"kind": "axially symmetric", "axis": axis + 1}),
        Symmetry::Spherical => json!({"kind": "spherical top"}),
    };
    Ok(json!({
        "moments": numbers(&p.moments, "principal moment")?,
        "axes": p.axes.iter().map(|a| numbers(a, "principal axis")).collect::<Result<Vec<_>, _>>()?,
        "symmetry": symmetry,
    }))
}

/// `inertia …` as JSON.
pub fn inertia_json(r: &InertiaReport) -> Result<Value, NonFinite> {
    Ok(json!({
        "mass": finite(r.mass, "mass")?,
        "centre_of_mass": numbers(&r.centre, "centre of mass")?,
        "about": numbers(&r.point, "point")?,
        "tensor": tensor_json(&r.tensor)?,
        "about_centre_of_mass": tensor_json(&r.about_centre)?,
        "parallel_axis_shift": tensor_json(&r.shift)?,
        "principal": principal_json(&r.principal)?,
    }))
}

/// A tensor as rows.
pub fn tensor_json(m: &[[f64; 3]; 3]) -> Result<Value, NonFinite> {
    Ok(Value::Array(m.iter().map(|row| numbers(row, "tensor entry")).collect::<Result<_, _>>()?))
}

/// Finite numbers as a JSON array.
fn numbers(xs: &[f64], what: &str) -> Result<Value, NonFinite> {
    Ok(Value::Array(xs.iter().map(|&x| finite(x, what)).collect::<Result<_, _>>()?))
}
