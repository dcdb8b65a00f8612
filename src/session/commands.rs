//! Executing commands (SPEC §4) against a session.

use nalgebra::{DMatrix, DVector};

use crate::derive::System;
use crate::model::Value;
use crate::symbolic::{ExprArena, ExprId, SymbolId};
use crate::syntax::ast::{Command, CommandKind};
use crate::syntax::diagnostic::Diagnostic;

use super::Session;
use super::report::{ConservedReport, ConstraintReport, EomReport, EomRow, MomentumRow, Report};

/// Runs one command.
pub fn execute(session: &mut Session, cmd: &Command) -> Result<Report, Diagnostic> {
    if let (None, Some(reason)) = (session.system(), session.incomplete()) {
        return Err(incomplete_model(cmd, reason));
    }
    match &cmd.kind {
        CommandKind::Set(assigns) => return set(session, assigns, cmd),
        CommandKind::Print(e) => return print(session, e),
        CommandKind::Simulate(s) => return session.simulate_command(s, cmd),
        CommandKind::Export { file, exprs } => return session.export(file, exprs),
        CommandKind::Hamiltonian => return session.hamiltonian_command(cmd.span),
        CommandKind::Equilibria { ranges, momenta } => return session.equilibria_command(ranges, momenta, cmd),
        CommandKind::Modes(number) => return session.modes_command(number, cmd),
        CommandKind::Plot { kind, to } => return session.plot_command(kind, to, cmd),
        CommandKind::Animate { file, fps, duration } => {
            return session.animate_command(file, fps.as_ref(), duration.as_ref(), cmd);
        }
        _ => {}
    }
    let params = session.parameter_values();
    let Some(system) = session.system_mut() else {
        return Err(Diagnostic::error(cmd.span, "no model is loaded")
            .with_hint("declare coordinates and a Lagrangian first, or `:load FILE`"));
    };
    match &cmd.kind {
        CommandKind::Eom => Ok(Report::Eom(eom(system, &params))),
        CommandKind::Lagrangian => {
            let l = system.model.arena.simplify(system.model.lagrangian);
            Ok(Report::Lagrangian { text: system.model.arena.to_text(l), latex: system.model.arena.to_latex(l) })
        }
        CommandKind::Momenta => Ok(Report::Momenta(momenta(system))),
        CommandKind::Conserved => Ok(Report::Conserved(conserved(system))),
        CommandKind::Set(_)
        | CommandKind::Print(_)
        | CommandKind::Simulate(_)
        | CommandKind::Export { .. }
        | CommandKind::Hamiltonian
        | CommandKind::Equilibria { .. }
        | CommandKind::Modes(_)
        | CommandKind::Plot { .. }
        | CommandKind::Animate { .. } => {
            Err(Diagnostic::error(cmd.span, "internal error: command dispatched twice (a bug in mech)"))
        }
    }
}

/// The error for a command given while the model typed so far is not
/// complete: what is missing, and the hints of the model stage.
fn incomplete_model(cmd: &Command, reason: &crate::syntax::diagnostic::Diagnostics) -> Diagnostic {
    let first = reason.0.first();
    let what = first.map_or("it is not finished", |d| d.message.as_str());
    let mut d = Diagnostic::error(cmd.span, format!("the model is not complete yet: {what}"));
    for hint in first.map(|d| d.hints.clone()).unwrap_or_default() {
        d = d.with_hint(hint);
    }
    d
}

/// Simplified text of an expression.
fn text(arena: &mut ExprArena, e: ExprId) -> String {
    let s = arena.simplify(e);
    arena.to_text(s)
}

/// The `eom` report: rows Σ_b M_ab q_b'' = F_a (+ Σ_k G_ka λ_k with
/// constraints, which are listed as rows of G q'' = γ), solved for n ≤ 2
/// when unconstrained.
pub fn eom(system: &mut System, params: &[f64]) -> EomReport {
    let n = system.n_coords();
    let accelerations: Vec<SymbolId> = system.model.coords.iter().map(|c| c.acceleration).collect();
    let solved = if system.constraints.is_empty() { solved_accelerations(system) } else { None };
    let arena = &mut system.model.arena;
    let mut rows = Vec::with_capacity(n);
    for a in 0..n {
        let terms: Vec<ExprId> = (0..n)
            .map(|b| {
                let qdd = arena.sym(accelerations[b]);
                arena.mul2(system.mass_matrix[a * n + b], qdd)
            })
            .collect();
        let lhs = arena.add(&terms);
        let lhs = arena.simplify(lhs);
        let mut forces = vec![system.forcing[a]];
        for c in &system.constraints {
            let lambda = arena.sym(c.multiplier);
            forces.push(arena.mul2(c.row[a], lambda));
        }
        let rhs = arena.add(&forces);
        let rhs = arena.simplify(rhs);
        rows.push(EomRow {
            coord: system.model.coords[a].name.clone(),
            lhs: arena.to_text(lhs),
            rhs: arena.to_text(rhs),
            latex: format!("{} = {}", arena.to_latex(lhs), arena.to_latex(rhs)),
            solved: solved.as_ref().map(|s| arena.to_text(s[a])),
        });
    }
    let mass_matrix = (0..n).map(|a| (0..n).map(|b| text(arena, system.mass_matrix[a * n + b])).collect()).collect();
    let forcing = system.forcing.iter().map(|&f| text(arena, f)).collect();
    EomReport {
        coordinates: system.model.coords.iter().map(|c| c.name.clone()).collect(),
        parameters: system.model.params.iter().map(|p| p.name.clone()).zip(params.iter().copied()).collect(),
        rows,
        mass_matrix,
        forcing,
        constraints: system
            .constraints
            .iter()
            .map(|c| ConstraintReport {
                name: c.name.clone(),
                kind: match c.kind {
                    crate::derive::ConstraintKind::Holonomic => "holonomic",
                    crate::derive::ConstraintKind::Velocity => "velocity",
                },
                function: text(arena, c.function),
                row: c.row.iter().map(|&g| text(arena, g)).collect(),
                gamma: text(arena, c.gamma),
            })
            .collect(),
        cyclic: cyclic_names(system),
        autonomous: system.autonomous,
    }
}

fn cyclic_names(system: &System) -> Vec<String> {
    system.model.coords.iter().zip(&system.cyclic).filter(|(_, c)| **c).map(|(c, _)| c.name.clone()).collect()
}

/// q'' solved by Cramer's rule for one or two coordinates (printing only:
/// the integrators never invert M symbolically).
fn solved_accelerations(system: &mut System) -> Option<Vec<ExprId>> {
    let n = system.n_coords();
    let m = system.mass_matrix.clone();
    let f = system.forcing.clone();
    let ar = &mut system.model.arena;
    let solved = match n {
        1 => vec![ar.div(f[0], m[0])],
        2 => {
            let p = ar.mul2(m[0], m[3]);
            let q = ar.mul2(m[1], m[2]);
            let det = ar.sub(p, q);
            let det = ar.expand(det);
            let det = ar.factor_terms(det);
            let a1 = ar.mul2(f[0], m[3]);
            let b1 = ar.mul2(m[1], f[1]);
            let n1 = ar.sub(a1, b1);
            let a2 = ar.mul2(m[0], f[1]);
            let b2 = ar.mul2(m[2], f[0]);
            let n2 = ar.sub(a2, b2);
            let n1 = ar.expand(n1);
            let n2 = ar.expand(n2);
            let (n1, n2) = (ar.factor_terms(n1), ar.factor_terms(n2));
            return Some(vec![ar.div(n1, det), ar.div(n2, det)]);
        }
        _ => return None,
    };
    Some(solved.into_iter().map(|e| ar.simplify(e)).collect())
}

fn momenta(system: &mut System) -> Vec<MomentumRow> {
    let n = system.n_coords();
    (0..n)
        .map(|a| MomentumRow {
            coord: system.model.coords[a].name.clone(),
            expr: text(&mut system.model.arena, system.momenta[a]),
            conserved: system.cyclic[a],
        })
        .collect()
}

fn conserved(system: &mut System) -> ConservedReport {
    let reason = if system.energy_conserved {
        None
    } else if !system.autonomous {
        Some("L depends on t explicitly".to_string())
    } else {
        Some("forces or dissipation do work on the system".to_string())
    };
    let energy = text(&mut system.model.arena, system.energy);
    ConservedReport {
        energy,
        energy_conserved: system.energy_conserved,
        reason,
        momenta: momenta(system).into_iter().filter(|m| m.conserved).collect(),
    }
}

fn set(session: &mut Session, assigns: &[crate::syntax::ast::Assign], cmd: &Command) -> Result<Report, Diagnostic> {
    let mut done = Vec::new();
    for a in assigns {
        let params = session.parameter_values();
        let system = session.system_mut().ok_or_else(|| Diagnostic::error(cmd.span, "no model is loaded"))?;
        let value = system.model.lower_expression(&a.value).map_err(|e| e.to_diagnostic())?;
        let Value::Scalar(e) = value else {
            return Err(Diagnostic::error(a.value.span, "expected a scalar value"));
        };
        let dynamic: Vec<SymbolId> = std::iter::once(system.model.time)
            .chain(system.model.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]))
            .collect();
        if system.model.arena.depends_on_any(e, &dynamic) {
            return Err(Diagnostic::error(a.value.span, "a value given with `set` must be a constant"));
        }
        let v = system.model.eval_constant(e, &params);
        if !v.is_finite() {
            return Err(Diagnostic::error(a.value.span, format!("the value is not a finite number ({v})")));
        }
        let name = &a.name.name;
        if !a.velocity && system.model.param_index(name).is_some() {
            session.param_overrides_mut().insert(name.clone(), v);
            done.push((name.clone(), v));
        } else if system.model.coord_index(name).is_some() {
            session.init_overrides_mut().insert((name.clone(), a.velocity), v);
            done.push((if a.velocity { format!("{name}'") } else { name.clone() }, v));
        } else {
            return Err(Diagnostic::error(a.name.span, format!("`{name}` is neither a parameter nor a coordinate"))
                .with_hint("`set` changes parameters (`set g = 1.62`) and initial values (`set theta' = 0`)"));
        }
    }
    Ok(Report::Set(done))
}

/// `print expr`: the simplified expression and its value at the current
/// state (moved onto the constraints, with its multipliers, when the model
/// has constraints).
fn print(session: &mut Session, e: &crate::syntax::ast::Expr) -> Result<Report, Diagnostic> {
    let params = session.parameter_values();
    let constrained = session.system().is_some_and(|s| !s.constraints.is_empty());
    let (state, dynamics) = if constrained {
        match session.consistent_initial_state() {
            Ok((y, _)) => {
                let dynamics = session.constrained_dynamics(&y);
                let n = y.len() / 2;
                (Some((y[..n].to_vec(), y[n..].to_vec())), dynamics)
            }
            Err(_) => (None, None),
        }
    } else {
        (session.initial_state(), None)
    };
    // Without the constraint forces the accelerations of a constrained model are unknown.
    let state = if constrained && dynamics.is_none() { None } else { state };
    let momenta = session.hamiltonian.as_ref().map_or_else(Vec::new, |h| h.momenta.clone());
    let system = session.system_mut().ok_or_else(|| Diagnostic::error(e.span, "no model is loaded"))?;
    let value = system.model.lower_expression(e).map_err(|err| err.to_diagnostic())?;
    let comps = value.components();
    let exprs: Vec<String> = comps.iter().map(|&c| text(&mut system.model.arena, c)).collect();
    let values = state.map(|(q, v)| {
        let mut point = StatePoint::new(system, &params, &q, &v, dynamics.as_ref());
        point.add_momenta(system, &momenta);
        comps.iter().map(|&c| point.value(system, c)).collect::<Vec<f64>>()
    });
    let value = values.filter(|vs| vs.iter().all(|x| x.is_finite()));
    Ok(Report::Print { expr: exprs, value })
}

/// Values of every symbol at one state, accelerations included (from M q'' = F,
/// or given with the multipliers for a constrained system).
struct StatePoint {
    values: std::collections::HashMap<SymbolId, f64>,
}

impl StatePoint {
    fn new(
        system: &System,
        params: &[f64],
        q: &[f64],
        v: &[f64],
        dynamics: Option<&(Vec<f64>, Vec<f64>)>,
    ) -> StatePoint {
        let model = &system.model;
        let mut values = std::collections::HashMap::new();
        values.insert(model.time, 0.0);
        for (p, &x) in model.params.iter().zip(params) {
            values.insert(p.symbol, x);
        }
        for (i, c) in model.coords.iter().enumerate() {
            values.insert(c.q, q[i]);
            values.insert(c.velocity, v[i]);
        }
        if let Some((acc, lambda)) = dynamics {
            for (c, &a) in model.coords.iter().zip(acc) {
                values.insert(c.acceleration, a);
            }
            for (c, &l) in system.constraints.iter().zip(lambda) {
                values.insert(c.multiplier, l);
            }
            return StatePoint { values };
        }
        let n = model.coords.len();
        let lookup = |vals: &std::collections::HashMap<SymbolId, f64>, s| vals.get(&s).copied().unwrap_or(f64::NAN);
        let m = crate::symbolic::eval::eval_many(&model.arena, &system.mass_matrix, &mut |s| lookup(&values, s));
        let f = crate::symbolic::eval::eval_many(&model.arena, &system.forcing, &mut |s| lookup(&values, s));
        let acc = DMatrix::from_row_slice(n, n, &m).lu().solve(&DVector::from_vec(f));
        for (i, c) in model.coords.iter().enumerate() {
            values.insert(c.acceleration, acc.as_ref().map_or(f64::NAN, |a| a[i]));
        }
        StatePoint { values }
    }

    /// Gives the momentum symbols `p_q` their values p = ∂L/∂q' at this state.
    fn add_momenta(&mut self, system: &System, momenta: &[SymbolId]) {
        for (&p, &expr) in momenta.iter().zip(&system.momenta) {
            let v = self.value(system, expr);
            self.values.insert(p, v);
        }
    }

    fn value(&self, system: &System, e: ExprId) -> f64 {
        crate::symbolic::eval::eval(&system.model.arena, e, &mut |s| self.values.get(&s).copied().unwrap_or(f64::NAN))
    }
}
