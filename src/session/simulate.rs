//! `simulate` and `export`: compile on first use, integrate from the
//! initial state (moved onto the constraints first, with a warning, when the
//! model has them), keep the trajectory (also when the run fails), write CSV
//! (state, multipliers, requested expressions).

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use crate::derive::System;
use crate::numeric::ode::{Method, Options, StopReason};
use crate::simulation::constrained::ProjectionError;
use crate::simulation::{
    CanonicalRhs, CompiledSystem, ConstrainedRhs, MechanicalRhs, Simulation, StateVariables, simulate,
};
use crate::symbolic::SymbolId;
use crate::syntax::ast::{self, Command, Expr};
use crate::syntax::diagnostic::Diagnostic;

use super::Session;
use super::report::{Report, SimReport, Timing};

/// The hint for `simulate … canonical` and `hamiltonian` on a constrained model.
pub(crate) const CANONICAL_HINT: &str =
    "`simulate T` without `canonical` integrates the constrained equations and reports the multipliers";

/// Integration settings of one run, as given or defaulted.
#[derive(Clone, Debug)]
pub struct RunSettings {
    /// Final time.
    pub t_end: f64,
    /// Output sampling interval.
    pub dt: Option<f64>,
    /// Integrator.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

/// The integrator for a method named in the language.
pub fn method_of(m: ast::Method) -> Method {
    match m {
        ast::Method::Dop853 => Method::Dop853,
        ast::Method::Rk45 => Method::Dopri5,
        ast::Method::Rk4 => Method::Rk4,
        ast::Method::Verlet => Method::Verlet,
        ast::Method::Gauss4 => Method::Gauss4,
    }
}

impl Session {
    /// Evaluates a constant command argument (`simulate 10`, `dt 0.01`).
    pub(crate) fn constant(&mut self, e: &Expr, what: &str) -> Result<f64, Diagnostic> {
        let params = self.parameter_values();
        let system = self.system_mut().ok_or_else(|| Diagnostic::error(e.span, "no model is loaded"))?;
        let v = system.model.lower_expression(e).map_err(|err| err.to_diagnostic())?;
        let s = v.as_scalar().ok_or_else(|| Diagnostic::error(e.span, format!("{what} must be a number")))?;
        let x = system.model.eval_constant(s, &params);
        if !x.is_finite() {
            return Err(Diagnostic::error(e.span, format!("{what} must be a finite constant")));
        }
        Ok(x)
    }

    /// The compiled kernels, compiled on first use after the model changed,
    /// with the current parameter values.
    pub fn compiled(&mut self) -> Result<&CompiledSystem, Diagnostic> {
        let params = self.parameter_values();
        if self.compiled.is_none() {
            let start = Instant::now();
            let system = self.system.as_mut().ok_or_else(|| Diagnostic::error_unlocated("no model is loaded"))?;
            let c = CompiledSystem::compile(system, params.clone())
                .map_err(|e| Diagnostic::error_unlocated(e.to_string()))?;
            self.timing.compile = start.elapsed().as_secs_f64();
            self.compiled = Some(c);
        }
        let c = self.compiled.as_mut().ok_or_else(|| Diagnostic::error_unlocated("no model is loaded"))?;
        c.params = params;
        Ok(c)
    }

    /// Runs `simulate` with explicit settings (also used by `mech simulate`).
    pub fn run_simulation(
        &mut self,
        settings: &RunSettings,
        span: Option<crate::syntax::span::Span>,
    ) -> Result<Report, Diagnostic> {
        let located = |msg: String| match span {
            Some(s) => Diagnostic::error(s, msg),
            None => Diagnostic::error_unlocated(msg),
        };
        if self.system.is_none() {
            return Err(located("no model is loaded".into()));
        }
        let (y0, warnings) = self.consistent_initial_state()?;
        let mut options = Options::new(0.0, settings.t_end).with_tolerances(settings.rtol, settings.atol);
        if let Some(dt) = settings.dt {
            options = options.with_dt(dt);
        }
        let reused = self.compiled.is_some();
        self.compiled()?;
        let mut timing = self.timing.clone();
        if reused {
            // No time went into compiling for this run.
            timing.compile = 0.0;
        }
        let compiled = self.compiled.as_ref().ok_or_else(|| located("no model is loaded".into()))?;
        let start = Instant::now();
        let mut progress = Progress::new(settings.t_end);
        let sim = simulate(compiled, &y0, settings.method, &options, &mut |t| progress.step(t))
            .map_err(|e| located(format!("cannot start the simulation: {e}")))?;
        progress.finish();
        timing.integrate = start.elapsed().as_secs_f64();
        self.timing.integrate = timing.integrate;
        let mut report = sim_report(&|i| compiled.state_name(i), &sim, &y0, settings, timing, false);
        report.warnings = warnings;
        self.last_run = Some(sim);
        Ok(Report::Simulation(report))
    }

    pub(crate) fn simulate_command(&mut self, s: &ast::Simulate, cmd: &Command) -> Result<Report, Diagnostic> {
        let t_end = self.constant(&s.t_end, "the final time")?;
        if t_end < 0.0 {
            return Err(Diagnostic::error(s.t_end.span, "the final time must not be negative"));
        }
        let mut positive = |e: &Option<Expr>, what: &str, default: Option<f64>| -> Result<Option<f64>, Diagnostic> {
            match e {
                None => Ok(default),
                Some(e) => {
                    let x = self.constant(e, what)?;
                    if x > 0.0 {
                        Ok(Some(x))
                    } else {
                        Err(Diagnostic::error(e.span, format!("{what} must be positive")))
                    }
                }
            }
        };
        let dt = positive(&s.dt, "`dt`", None)?;
        let rtol = positive(&s.rtol, "`rtol`", Some(1e-9))?.unwrap_or(1e-9);
        let atol = positive(&s.atol, "`atol`", Some(1e-9))?.unwrap_or(1e-9);
        if s.canonical {
            self.refuse_constraints(Some(cmd.span), "`canonical`", CANONICAL_HINT)?;
            let method = self.canonical_method(s, dt, cmd.span)?;
            return self.run_canonical(&RunSettings { t_end, dt, method, rtol, atol }, Some(cmd.span));
        }
        let method = s.method.map_or(Method::Dop853, |(m, _)| method_of(m));
        let constrained = self.system.as_ref().is_some_and(|s| !s.constraints.is_empty());
        if method == Method::Verlet && constrained {
            let span = s.method.map_or(cmd.span, |(_, sp)| sp);
            return Err(Diagnostic::error(
                span,
                "`verlet` cannot integrate constraints (the constraint forces depend on the velocities)",
            )
            .with_hint("use `method gauss4` for a symplectic method, or the default `dop853`"));
        }
        if method == Method::Verlet && !self.mass_matrix_is_constant() {
            let span = s.method.map_or(cmd.span, |(_, sp)| sp);
            return Err(Diagnostic::error(
                span,
                "`verlet` needs a separable system (constant mass matrix, forces independent of velocities)",
            )
            .with_hint("use `method gauss4` for a symplectic method on general conservative systems"));
        }
        self.run_simulation(&RunSettings { t_end, dt, method, rtol, atol }, Some(cmd.span))
    }

    /// M constant and F independent of velocities and time (Störmer–Verlet's
    /// requirement), decided by random evaluation.
    fn mass_matrix_is_constant(&mut self) -> bool {
        let Some(system) = self.system.as_mut() else { return false };
        let model = &mut system.model;
        let mut moving: Vec<crate::symbolic::SymbolId> = model.coords.iter().flat_map(|c| [c.q, c.velocity]).collect();
        moving.push(model.time);
        let velocities: Vec<crate::symbolic::SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
        let mut rng = crate::symbolic::identity::Rng::new(3);
        let mut zero = |arena: &mut crate::symbolic::ExprArena, e, s| {
            let d = arena.diff(e, s);
            crate::symbolic::identity::is_identically_zero(arena, d, &mut |_, r| r.uniform(-2.0, 2.0), &mut rng)
        };
        let m_const = system.mass_matrix.iter().all(|&m| moving.iter().all(|&s| zero(&mut model.arena, m, s)));
        let f_no_v = system.forcing.iter().all(|&f| velocities.iter().all(|&s| zero(&mut model.arena, f, s)));
        m_const && f_no_v
    }

    /// `export "file.csv" [exprs]`: the last trajectory with a header row.
    pub(crate) fn export(&mut self, file: &ast::StrLit, exprs: &[Expr]) -> Result<Report, Diagnostic> {
        let Some(sim) = self.last_run.clone() else {
            return Err(
                Diagnostic::error(file.span, "there is no trajectory to export").with_hint("run `simulate T` first")
            );
        };
        let text = self.trajectory_csv(&sim, exprs)?;
        std::fs::write(&file.value, text)
            .map_err(|e| Diagnostic::error(file.span, format!("cannot write `{}`: {e}", file.value)))?;
        Ok(Report::Wrote { path: file.value.clone(), what: format!("{} samples", sim.outcome.trajectory.len()) })
    }

    /// The initial state (q, q') with `set` overrides applied and, when the
    /// model has constraints, moved onto them; with a warning for each move.
    pub fn consistent_initial_state(&mut self) -> Result<(Vec<f64>, Vec<String>), Diagnostic> {
        let (q, v) = self.initial_state().ok_or_else(|| Diagnostic::error_unlocated("no model is loaded"))?;
        let mut y0 = q;
        y0.extend(v);
        if self.system.as_ref().is_none_or(|s| s.constraints.is_empty()) {
            return Ok((y0, Vec::new()));
        }
        self.compiled()?;
        let (Some(compiled), Some(system)) = (self.compiled.as_ref(), self.system.as_ref()) else {
            return Err(Diagnostic::error_unlocated("no model is loaded"));
        };
        let Some(mut rhs) = ConstrainedRhs::new(compiled) else { return Ok((y0, Vec::new())) };
        let projection = rhs.consistent_initial_state(0.0, &y0).map_err(|e| projection_error(system, &e))?;
        let mut warnings = Vec::new();
        if !projection.changes.is_empty() {
            let moved: Vec<String> = projection
                .changes
                .iter()
                .map(|&(i, old, new)| {
                    format!("{} {} → {}", compiled.state_name(i), super::output::text::number(old), precise(new))
                })
                .collect();
            warnings.push(format!(
                "the initial state did not satisfy the constraints and was moved onto them: {}",
                moved.join(", ")
            ));
        }
        Ok((projection.state, warnings))
    }

    /// q'' and λ at a state of a constrained model (`None` when the model has
    /// no constraints or they are singular there).
    pub(crate) fn constrained_dynamics(&mut self, y: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        if self.system.as_ref().is_none_or(|s| s.constraints.is_empty()) {
            return None;
        }
        let compiled = self.compiled().ok()?;
        let mut rhs = ConstrainedRhs::new(compiled)?;
        let m = compiled.constraints.as_ref().map_or(0, |c| c.len());
        let (mut acc, mut lambda) = (vec![0.0; compiled.n], vec![0.0; m]);
        rhs.solve(0.0, y, &mut acc, &mut lambda).ok()?;
        Some((acc, lambda))
    }

    /// Fails with a located error when the model has constraints and `what`
    /// (a command or option) cannot honour them yet: `span` is the command,
    /// and the first constraint is labelled.
    pub(crate) fn refuse_constraints(
        &self,
        span: Option<crate::syntax::span::Span>,
        what: &str,
        hint: &str,
    ) -> Result<(), Diagnostic> {
        let Some(first) = self.system.as_ref().and_then(|s| s.constraints.first()) else { return Ok(()) };
        let message = format!("constraints are not supported with {what} yet");
        let d = match span {
            Some(s) => Diagnostic::error(s, message).with_label(first.span, format!("the constraint `{}`", first.name)),
            None => Diagnostic::error(first.span, message),
        };
        Err(d.with_hint(hint))
    }

    /// The trajectory as CSV: `t`, every `q`, every `q'` (every `p_q` for a
    /// canonical run), every multiplier (constrained runs), then `exprs`.
    /// Expressions may use q, q', q'', the multipliers of a constrained run
    /// and, once the Hamiltonian is derived, the momenta `p_q`, whichever
    /// variables the run integrated.
    pub fn trajectory_csv(&mut self, sim: &Simulation, exprs: &[Expr]) -> Result<String, Diagnostic> {
        let mut columns = Vec::with_capacity(exprs.len());
        let system = self.system.as_mut().ok_or_else(|| Diagnostic::error_unlocated("no model is loaded"))?;
        for e in exprs {
            let v = system.model.lower_expression(e).map_err(|err| err.to_diagnostic())?;
            let s = v.as_scalar().ok_or_else(|| {
                Diagnostic::error(e.span, "an exported column must be a scalar")
                    .with_hint("export components, e.g. `r.x, r.y`")
            })?;
            columns.push((s, e));
        }
        let compiled = self.compiled()?.clone();
        let canonical = match sim.variables {
            StateVariables::Momenta => Some(self.compiled_hamiltonian(None)?.clone()),
            StateVariables::Velocities => None,
        };
        let momenta: Vec<SymbolId> = self.hamiltonian.as_ref().map_or_else(Vec::new, |h| h.momenta.clone());
        let system = self.system.as_ref().ok_or_else(|| Diagnostic::error_unlocated("no model is loaded"))?;
        let model = &system.model;
        let n = compiled.n;
        let mut header: Vec<String> = vec!["t".into()];
        header
            .extend((0..2 * n).map(|i| canonical.as_ref().map_or_else(|| compiled.state_name(i), |c| c.state_name(i))));
        let multipliers = sim.multipliers.as_ref();
        if let Some(track) = multipliers {
            header.extend(track.names.iter().cloned());
        }
        for (_, e) in &columns {
            header.push(source_text(&self.sources, e).replace(',', ";"));
        }
        let needs_momenta =
            canonical.is_none() && columns.iter().any(|(c, _)| model.arena.depends_on_any(*c, &momenta));
        let mut out = header.join(",") + "\n";
        let mut rhs = MechanicalRhs::new(&compiled);
        let mut canonical_rhs = canonical.as_ref().map(CanonicalRhs::new);
        let mut constrained = if canonical.is_none() { ConstrainedRhs::new(&compiled) } else { None };
        let mut acc = vec![0.0; n];
        let mut lambda = vec![0.0; system.constraints.len()];
        let mut lagrangian = vec![0.0; 2 * n];
        let mut p = vec![f64::NAN; n];
        for (i, (t, y)) in sim.outcome.trajectory.iter().enumerate() {
            let mut row: Vec<String> = vec![format!("{t}")];
            row.extend(y.iter().map(|x| format!("{x}")));
            if let Some(track) = multipliers {
                row.extend(track.at(i).iter().map(|x| format!("{x}")));
            }
            if !columns.is_empty() {
                lagrangian[..n].copy_from_slice(&y[..n]);
                let have_velocities = match canonical_rhs.as_mut() {
                    Some(c) => {
                        p.copy_from_slice(&y[n..]);
                        c.velocities(t, y, &mut lagrangian[n..]).is_ok()
                    }
                    None => {
                        lagrangian[n..].copy_from_slice(&y[n..]);
                        true
                    }
                };
                let have_acc = have_velocities
                    && match constrained.as_mut() {
                        Some(c) => c.solve(t, &lagrangian, &mut acc, &mut lambda).is_ok(),
                        None => rhs.accelerations(t, &lagrangian, &mut acc).is_ok(),
                    };
                let value_of = |s: SymbolId, p: &[f64]| {
                    if s == model.time {
                        return t;
                    }
                    if let Some(k) = system.constraints.iter().position(|c| c.multiplier == s) {
                        return if have_acc { lambda[k] } else { f64::NAN };
                    }
                    if let Some(i) = model.params.iter().position(|q| q.symbol == s) {
                        return compiled.params[i];
                    }
                    if let Some(i) = momenta.iter().position(|&m| m == s) {
                        return p[i];
                    }
                    for (i, co) in model.coords.iter().enumerate() {
                        if s == co.q {
                            return lagrangian[i];
                        }
                        if s == co.velocity && have_velocities {
                            return lagrangian[n + i];
                        }
                        if s == co.acceleration && have_acc {
                            return acc[i];
                        }
                    }
                    f64::NAN
                };
                if needs_momenta {
                    let no_momenta = vec![f64::NAN; n];
                    p = crate::symbolic::eval::eval_many(&model.arena, &system.momenta, &mut |s| {
                        value_of(s, &no_momenta)
                    });
                }
                for (c, e) in &columns {
                    let value = crate::symbolic::eval::eval(&model.arena, *c, &mut |s| value_of(s, &p));
                    if !value.is_finite() {
                        return Err(Diagnostic::error(
                            e.span,
                            format!("this expression is undefined on the trajectory at t = {t}"),
                        ));
                    }
                    row.push(format!("{value}"));
                }
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
        Ok(out)
    }
}

/// A located error for an initial state that cannot be put on the constraints.
fn projection_error(system: &System, e: &ProjectionError) -> Diagnostic {
    let span = system.constraints.get(e.constraint()).map(|c| c.span);
    let message = match e {
        ProjectionError::Unsatisfiable { name, residual, .. } => {
            format!("the constraint `{name}` cannot hold near the initial state (it is still off by {residual:.3e})")
        }
        ProjectionError::Singular { name, .. } => format!(
            "the constraint `{name}` is singular at the initial state: its gradient vanishes or repeats another constraint's"
        ),
    };
    let d = match span {
        Some(s) => Diagnostic::error(s, message),
        None => Diagnostic::error_unlocated(message),
    };
    d.with_hint(match e {
        ProjectionError::Unsatisfiable { .. } => {
            "give `init` values that satisfy the constraint (they are where the search for a consistent state starts)"
        }
        ProjectionError::Singular { .. } => {
            "start from a regular point: give `init` values where the constraints are independent"
        }
    })
}

/// A value with enough digits to be reused in `init`.
fn precise(x: f64) -> String {
    let s = format!("{x:.10}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// The source text of an expression (for labels and headers).
pub(crate) fn source_text(sources: &crate::syntax::source::Sources, e: &Expr) -> String {
    sources.get(e.span.source).text.get(e.span.range()).unwrap_or("expr").trim().to_string()
}

/// The report of a run, with `state_name(i)` naming state component `i`.
pub(crate) fn sim_report(
    state_name: &dyn Fn(usize) -> String,
    sim: &Simulation,
    y0: &[f64],
    settings: &RunSettings,
    timing: Timing,
    canonical: bool,
) -> SimReport {
    let traj = &sim.outcome.trajectory;
    let (t, y) = traj.last().map_or((0.0, &[][..]), |(t, y)| (t, y));
    let state = y.iter().enumerate().map(|(i, &v)| (state_name(i), v)).collect();
    let stop = stop_message(state_name, &sim.outcome.stop, y0, y);
    SimReport {
        t_end: settings.t_end,
        t,
        method: sim.method.name().to_string(),
        rtol: settings.rtol,
        atol: settings.atol,
        state,
        steps: sim.outcome.steps,
        rhs_evals: sim.outcome.rhs_evals,
        samples: traj.len(),
        energy: sim.energy.clone(),
        timing,
        stop,
        multipliers: sim
            .multipliers
            .as_ref()
            .filter(|m| !traj.is_empty() && m.values.len() == traj.len() * m.names.len())
            .map(|m| m.names.iter().cloned().zip(m.at(traj.len() - 1).iter().copied()).collect())
            .unwrap_or_default(),
        constraint_residual: sim.multipliers.as_ref().map(|m| (m.max_position_residual, m.max_velocity_residual)),
        warnings: Vec::new(),
        canonical,
    }
}

/// Why a run stopped early, in physics words naming the quantity at fault
/// and the time reached; `None` when it reached the final time.
fn stop_message(name: &dyn Fn(usize) -> String, stop: &StopReason, y0: &[f64], y: &[f64]) -> Option<String> {
    Some(match stop {
        StopReason::Reached => return None,
        StopReason::NonFinite { t, component } => format!(
            "`{}` became infinite or undefined in the step after t = {} (the equations of motion are singular there)",
            name(*component),
            time_text(*t)
        ),
        StopReason::StepSizeTooSmall { t, h } => {
            // The component that grew most from its initial size.
            let growth = |i: usize| y[i].abs() / (1.0 + y0.get(i).map_or(0.0, |v| v.abs()));
            match (0..y.len()).max_by(|&a, &b| growth(a).total_cmp(&growth(b))) {
                Some(i) if growth(i) > 1e3 => format!(
                    "the motion blows up near t = {}: `{}` has grown to {:.3e} and the step size fell to {h:.1e}",
                    time_text(*t),
                    name(i),
                    y[i]
                ),
                _ => format!(
                    "the step size fell to {h:.1e} at t = {}: the equations of motion are singular there, \
                     or too stiff for an explicit method",
                    time_text(*t)
                ),
            }
        }
        StopReason::RhsFailed { t, message } => format!("{message} (in the step after t = {})", time_text(*t)),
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

/// A progress line on stderr for runs longer than a second, when stderr is a terminal.
pub(crate) struct Progress {
    start: Instant,
    t_end: f64,
    last: Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    pub(crate) fn new(t_end: f64) -> Progress {
        let now = Instant::now();
        Progress { start: now, t_end, last: now, shown: false, enabled: std::io::stderr().is_terminal() }
    }

    pub(crate) fn step(&mut self, t: f64) -> bool {
        if self.enabled
            && self.start.elapsed() > Duration::from_secs(1)
            && self.last.elapsed() > Duration::from_millis(200)
        {
            self.last = Instant::now();
            self.shown = true;
            let pct = if self.t_end > 0.0 { 100.0 * t / self.t_end } else { 100.0 };
            eprint!("\rsimulating: t = {t:.3} of {} ({pct:.0}%)", self.t_end);
            let _ = std::io::stderr().flush();
        }
        !crate::session::interrupt::requested()
    }

    pub(crate) fn finish(&self) {
        if self.shown {
            eprint!("\r\x1b[K");
        }
    }
}
