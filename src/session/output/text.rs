//! Human-readable text for reports.

use std::fmt::Write;

use super::super::report::Report;

/// Formats a number for tables: up to 6 significant digits, no `-0`.
pub fn number(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-4) {
        format!("{x:.6e}")
    } else {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".to_string() } else { s.to_string() }
    }
}

/// The report as text (ends with a newline unless empty).
pub fn render(report: &Report) -> String {
    let mut out = String::new();
    match report {
        Report::Eom(e) => {
            let width = e.rows.iter().map(|r| r.coord.chars().count()).max().unwrap_or(0);
            if e.constraints.is_empty() {
                let _ = writeln!(out, "equations of motion (M q'' = F):");
            } else {
                let _ = writeln!(out, "equations of motion (M q'' = F + Gᵀλ):");
            }
            for r in &e.rows {
                let _ = writeln!(out, "  {:width$}:  {} = {}", r.coord, r.lhs, r.rhs);
            }
            if e.rows.iter().any(|r| r.solved.is_some()) {
                let _ = writeln!(out, "solved for the accelerations:");
                for r in &e.rows {
                    if let Some(s) = &r.solved {
                        let _ = writeln!(out, "  {}'' = {}", r.coord, s);
                    }
                }
            }
            if !e.constraints.is_empty() {
                let _ = writeln!(out, "constraints (rows of G q'' = γ; multiplier λ by name):");
            }
            for c in &e.constraints {
                let _ = writeln!(out, "  {} ({}): {} = 0", c.name, c.kind, c.function);
                let _ = writeln!(out, "    G = [{}],  γ = {}", c.row.join(", "), c.gamma);
            }
            if !e.cyclic.is_empty() {
                let _ = writeln!(out, "cyclic coordinates: {}", e.cyclic.join(", "));
            }
            if !e.autonomous {
                let _ = writeln!(out, "L depends on t explicitly (the system is not autonomous)");
            }
        }
        Report::Lagrangian { text, .. } => {
            let _ = writeln!(out, "L = {text}");
        }
        Report::Momenta(rows) => {
            let width = rows.iter().map(|r| r.coord.chars().count()).max().unwrap_or(0) + 2;
            for r in rows {
                let name = format!("p_{}", r.coord);
                let note = if r.conserved { format!("   (conserved: {} is cyclic)", r.coord) } else { String::new() };
                let _ = writeln!(out, "{name:width$} = {}{note}", r.expr);
            }
        }
        Report::Conserved(c) => {
            if c.energy_conserved {
                let _ = writeln!(out, "energy h = {}   (conserved)", c.energy);
            } else {
                let reason = c.reason.as_deref().unwrap_or("");
                let _ = writeln!(out, "energy h = {}   (not conserved: {reason})", c.energy);
            }
            for m in &c.momenta {
                let _ = writeln!(out, "p_{} = {}   (conserved: {} is cyclic)", m.coord, m.expr, m.coord);
            }
            if c.momenta.is_empty() {
                let _ = writeln!(out, "no cyclic coordinates");
            }
        }
        Report::Print { expr, value } => {
            let shown = if expr.len() == 1 { expr[0].clone() } else { format!("({})", expr.join(", ")) };
            match value {
                Some(v) if v.len() == 1 => {
                    let _ = writeln!(out, "{shown} = {}", number(v[0]));
                }
                Some(v) => {
                    let vs: Vec<String> = v.iter().map(|&x| number(x)).collect();
                    let _ = writeln!(out, "{shown} = ({})", vs.join(", "));
                }
                None => {
                    let _ = writeln!(out, "{shown}");
                }
            }
        }
        Report::Set(pairs) => {
            for (name, v) in pairs {
                let _ = writeln!(out, "{name} = {}", number(*v));
            }
        }
        Report::Defined(what) => {
            let _ = writeln!(out, "{what}");
        }
        Report::Simulation(s) => {
            let ms = |x: f64| format!("{:.2} ms", 1e3 * x);
            let _ = writeln!(
                out,
                "simulated t = 0 → {} with {} (rtol {:e}, atol {:e}): {} steps, {} right-hand sides, {}",
                number(s.t),
                s.method,
                s.rtol,
                s.atol,
                s.steps,
                s.rhs_evals,
                ms(s.timing.integrate)
            );
            let state: Vec<String> = s.state.iter().map(|(n, v)| format!("{n} = {}", number(*v))).collect();
            let _ = writeln!(out, "  final state: {}", state.join(", "));
            for w in &s.warnings {
                let _ = writeln!(out, "  warning: {w}");
            }
            if !s.multipliers.is_empty() {
                let m: Vec<String> = s.multipliers.iter().map(|(n, v)| format!("{n} = {}", number(*v))).collect();
                let _ = writeln!(out, "  final multipliers: {}", m.join(", "));
            }
            if let Some((position, velocity)) = s.constraint_residual {
                let _ = writeln!(
                    out,
                    "  constraint residual over the samples: positions {position:.1e}, velocities {velocity:.1e}"
                );
            }
            if let Some(e) = &s.energy {
                let _ = writeln!(
                    out,
                    "  energy: {} → {} (max relative drift {:.1e})",
                    number(e.initial),
                    number(e.final_),
                    e.max_rel_drift
                );
            }
        }
        Report::Wrote { path, what } => {
            let _ = writeln!(out, "wrote {path} ({what})");
        }
    }
    out
}

/// Equations of motion as a LaTeX `aligned` block.
pub fn eom_latex(report: &Report) -> Option<String> {
    let Report::Eom(e) = report else { return None };
    let rows: Vec<String> = e.rows.iter().map(|r| r.latex.replacen(" = ", " &= ", 1)).collect();
    Some(format!("\\begin{{aligned}}\n{}\n\\end{{aligned}}\n", rows.join(" \\\\\n")))
}
