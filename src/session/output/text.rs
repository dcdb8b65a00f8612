//! Human-readable text for reports.

use super::inertia;
use std::fmt::Write;

use super::super::report::{
    CrossingReport, Definition, EquilibriaReport, HamiltonianReport, LinearizeReport, LinearizedAbout, LyapunovReport,
    ModesReport, NotConserved, PeriodKind, PrintedAt, Report, RunSummary, SectionReport, SimReport, Warning, Written,
};
use super::figure::{short, stationary_word};
use crate::analysis::{Domain, ModeKind, Stability, StationaryKind};
use crate::derive::ConstraintKind;
use crate::numeric::ode::{Direction, StopReason};
use crate::plot::modes::significant;

/// Formats a number for tables: up to 6 significant digits, no `-0`.
pub fn number(x: f64) -> String {
    crate::syntax::diagnostic::format_number(x)
}

/// The report as text (ends with a newline unless empty).
pub fn render(report: &Report) -> String {
    let mut out = String::new();
    let report = &*super::shown::shown(report);
    match report {
        Report::Eom(e) => {
            let width = e.rows.iter().map(|r| r.coord.chars().count()).max().unwrap_or(0);
            if let Some(x) = &e.along {
                let _ = writeln!(
                    out,
                    "Euler–Lagrange equation{} of ∫L d{x} (d/d{x} ∂L/∂q' = ∂L/∂q; ' is d/d{x}):",
                    if e.rows.len() == 1 { "" } else { "s" }
                );
                for r in &e.rows {
                    if let Some((p, f)) = &r.euler {
                        let _ = writeln!(out, "  {:width$}:  d/d{x} ({p}) = {f}", r.coord);
                    }
                }
                let _ = writeln!(out, "the same as M q'' = F{}:", if e.constraints.is_empty() { "" } else { " + Gᵀλ" });
            } else if e.constraints.is_empty() {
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
                let kind = match c.kind {
                    ConstraintKind::Holonomic => "holonomic",
                    ConstraintKind::Velocity => "velocity",
                };
                let _ = writeln!(out, "  {} ({kind}): {} = 0", c.name, c.function);
                let _ = writeln!(out, "    G = [{}],  γ = {}", c.row.join(", "), c.gamma);
            }
            if !e.cyclic.is_empty() {
                let _ = writeln!(out, "cyclic coordinates: {}", e.cyclic.join(", "));
            }
            if !e.domains.is_empty() {
                let domains: Vec<String> = e.domains.iter().map(|(name, d)| domain_text(name, d)).collect();
                let _ = writeln!(out, "domains: {}", domains.join(", "));
            }
            match (&e.along, e.autonomous) {
                (_, true) => {}
                (Some(x), false) => {
                    let _ = writeln!(out, "L depends on {x} explicitly (no Beltrami integral)");
                }
                (None, false) => {
                    let _ = writeln!(out, "L depends on t explicitly (the system is not autonomous)");
                }
            }
        }
        Report::Lagrangian(l) => {
            let _ = writeln!(out, "L = {}", l.text);
        }
        Report::Momenta(rows) => {
            let width = rows.iter().map(|r| r.coord.chars().count()).max().unwrap_or(0) + 2;
            for r in rows {
                let name = format!("p_{}", r.coord);
                let note = if r.conserved { format!("   (conserved: {} is cyclic)", r.coord) } else { String::new() };
                let _ = writeln!(out, "{name:width$} = {}{note}", r.expr);
            }
        }
        Report::Hamiltonian(h) => hamiltonian(&mut out, h),
        Report::Fictitious(f) => fictitious_text(&mut out, f),
        Report::Conserved(c) if c.along.is_some() => {
            let x = c.along.as_deref().unwrap_or("x");
            if c.energy_conserved {
                let _ = writeln!(
                    out,
                    "Beltrami integral L - Σ q'·∂L/∂q' = {}   (constant along the extremals: L does not depend on {x})",
                    c.energy
                );
            } else {
                let reason = match c.reason {
                    Some(NotConserved::ExplicitTime) => format!("L depends on {x} explicitly"),
                    Some(NotConserved::Work) | None => "forces or dissipation act on the path".to_string(),
                };
                let _ = writeln!(out, "Beltrami integral L - Σ q'·∂L/∂q' = {}   (not constant: {reason})", c.energy);
            }
            for m in &c.momenta {
                let _ = writeln!(
                    out,
                    "∂L/∂{}' = {}   (constant along the extremals: {} is cyclic)",
                    m.coord, m.expr, m.coord
                );
            }
            if c.momenta.is_empty() {
                let _ = writeln!(out, "no cyclic coordinates");
            }
        }
        Report::Conserved(c) => {
            let energy = match (c.jacobi, c.energy_conserved) {
                (true, true) => "Jacobi integral h",
                (true, false) => "energy function h",
                (false, _) => "energy h",
            };
            if c.energy_conserved {
                let _ = writeln!(out, "{energy} = {}   (conserved)", c.energy);
            } else {
                let reason = match c.reason {
                    Some(NotConserved::ExplicitTime) => "L depends on t explicitly",
                    Some(NotConserved::Work) | None => "forces or dissipation do work on the system",
                };
                let _ = writeln!(out, "{energy} = {}   (not conserved: {reason})", c.energy);
            }
            for m in &c.momenta {
                let _ = writeln!(out, "p_{} = {}   (conserved: {} is cyclic)", m.coord, m.expr, m.coord);
            }
            if c.momenta.is_empty() {
                let _ = writeln!(out, "no cyclic coordinates");
            }
        }
        Report::Print(p) if p.columns.is_some() => inertia::print_matrix(&mut out, p),
        Report::Print(p) => {
            let (expr, value) = (&p.expr, &p.value);
            let shown = if expr.len() == 1 { expr[0].clone() } else { format!("({})", expr.join(", ")) };
            let place = match p.at {
                PrintedAt::Start => String::new(),
                PrintedAt::End(t) => format!("   (at the end of the last run, {} = {})", p.independent, number(t)),
                PrintedAt::Time(t) => format!("   (at {} = {})", p.independent, number(t)),
                PrintedAt::Equilibrium(n) => format!("   (at equilibrium {n})"),
            };
            match value {
                Some(v) if v.len() == 1 => {
                    let _ = writeln!(out, "{shown} = {}{}{place}", number(v[0]), with_unit(p.unit.as_deref()));
                }
                Some(v) => {
                    let vs: Vec<String> = v.iter().map(|&x| number(x)).collect();
                    let _ = writeln!(out, "{shown} = ({}){}{place}", vs.join(", "), with_unit(p.unit.as_deref()));
                }
                None => {
                    let _ = writeln!(out, "{shown}");
                }
            }
        }
        Report::Inertia(r) => inertia::inertia(&mut out, r),
        Report::Principal(r) => inertia::principal(&mut out, &r.tensor, &r.principal),
        Report::Integral(i) => {
            let x = &i.independent;
            let _ = writeln!(
                out,
                "∫ {} d{x} from {x} = {} to {} = {}",
                i.expr,
                number(i.from),
                number(i.to),
                crate::syntax::diagnostic::format_number(i.value)
            );
        }
        Report::EventsArmed(events) => {
            let list: Vec<String> = events.iter().map(|(label, d)| event_name(label, *d)).collect();
            let _ = writeln!(out, "the next simulate records every crossing of {}", list.join(", "));
        }
        Report::Period(p) => {
            let what = match p.kind {
                PeriodKind::Oscillation => format!("{} maxima", p.cycles + 1),
                PeriodKind::Rotation => format!("{} full turns", p.cycles),
            };
            let _ = writeln!(
                out,
                "period of {} = {} (from {what} of {} between t = {} and {}; {})",
                p.coordinate,
                crate::syntax::diagnostic::format_number(p.period),
                p.coordinate,
                number(p.from),
                number(p.to),
                if p.cycles < 2 { "one cycle".to_string() } else { format!("the cycles agree to {:.1e}", p.spread) }
            );
        }
        Report::Set(pairs) => {
            for (name, v) in pairs {
                let _ = writeln!(out, "{name} = {}", number(*v));
            }
        }
        Report::Defined(what) => {
            let _ = writeln!(out, "{}", defined(what));
        }
        Report::Simulation(s) => {
            let ms = |x: f64| format!("{:.2} ms", 1e3 * x);
            let _ = writeln!(
                out,
                "{} {} = 0 → {} with {}{} (rtol {:e}, atol {:e}): {} steps, {} right-hand sides, {}",
                if s.along.is_some() { "integrated" } else { "simulated" },
                s.along.as_deref().unwrap_or("t"),
                number(s.t),
                s.method.name(),
                if s.canonical { " in phase space (q, p)" } else { "" },
                s.rtol,
                s.atol,
                s.steps,
                s.rhs_evals,
                ms(s.timing.integrate)
            );
            let unit = |n: &str| with_unit(s.units.as_ref().and_then(|u| u.get(n)));
            let state: Vec<String> = s.state.iter().map(|(n, v)| format!("{n} = {}{}", number(*v), unit(n))).collect();
            let _ = writeln!(out, "  final state: {}", state.join(", "));
            for w in &s.warnings {
                let _ = writeln!(out, "  warning: {}", warning(w));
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
            events_text(&mut out, s);
            if let (Some(e), Some(_)) = (&s.energy, &s.along) {
                let _ = writeln!(
                    out,
                    "  Beltrami integral: {} → {} (max relative drift {:.1e})",
                    number(-e.initial),
                    number(-e.final_),
                    e.max_rel_drift
                );
            } else if let Some(e) = &s.energy {
                let _ = writeln!(
                    out,
                    "  {}: {} → {}{} (max relative drift {:.1e})",
                    if s.canonical {
                        "H"
                    } else if e.jacobi {
                        "Jacobi integral"
                    } else {
                        "energy"
                    },
                    number(e.initial),
                    number(e.final_),
                    with_unit(s.units.as_ref().map(|_| "kg·m²/s²")),
                    e.max_rel_drift
                );
            }
        }
        Report::Wrote { path, content } => {
            let _ = writeln!(out, "wrote {path} ({})", written(content));
        }
        Report::Lyapunov(l) => lyapunov_text(&mut out, l),
        Report::Section { section, axes, wrote } => {
            section_text(&mut out, section, axes);
            if let Some((path, content)) = wrote {
                let _ = writeln!(out, "wrote {path} ({})", written(content));
            }
        }
        Report::Swept { sweep, files } => super::sweep::text(&mut out, sweep, files),
        Report::Equilibria(e) => equilibria(&mut out, e),
        Report::Modes(m) => modes(&mut out, m),
        Report::Linearize(r) => linearize(&mut out, r),
        Report::Extremal(e) => extremal(&mut out, e),
    }
    out
}

/// `extremize`: the value, the multipliers, the first integrals, the other extremals.
fn extremal(out: &mut String, e: &super::super::report::ExtremalReport) {
    let x = &e.independent;
    let (first, last) = (e.x.first().copied().unwrap_or(0.0), e.x.last().copied().unwrap_or(0.0));
    let _ = writeln!(
        out,
        "extremal of ∫L d{x} from {x} = {} to {}: {} nodes, estimated error {:.1e}, residual {:.1e}",
        number(first),
        number(last),
        e.nodes,
        e.error,
        e.residual
    );
    if e.limited {
        let _ = writeln!(
            out,
            "  warning: the tolerance {:.0e} is not reached: rounding limits the error to about {:.1e}",
            e.tol, e.error
        );
    }
    let unit = e.units.as_ref().and_then(|u| u.get("value")).map(|u| format!(" {u}")).unwrap_or_default();
    let _ = writeln!(out, "  ∫L d{x} = {}{unit}", significant_digits(e.value));
    for (name, value) in &e.multipliers {
        let _ = writeln!(out, "  {name} = {}   (multiplier)", significant_digits(*value));
    }
    for i in &e.integrals {
        let _ = writeln!(
            out,
            "  {} = {}   (constant along the extremal to {:.1e})",
            i.label,
            significant_digits(i.value),
            i.deviation
        );
    }
    if e.stretched {
        let _ = writeln!(
            out,
            "  the integrand is singular at an end: solved in a stretched variable s, {x} - {x}_end ∝ s³ there"
        );
    }
    for o in &e.others {
        let multipliers: Vec<String> =
            o.multipliers.iter().map(|(n, v)| format!(", {n} = {}", significant_digits(*v))).collect();
        let _ = writeln!(
            out,
            "  another extremal between these ends: ∫L d{x} = {}{}",
            significant_digits(o.value),
            multipliers.concat()
        );
    }
}

/// A number with 12 significant digits (a functional's value, a multiplier).
fn significant_digits(x: f64) -> String {
    let s = format!("{x:.12e}");
    match s.parse::<f64>() {
        Ok(v) if v != 0.0 && (1e-4..1e6).contains(&v.abs()) => {
            let digits = 11 - v.abs().log10().floor() as i32;
            let t = format!("{v:.*}", digits.max(0) as usize);
            let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
            t
        }
        Ok(v) if v == 0.0 => "0".into(),
        _ => s,
    }
}

/// The `hamiltonian` report: H, or its structured form with M, b and
/// V_eff, then Hamilton's equations.
fn hamiltonian(out: &mut String, h: &HamiltonianReport) {
    let rows = |m: &[Vec<String>]| m.iter().map(|r| format!("({})", r.join(", "))).collect::<Vec<_>>().join(", ");
    match &h.hamiltonian {
        Some(text) => {
            let _ = writeln!(out, "H = {text}");
        }
        None => {
            let largest = h.blocks.iter().map(Vec::len).max().unwrap_or(0);
            let _ = writeln!(
                out,
                "H = 1/2*(p - b)·M^-1·(p - b) + V_eff   (structured: {largest} coupled coordinates, more than {} for an explicit inverse)",
                h.max_exact_block
            );
            let _ = writeln!(out, "  p = ({})", h.momenta.join(", "));
            let _ = writeln!(out, "  M = ({})", rows(&h.mass_matrix));
            let _ = writeln!(out, "  b = ({})", h.offset.join(", "));
            let _ = writeln!(out, "  V_eff = {}", h.effective_potential);
        }
    }
    let width = h.momenta.iter().map(|p| p.chars().count()).max().unwrap_or(0) + 1;
    if h.hamiltonian.is_some() {
        let _ = writeln!(out, "Hamilton's equations:");
    } else {
        let _ = writeln!(out, "Hamilton's equations (q' solves M q' = p - b at each step):");
        let _ = writeln!(out, "  {:width$} = M^-1 (p - b)", "q'");
    }
    for r in &h.equations {
        if let Some(rate) = &r.coordinate_rate {
            let _ = writeln!(out, "  {:width$} = {rate}", format!("{}'", r.coord));
        }
    }
    for r in &h.equations {
        let _ = writeln!(out, "  {:width$} = {}", format!("{}'", r.momentum), r.momentum_rate);
    }
    let _ = if h.energy_conserved {
        writeln!(out, "H is conserved")
    } else {
        writeln!(out, "H is not conserved (forces, dissipation or an explicit dependence on t)")
    };
    let _ = if h.verlet {
        writeln!(out, "H = T(p) + V(q) is separable: Störmer–Verlet applies (`method verlet`)")
    } else if h.separable {
        writeln!(out, "H is separable, but a velocity-dependent force rules out Störmer–Verlet")
    } else {
        writeln!(out, "H is not separable (its kinetic part depends on the coordinates): `method gauss4` is symplectic")
    };
    if h.energy_conserved {
        let method = if h.verlet { "verlet" } else { "gauss4" };
        let _ = writeln!(out, "`simulate T dt DT canonical` integrates with {method}");
    }
}

/// Equations of motion as a LaTeX `aligned` block.
pub fn eom_latex(report: &Report) -> Option<String> {
    let Report::Eom(e) = report else { return None };
    let rows: Vec<String> = e.rows.iter().map(|r| r.latex.replacen(" = ", " &= ", 1)).collect();
    Some(format!("\\begin{{aligned}}\n{}\n\\end{{aligned}}\n", rows.join(" \\\\\n")))
}

/// The word for a stability class.
pub fn stability_word(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Unstable => "unstable",
        Stability::Marginal => "marginal",
    }
}

/// Writes rows as a left-aligned table indented by two spaces, columns two spaces apart.
fn table(out: &mut String, header: &[String], rows: &[Vec<String>]) {
    let columns = header.len();
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    for row in std::iter::once(header).chain(rows.iter().map(|r| r.as_slice())) {
        let mut line = String::from(" ");
        for (i, cell) in row.iter().enumerate().take(columns) {
            let pad = widths[i] - cell.chars().count();
            line.push(' ');
            line.push_str(cell);
            if i + 1 < columns {
                line.push_str(&" ".repeat(pad + 1));
            }
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
}

/// `(a, b, c)` of formatted numbers (no parentheses for one).
fn tuple(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|&x| number(x)).collect();
    if parts.len() == 1 { parts[0].clone() } else { format!("({})", parts.join(", ")) }
}

/// `x = 1, y = 2`.
fn assignments(names: &[String], values: &[f64]) -> String {
    names.iter().zip(values).map(|(n, &v)| format!("{n} = {}", number(v))).collect::<Vec<_>>().join(", ")
}

/// The held momenta and cyclic velocities of a steady motion, e.g. `phi' = 2 (p_phi = 1.5)`.
fn steady_part(cyclic: &[String], momenta: &[f64], velocities: &[f64]) -> String {
    cyclic
        .iter()
        .zip(momenta)
        .zip(velocities)
        .map(|((c, &p), &v)| format!("{c}' = {}, p_{c} = {}", number(v), number(p)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The largest real part of the eigenvalues (the growth rate of an unstable equilibrium).
fn growth_rate(eigenvalues: &[(f64, f64)]) -> f64 {
    eigenvalues.iter().fold(0.0_f64, |acc, &(re, _)| acc.max(re))
}

/// Text of an `equilibria` report.
/// ` m` after a value in a unit (nothing for a pure number or no unit).
fn with_unit(unit: Option<&str>) -> String {
    match unit {
        Some(u) if u != "1" => format!(" {u}"),
        _ => String::new(),
    }
}

fn equilibria(out: &mut String, e: &EquilibriaReport) {
    let steady = !e.cyclic.is_empty();
    let count = e.points.len() + e.families.len();
    let noun = match (steady, e.points.len()) {
        (false, 1) => "equilibrium",
        (false, _) => "equilibria",
        (true, 1) => "steady motion",
        (true, _) => "steady motions",
    };
    let held = if steady {
        let held: Vec<String> =
            e.cyclic.iter().zip(&e.momenta).map(|(c, &p)| format!("p_{c} = {}", number(p))).collect();
        let verb = if e.cyclic.len() == 1 { "is" } else { "are" };
        format!(" with {} held fixed ({} {verb} cyclic)", held.join(", "), e.cyclic.join(", "))
    } else {
        String::new()
    };
    if steady && e.coordinates.is_empty() {
        let velocities = e.points.first().map(|p| p.velocities.as_slice()).unwrap_or(&[]);
        let _ = writeln!(
            out,
            "every coordinate is cyclic: the one steady motion is uniform, {}",
            steady_part(&e.cyclic, &e.momenta, velocities)
        );
        return;
    }
    if count == 0 {
        let _ = writeln!(out, "no {noun} found{held} (searched {})", e.coordinates.join(", "));
        if !e.singular.is_empty() {
            singular(out, e);
        }
        return;
    }
    if !e.points.is_empty() {
        let _ = writeln!(out, "{} {noun} of {}{held}:", e.points.len(), e.coordinates.join(", "));
        let any_unstable = e.points.iter().any(|p| p.point.stability == Stability::Unstable);
        let mut header = vec!["#".to_string()];
        let unit = |c: &String| match e.units.as_ref().and_then(|u| u.get(c)) {
            Some(u) => format!("{c} ({u})"),
            None => c.clone(),
        };
        header.extend(e.coordinates.iter().map(unit));
        header.extend(e.cyclic.iter().map(|c| unit(&format!("{c}'"))));
        header.extend(e.constraints.iter().cloned());
        header.push("stability".into());
        header.push("ω (rad/s)".into());
        if any_unstable {
            header.push("growth rate (1/s)".into());
        }
        let rows: Vec<Vec<String>> = e
            .points
            .iter()
            .enumerate()
            .map(|(i, row)| {
                let p = &row.point;
                let mut cells = vec![format!("{}", i + 1)];
                cells.extend(p.q.iter().map(|&x| number(x)));
                cells.extend(row.velocities.iter().map(|&v| number(v)));
                cells.extend(
                    (0..e.constraints.len()).map(|k| row.multipliers.get(k).map_or("-".into(), |&x| number(x))),
                );
                cells.push(stability_word(p.stability).into());
                let omegas: Vec<String> = p.frequencies.iter().map(|&w| number(w)).collect();
                cells.push(if omegas.is_empty() { "-".into() } else { omegas.join(", ") });
                if any_unstable {
                    cells.push(if p.stability == Stability::Unstable {
                        number(growth_rate(&p.eigenvalues))
                    } else {
                        String::new()
                    });
                }
                cells
            })
            .collect();
        table(out, &header, &rows);
    }
    if e.points.iter().any(|p| p.point.stability == Stability::Marginal) {
        let _ = writeln!(
            out,
            "marginal: a zero (or repeated) frequency, so linear analysis cannot decide stability; \
             the frequencies listed are the non-zero ones"
        );
    }
    if !e.families.is_empty() {
        let kind = if steady { "steady motions" } else { "equilibria" };
        let _ = writeln!(out, "a continuum of {kind} (a family, not isolated points){held}:");
    }
    for (k, family) in e.families.iter().enumerate() {
        let b = &family.branch;
        let p = &b.representative;
        let free: Vec<String> = b.free_coords.iter().filter_map(|&a| e.coordinates.get(a).cloned()).collect();
        let directions: Vec<String> = b.tangent.iter().map(|t| tuple(t)).collect();
        let omegas: Vec<String> = p.frequencies.iter().map(|&w| number(w)).collect();
        let number_of = e.points.len() + k + 1;
        let at = assignments(&e.coordinates, &p.q);
        let motion = if steady {
            format!(" ({})", steady_part(&e.cyclic, &e.momenta, &family.velocities))
        } else if !family.multipliers.is_empty() {
            format!(" ({})", assignments(&e.constraints, &family.multipliers))
        } else {
            String::new()
        };
        let place = match &b.curve {
            Some(curve) => format!(
                "{} through {at}{motion}, along {} there",
                if curve.closed { "a closed curve" } else { "a curve" },
                directions.join(" and ")
            ),
            None if free.len() == 1 && b.tangent.len() == 1 => format!("{at}{motion} and any other {}", free[0]),
            None => format!(
                "{at}{motion} and every point from there along {} in ({})",
                directions.join(" and "),
                free.join(", ")
            ),
        };
        let _ = writeln!(
            out,
            "  {number_of}  {place}: {}{}",
            stability_word(p.stability),
            if omegas.is_empty() { String::new() } else { format!(", ω = {} rad/s", omegas.join(", ")) },
        );
    }
    if !e.constraints.is_empty() {
        let _ = writeln!(
            out,
            "{}: the {} at rest, holding each equilibrium by the constraint forces Gᵀλ (M q'' = F + Gᵀλ)",
            e.constraints.join(", "),
            if e.constraints.len() == 1 { "multiplier" } else { "multipliers" }
        );
    }
    if !e.singular.is_empty() {
        singular(out, e);
    }
}

/// The note on equilibria where the mass matrix is singular.
fn singular(out: &mut String, e: &EquilibriaReport) {
    let points: Vec<String> = e.singular.iter().map(|q| assignments(&e.coordinates, q)).collect();
    let _ = writeln!(
        out,
        "also at rest at {}, where the mass matrix is singular (a coordinate singularity): \
         its stability cannot be computed in these coordinates",
        points.join("; ")
    );
}

/// Text of a `modes` report.
fn modes(out: &mut String, m: &ModesReport) {
    let nm = &m.modes;
    let what = if m.cyclic.is_empty() { "equilibrium" } else { "steady motion" };
    let family = if m.on_family { ", a point of a continuum" } else { "" };
    let mut place = assignments(&m.coordinates, &nm.equilibrium);
    if !m.cyclic.is_empty() {
        place = format!("{place}; {}", steady_part(&m.cyclic, &m.momenta, &m.velocities));
    }
    let every = if m.full && !m.cyclic.is_empty() { ", every coordinate kept" } else { "" };
    let _ = writeln!(out, "normal modes about {what} {} ({place}){family}{every}:", m.number);
    if nm.modes.is_empty() && nm.real_modes.is_empty() {
        let _ = writeln!(out, "  none");
        return;
    }
    if !nm.modes.is_empty() {
        let damped = nm.modes.iter().any(|md| md.damping_rate != 0.0);
        let quadrature = nm.modes.iter().any(|md| md.quadrature.iter().any(|&x| x != 0.0));
        let mut header: Vec<String> = vec!["mode".into(), "ω (rad/s)".into(), "f (Hz)".into(), "period (s)".into()];
        if damped {
            header.push("decay rate (1/s)".into());
        }
        let names =
            if m.coordinates.len() == 1 { m.coordinates[0].clone() } else { format!("({})", m.coordinates.join(", ")) };
        header.push(format!("shape {names}"));
        if quadrature {
            header.push("quadrature".into());
        }
        let rows: Vec<Vec<String>> = nm
            .modes
            .iter()
            .enumerate()
            .map(|(i, md)| {
                let mut cells = vec![
                    format!("{}", i + 1),
                    number(md.omega),
                    number(md.frequency),
                    md.period.map_or("-".to_string(), number),
                ];
                if damped {
                    cells.push(number(md.damping_rate));
                }
                cells.push(tuple(&md.shape));
                if quadrature {
                    cells.push(tuple(&md.quadrature));
                }
                cells
            })
            .collect();
        table(out, &header, &rows);
    }
    // Degenerate families: consecutive modes with the same family index.
    let mut k = 0;
    while k < nm.modes.len() {
        let Some(family) = nm.modes[k].family else {
            k += 1;
            continue;
        };
        let end = (k..nm.modes.len()).find(|&j| nm.modes[j].family != Some(family)).unwrap_or(nm.modes.len());
        let members: Vec<String> = (k + 1..=end).map(|j| j.to_string()).collect();
        let zero = nm.modes[k].kind == ModeKind::ZeroFrequency;
        let _ = writeln!(
            out,
            "modes {} share {}: a degenerate family (every combination of their shapes is a mode; \
             the shapes shown are one basis)",
            members.join(", "),
            if zero { "ω = 0".to_string() } else { format!("ω = {}", number(nm.modes[k].omega)) }
        );
        k = end;
    }
    for (i, md) in nm.modes.iter().enumerate() {
        if md.kind == ModeKind::ZeroFrequency {
            let _ = writeln!(
                out,
                "mode {} has zero frequency: free motion A + B t along its shape (no restoring force, no period)",
                i + 1
            );
        }
    }
    for r in &nm.real_modes {
        let (kind, verb) = if r.exponent > 0.0 { ("unstable", "grows") } else { ("overdamped", "decays") };
        let _ = writeln!(
            out,
            "{kind} direction {}: {verb} as e^(λt) with λ = {} 1/s, without oscillating",
            tuple(&r.shape),
            number(r.exponent)
        );
    }
    amplitudes(out, m);
}

/// The initial state in the normal coordinates of the modes, when it is not the equilibrium.
fn amplitudes(out: &mut String, m: &ModesReport) {
    let d = &m.decomposition;
    if d.deviation.iter().chain(&d.velocity_deviation).all(|&x| x == 0.0) {
        return;
    }
    let natural = d.non_oscillating.is_empty() && m.modes.modes.iter().all(|mode| mode.damping_rate == 0.0);
    let law =
        if natural { "A cos(ωt − φ)" } else { "A e^(−γt) cos(ωt − φ) on the mode's largest component" };
    let _ = writeln!(out, "the initial state in normal coordinates (η(t) = {law}, or η + η' t at ω = 0):");
    let header: Vec<String> = ["mode", "η", "η'", "A", "φ (rad)"].iter().map(|h| h.to_string()).collect();
    let or_dash = |x: Option<f64>| x.map_or("-".to_string(), number);
    let rows: Vec<Vec<String>> = d
        .amplitudes
        .iter()
        .enumerate()
        .map(|(i, a)| {
            vec![format!("{}", i + 1), number(a.coordinate), number(a.velocity), or_dash(a.amplitude), or_dash(a.phase)]
        })
        .collect();
    table(out, &header, &rows);
    for (i, c) in d.non_oscillating.iter().enumerate() {
        let _ = writeln!(out, "  non-oscillating motion {}: coefficient {}", i + 1, number(*c));
    }
    let (q, v) = d.unexplained;
    if !d.complete() {
        let _ = writeln!(out, "  not carried by these modes: |δq| ≤ {}, |δq'| ≤ {}", number(q), number(v));
    }
}

/// Text of a `linearize` report.
fn linearize(out: &mut String, r: &LinearizeReport) {
    let mut place = assignments(&r.coordinates, &r.q);
    for (c, &v) in r.coordinates.iter().zip(&r.v).filter(|(_, v)| **v != 0.0) {
        place = format!("{place}, {c}' = {}", number(v));
    }
    let what = match r.about {
        LinearizedAbout::Equilibrium { number, .. } if r.cyclic.is_empty() => format!("equilibrium {number}"),
        LinearizedAbout::Equilibrium { number, .. } => format!("steady motion {number}"),
        LinearizedAbout::State => "the state".to_string(),
    };
    if r.state_space {
        linearized_flow(out, r, &what, &place);
        return;
    }
    let _ = writeln!(out, "linearized about {what} ({place}): M δq'' + (C + G) δq' + K δq = 0");
    if !r.residual.balanced() {
        let _ = writeln!(
            out,
            "warning: this is not a steady state: the forces do not balance (max |F| = {}, round-off would be \
             below {}): A is the Jacobian of the equations of motion there, not a small-oscillation problem",
            number(r.residual.largest),
            number(r.residual.tolerance)
        );
    }
    let mut labels = r.coordinates.clone();
    if let Some(z) = &r.directions {
        labels = (1..=z.first().map_or(0, |row| row.len())).map(|i| format!("a{i}")).collect();
        let _ = writeln!(out, "  on the constraint manifold: δq = Z a, the matrices are over a; Z =");
        matrix(out, &r.coordinates, &labels, z);
    }
    for (name, m, what) in [
        ("M", &r.mass, ""),
        ("K", &r.stiffness, ""),
        ("C", &r.damping, " (no damping)"),
        ("G", &r.gyroscopic, " (no gyroscopic terms)"),
    ] {
        if !what.is_empty() && m.iter().flatten().all(|&x| x == 0.0) {
            let _ = writeln!(out, "  {name} = 0{what}");
        } else {
            let _ = writeln!(out, "  {name} =");
            matrix(out, &labels, &labels, m);
        }
    }
    let mut states = labels.clone();
    states.extend(labels.iter().map(|l| format!("{l}'")));
    let _ = writeln!(out, "  A (first order: d/dt (δq, δq') = A (δq, δq'), over ({})) =", states.join(", "));
    matrix(out, &states, &states, &r.first_order);
    if !r.inputs.is_empty() {
        let _ = writeln!(out, "  F_u (generalized force per unit input: M δq'' + (C + G) δq' + K δq = F_u δu) =");
        matrix(out, &labels, &r.inputs, &r.input_forces);
        let _ = writeln!(out, "  B (d/dt (δq, δq') = A (δq, δq') + B δu) =");
        matrix(out, &states, &r.inputs, &r.input_matrix);
    }
    spectrum(out, r);
}

/// A moving state of a constrained model: A over a basis of the allowed
/// state space, its eigenvalues and ω².
fn linearized_flow(out: &mut String, r: &LinearizeReport, what: &str, place: &str) {
    let _ = writeln!(out, "linearized about {what} ({place}) in state space: d/dt δy = A δy, δy = (δq, δq')");
    if !r.residual.balanced() {
        let _ = writeln!(
            out,
            "warning: this is not a steady state: max |q''| = {}: A is the Jacobian of the motion there",
            number(r.residual.largest)
        );
    }
    let mut states = r.coordinates.clone();
    states.extend(r.coordinates.iter().map(|c| format!("{c}'")));
    let count = r.first_order.len();
    let directions: Vec<String> = (1..=count).map(|i| format!("a{i}")).collect();
    let _ = writeln!(
        out,
        "  the constraints (with velocities) leave {count} of the {} directions of (δq, δq'): δy = T a, T =",
        states.len()
    );
    matrix(out, &states, &directions, r.directions.as_deref().unwrap_or_default());
    let _ = writeln!(out, "  A (d/dt a = A a) =");
    matrix(out, &directions, &directions, &r.first_order);
    spectrum(out, r);
}

/// The eigenvalues of A with the stability class, ω² and λ.
fn spectrum(out: &mut String, r: &LinearizeReport) {
    let eigenvalues: Vec<String> = r
        .eigenvalues
        .iter()
        .filter(|(_, im)| *im >= 0.0)
        .map(|&(re, im)| match (re == 0.0, im == 0.0) {
            (_, true) => number(re),
            (true, false) => format!("±{}i", number(im)),
            (false, false) => format!("{} ± {}i", number(re), number(im)),
        })
        .collect();
    let _ = writeln!(out, "  eigenvalues of A: {} ({})", eigenvalues.join(", "), stability_word(r.stability));
    let from = if r.natural { "K a = ω² M a" } else { "the oscillating eigenvalue pairs of A" };
    let squares: Vec<String> = r.omega_squared.iter().map(|&x| number(x)).collect();
    let _ = writeln!(
        out,
        "  ω² (rad²/s², from {from}): {}",
        if squares.is_empty() { "none".into() } else { squares.join(", ") }
    );
    if let Some(scale) = &r.scale {
        let lambda: Vec<String> = r.lambda.iter().map(|&x| number(x)).collect();
        let _ = writeln!(out, "  λ = ω² / ({}): {}", scale_text(scale), lambda.join(", "));
    }
}

/// `g/l`, `k/m`, `g*m^2/l^3`, `1/m`.
fn scale_text(powers: &[(String, i32)]) -> String {
    let side = |positive: bool| {
        let factors: Vec<String> = powers
            .iter()
            .filter(|(_, p)| (*p > 0) == positive)
            .map(|(n, p)| if p.abs() == 1 { n.clone() } else { format!("{n}^{}", p.abs()) })
            .collect();
        factors.join("*")
    };
    let (top, bottom) = (side(true), side(false));
    let top = if top.is_empty() { "1".to_string() } else { top };
    if bottom.is_empty() {
        top
    } else if bottom.contains('*') {
        format!("{top}/({bottom})")
    } else {
        format!("{top}/{bottom}")
    }
}

/// A matrix with its rows and columns labelled.
fn matrix(out: &mut String, rows: &[String], columns: &[String], m: &[Vec<f64>]) {
    let mut header = vec![String::new()];
    header.extend(columns.iter().cloned());
    let body: Vec<Vec<String>> = rows
        .iter()
        .zip(m)
        .map(|(label, row)| std::iter::once(label.clone()).chain(row.iter().map(|&x| number(x))).collect())
        .collect();
    table(out, &header, &body);
}

/// What model statements defined: `defined parameter m, coordinate x`.
pub fn defined(what: &[Definition]) -> String {
    let names: Vec<String> = what
        .iter()
        .map(|d| match d {
            Definition::Parameter(n) => format!("parameter {n}"),
            Definition::Coordinate(n) => format!("coordinate {n}"),
            Definition::Let(n) => format!("let {n}"),
            Definition::Function(n) => format!("fn {n}"),
            Definition::Kinetic => "T".into(),
            Definition::Potential => "V".into(),
            Definition::Lagrangian => "L".into(),
            Definition::Particle(n) => format!("particle {n}"),
            Definition::InitialState => "initial state".into(),
            Definition::Body(n) => format!("body {n}"),
            Definition::Constraint(Some(n)) => format!("constraint {n}"),
            Definition::Constraint(None) => "constraint".into(),
            Definition::Statement => "statement".into(),
        })
        .collect();
    format!("defined {}", names.join(", "))
}

/// A warning of a run, in words.
pub fn warning(w: &Warning) -> String {
    match w {
        Warning::MovedOntoConstraints(changes) => {
            let moved: Vec<String> =
                changes.iter().map(|(name, old, new)| format!("{name} {} → {}", number(*old), precise(*new))).collect();
            format!("the initial state did not satisfy the constraints and was moved onto them: {}", moved.join(", "))
        }
        Warning::LeftDomain { coordinate, domain, t, value } => format!(
            "{coordinate} left its domain ({}) at t = {} ({coordinate} = {}): the model may mean nothing there",
            domain_text(coordinate, domain),
            number(*t),
            number(*value)
        ),
    }
}

/// A value with enough digits to be reused in `init`.
fn precise(x: f64) -> String {
    let s = format!("{x:.10}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// What a written file holds, in words.
pub fn written(content: &Written) -> String {
    match content {
        Written::Trajectory { samples } => format!("{samples} samples"),
        Written::SectionPoints { points } => format!("{points} points of the section"),
        Written::SectionFigure { points } => format!("Poincaré section, {points} points"),
        Written::SectionOverlay { orbits, points, skipped, energy, max_deviation, interrupted } => format!(
            "Poincaré sections of {orbits} orbit{} at h = {} ({points} points, max |h − E| = {:.1e}; {skipped} \
             grid point{} outside the energy surface skipped){}",
            if *orbits == 1 { "" } else { "s" },
            number(*energy),
            max_deviation,
            if *skipped == 1 { "" } else { "s" },
            if *interrupted { ", interrupted" } else { "" }
        ),
        Written::Convergence { exponents, points } => {
            format!(
                "convergence of {exponents} Lyapunov exponent{}, {points} points",
                if *exponents == 1 { "" } else { "s" }
            )
        }
        Written::SweepRows { rows } => format!("{rows} rows"),
        Written::Series { title, points } => format!("plot of {title}, {points} points"),
        Written::PhasePath { coordinate, points } => format!("phase portrait of {coordinate}, {points} points"),
        Written::EnergyLevels { separatrix_levels, equilibria } => format!(
            "level sets of h, {separatrix_levels} separatrix level{}, {equilibria} equilibri{}",
            if *separatrix_levels == 1 { "" } else { "s" },
            if *equilibria == 1 { "um" } else { "a" }
        ),
        Written::Family { coordinate, count } => {
            format!("phase portrait of {coordinate} with {count} nearby trajectories")
        }
        Written::Potential(curve) => {
            let q = &curve.coordinate;
            let label = curve.kind.symbol();
            let momenta: Vec<String> = curve.momenta.iter().map(|(c, p)| format!("p_{c} = {}", short(*p))).collect();
            let list = |kind: StationaryKind| {
                let at: Vec<String> = curve.stationary.iter().filter(|s| s.kind == kind).map(|s| short(s.q)).collect();
                (!at.is_empty()).then(|| format!("{} at {q} = {}", stationary_word(kind), at.join(", ")))
            };
            let found: Vec<String> = [StationaryKind::Minimum, StationaryKind::Maximum, StationaryKind::Inflection]
                .into_iter()
                .filter_map(list)
                .collect();
            let mut what = format!("{label} along {q}");
            if !momenta.is_empty() {
                what += &format!(" with {}", momenta.join(", "));
            }
            if found.is_empty() {
                what += ", no stationary point";
            } else {
                what += &format!("; {}", found.join("; "));
            }
            what
        }
        Written::ModeShapes { drawn, not_drawn } => {
            let mut what = format!("{drawn} mode shape{}", if *drawn == 1 { "" } else { "s" });
            if *not_drawn > 0 {
                what += &format!(", {not_drawn} non-oscillating direction(s) not drawn");
            }
            what
        }
        Written::Animation { frames, fps, from, to } => format!(
            "animation, {frames} frames at {} fps, t = {} to {} s",
            significant(*fps, 3),
            significant(*from, 4),
            significant(*to, 4)
        ),
    }
}

/// Lyapunov exponents: the value, the run, and the estimate at times 1, 2, 5, 10, … intervals.
fn lyapunov_text(out: &mut String, l: &LyapunovReport) {
    let values: Vec<String> = l.exponents.iter().map(|&x| crate::syntax::diagnostic::format_number(x)).collect();
    let what = if l.exponents.len() == 1 { "largest Lyapunov exponent λ₁" } else { "Lyapunov spectrum λ" };
    let _ = writeln!(out, "{what} = {} (per unit time) over t = 0 → {}", values.join(", "), number(l.run.t));
    let every = format!("tangent vectors re-orthonormalised every {}", number(l.interval));
    let _ = writeln!(out, "  {}", run_text(&l.run, &every));
    if l.exponents.len() > 1 && l.conservative {
        let sum: f64 = l.exponents.iter().sum();
        let _ = writeln!(
            out,
            "  sum = {sum:.1e} (a conservative flow keeps dq dp: the sum is ln(det M(q₀)/det M(q(t)))/t, 0 for constant M)"
        );
    }
    if l.run.stopped_early() {
        let _ =
            writeln!(out, "  the run stopped early: {}; the estimate is that of t = {}", l.run.stop, number(l.run.t));
    }
    let _ = writeln!(out, "  convergence (t: estimate):");
    let shown = (0..10).flat_map(|p| [1, 2, 5].map(|m| m * 10usize.pow(p))).take_while(|&i| i <= l.history.len());
    for (t, estimate) in shown.map(|i| &l.history[i - 1]) {
        let values: Vec<String> = estimate.iter().map(|&x| number(x)).collect();
        let _ = writeln!(out, "    {:>12}: {}", number(*t), values.join(", "));
    }
}

/// `fictitious`: each coordinate's generalized fictitious forces, by kind.
fn fictitious_text(out: &mut String, f: &crate::engine::report::FictitiousReport) {
    if f.frames.is_empty() {
        let _ = writeln!(out, "no moving frame: the model is written in an inertial frame");
        return;
    }
    let _ = writeln!(out, "generalized fictitious forces (frame {}):", f.frames.join(", "));
    let width = f.rows.iter().map(|r| r.coord.len()).max().unwrap_or(0);
    let mut last = "";
    for r in &f.rows {
        let coord = if r.coord == last { String::new() } else { format!("{}:", r.coord) };
        let _ = writeln!(out, "  {coord:w$}  {:13}  {}", r.kind.name(), r.expr, w = width + 1);
        last = &r.coord;
    }
    if f.rows.is_empty() {
        let _ = writeln!(out, "  none: nothing moves relative to the frames");
    }
}

/// The run behind a report: `dop853 (rtol …, atol …), WHAT: N steps, M right-hand sides`.
fn run_text(r: &RunSummary, what: &str) -> String {
    format!(
        "{} (rtol {:e}, atol {:e}), {what}: {} steps, {} right-hand sides",
        r.method.name(),
        r.rtol,
        r.atol,
        r.steps,
        r.rhs_evals
    )
}

/// A Poincaré section: how it was found, the energy on it, and its first points.
fn section_text(out: &mut String, s: &SectionReport, axes: &[String]) {
    let count = s.points.len();
    let points = format!("{count} point{}", if count == 1 { "" } else { "s" });
    let surface = event_name(&s.label, s.direction);
    let _ = writeln!(out, "Poincaré section {surface}: {points} in t = 0 → {}", number(s.run.t));
    let _ = writeln!(out, "  {}", run_text(&s.run, "events located on the dense output"));
    if let Some(e) = s.energy {
        let h = crate::syntax::diagnostic::format_number(e.initial);
        let deviation = format!(" (max |h − h₀| = {:.1e} over the points)", e.max_deviation);
        let _ = writeln!(out, "  energy h = {h} on the section{}", if count > 0 { deviation.as_str() } else { "" });
    }
    let ending = match (&s.run.stop, s.asked) {
        (StopReason::Event { .. }, Some(n)) => format!("stopped at point {n}, as asked"),
        (StopReason::Reached, Some(n)) if count < n => format!(
            "only {count} of the {n} points asked for by t = {} (the time cap: 1000 times the run's final time)",
            number(s.run.t_end)
        ),
        (StopReason::Interrupted { t }, _) => {
            format!("interrupted at t = {}: the points found before are kept", number(*t))
        }
        (stop, _) if s.run.stopped_early() => {
            format!("the run stopped early: {stop}; the points found before are kept")
        }
        _ => String::new(),
    };
    if !ending.is_empty() {
        let _ = writeln!(out, "  {ending}");
    }
    let header: Vec<String> =
        ["t"].iter().map(|t| t.to_string()).chain(s.state_names.iter().chain(axes).cloned()).collect();
    let rows: Vec<Vec<String>> = s
        .points
        .iter()
        .take(MAX_LISTED_CROSSINGS)
        .map(|p| [&[p.t][..], &p.state, &p.values].concat().into_iter().map(number).collect())
        .collect();
    let width = rows.iter().flatten().chain(&header).map(|c| c.chars().count()).max().unwrap_or(0);
    for row in (count > 0).then_some(&header).into_iter().chain(&rows) {
        let _ = writeln!(out, "  {}", row.iter().map(|c| format!("{c:>width$}")).collect::<Vec<_>>().join("  "));
    }
    if count > MAX_LISTED_CROSSINGS {
        let more = count - MAX_LISTED_CROSSINGS;
        let _ = writeln!(out, "  … {more} more (all of them with --json, or `to \"points.csv\"`)");
    }
}

/// The most crossings of one event listed in text (JSON lists them all).
const MAX_LISTED_CROSSINGS: usize = 20;

/// An event as written, with its direction: `y = 0 (falling)`.
fn event_name(label: &str, direction: Direction) -> String {
    match direction {
        Direction::Rising => format!("{label} (rising)"),
        Direction::Falling => format!("{label} (falling)"),
        Direction::Either => label.to_string(),
    }
}

/// A run's events: where it stopped at one, and the crossings of each.
fn events_text(out: &mut String, s: &SimReport) {
    if let StopReason::Event { t, event } = s.stop {
        let label = s.events.get(event).map_or_else(String::new, |e| event_name(&e.label, e.direction));
        let _ = writeln!(out, "  stopped at the event {label} at t = {}", crate::syntax::diagnostic::format_number(t));
    }
    for (k, event) in s.events.iter().enumerate().filter(|(_, e)| !e.terminal) {
        let crossings: Vec<&CrossingReport> = s.crossings.iter().filter(|c| c.event == k).collect();
        let count = crossings.len();
        let _ = writeln!(
            out,
            "  {}: {count} crossing{}",
            event_name(&event.label, event.direction),
            if count == 1 { "" } else { "s" }
        );
        for c in crossings.iter().take(MAX_LISTED_CROSSINGS) {
            let state: Vec<String> =
                s.state.iter().zip(&c.state).map(|((name, _), v)| format!("{name} = {}", number(*v))).collect();
            let _ = writeln!(
                out,
                "    t = {} {}  {}",
                crate::syntax::diagnostic::format_number(c.t),
                if c.rising { "rising " } else { "falling" },
                state.join(", ")
            );
        }
        if count > MAX_LISTED_CROSSINGS {
            let _ = writeln!(out, "    … {} more (all of them with --json)", count - MAX_LISTED_CROSSINGS);
        }
    }
}

/// Why a command's run stopped before it was done, and what is kept, when
/// it did: a simulation, a section, an overlay of sections, the exponents. The report is
/// shown, then the command fails with this.
pub fn stopped_early(report: &Report) -> Option<(String, &'static str)> {
    match report {
        Report::Simulation(s) if s.stopped_early() => {
            Some((stop_failure(s), "the trajectory up to that point is kept: `export` writes it, `plot` shows it"))
        }
        Report::Section { section, .. } if section.run.stopped_early() => {
            let last = section.points.last().map(|p| p.state.clone()).unwrap_or_default();
            let state: Vec<(String, f64)> = section.state_names.iter().cloned().zip(last).collect();
            let message = stop_message(&section.run.stop, &state, &[]).unwrap_or_default();
            Some((message, "the points found before are kept (and written, with `to`)"))
        }
        Report::Lyapunov(l) if l.run.stopped_early() => {
            let message = stop_message(&l.run.stop, &l.state, &[]).unwrap_or_default();
            Some((message, "the estimate of the intervals finished is shown"))
        }
        Report::Wrote { content: Written::SectionOverlay { orbits, interrupted: true, .. }, .. } => {
            Some((format!("interrupted after {orbits} orbits"), "the orbits finished are drawn"))
        }
        _ => None,
    }
}

/// Why a run stopped early, in physics words naming the quantity at fault
/// and the time reached (the message of the failed command).
pub fn stop_failure(s: &SimReport) -> String {
    stop_message(&s.stop, &s.state, &s.initial_state).unwrap_or_default()
}

/// Why a run stopped early; `None` when it reached the final time.
pub fn stop_message(stop: &StopReason, state: &[(String, f64)], y0: &[f64]) -> Option<String> {
    let name = |i: usize| state.get(i).map_or_else(|| format!("component {i}"), |(n, _)| n.clone());
    Some(match stop {
        StopReason::Reached | StopReason::Event { .. } => return None,
        StopReason::NonFinite { t, component } => format!(
            "`{}` became infinite or undefined in the step after t = {} (the equations of motion are singular there)",
            name(*component),
            time_text(*t)
        ),
        StopReason::StepSizeTooSmall { t, h } => {
            // The component that grew most from its initial size.
            let growth = |i: usize| state[i].1.abs() / (1.0 + y0.get(i).map_or(0.0, |v| v.abs()));
            match (0..state.len()).max_by(|&a, &b| growth(a).total_cmp(&growth(b))) {
                Some(i) if growth(i) > 1e3 => format!(
                    "the motion blows up near t = {}: `{}` has grown to {:.3e} and the step size fell to {h:.1e}",
                    time_text(*t),
                    name(i),
                    state[i].1
                ),
                _ => format!(
                    "the step size fell to {h:.1e} at t = {}: the equations of motion are singular there, \
                     or too stiff for an explicit method",
                    time_text(*t)
                ),
            }
        }
        StopReason::RhsFailed { t, message } => format!("{message} (in the step after t = {})", time_text(*t)),
        StopReason::Undetermined { at, message, .. } => {
            let values: Vec<String> =
                at.state.iter().enumerate().map(|(i, v)| format!("{} = {}", name(i), number(*v))).collect();
            format!("{message}, at t = {} where {}", time_text(at.t), values.join(", "))
        }
        StopReason::Interrupted { t } => format!("interrupted at t = {}", time_text(*t)),
        StopReason::TooManySteps { t } => format!(
            "the run took too many steps and stopped at t = {} (the motion may be very fast or singular there)",
            time_text(*t)
        ),
        StopReason::NotConverged { t, iterations } => format!(
            "the implicit stage equations did not converge in {iterations} iterations in the step after t = {} \
             (use a smaller `dt`, or `method dop853`)",
            time_text(*t)
        ),
    })
}

/// A time for messages: six decimals in the usual range, else scientific.
fn time_text(t: f64) -> String {
    if t == 0.0 || (1e-3..1e6).contains(&t.abs()) { format!("{t:.6}") } else { format!("{t:.6e}") }
}

/// The stable code of a stop reason (JSON `"stopped": {"code": …}`).
pub fn stop_code(stop: &StopReason) -> &'static str {
    match stop {
        StopReason::Reached => "reached",
        StopReason::NonFinite { .. } => "non-finite",
        StopReason::StepSizeTooSmall { .. } => "step-size-too-small",
        StopReason::RhsFailed { .. } => "equations-failed",
        StopReason::Undetermined { at, .. } => {
            if at.solutions == 0 {
                "no-solution"
            } else {
                "not-unique"
            }
        }
        StopReason::Interrupted { .. } => "interrupted",
        StopReason::TooManySteps { .. } => "too-many-steps",
        StopReason::NotConverged { .. } => "not-converged",
        StopReason::Event { .. } => "event",
    }
}

/// `r in 0..inf`, as the model would write it.
fn domain_text(name: &str, d: &Domain) -> String {
    let end = |x: f64| match x {
        f64::INFINITY => "inf".to_string(),
        f64::NEG_INFINITY => "-inf".to_string(),
        x => number(x),
    };
    format!("{name} in {}..{}", end(d.lo), end(d.hi))
}
