//! `plot` and `animate` (SPEC §4): turn the last trajectory and the derived
//! system into typed figure data for `crate::plot`, choose the file name,
//! and report what was written.
//!
//! This file holds the dispatch, the series plot (`plot EXPR, … [vs EXPR]`)
//! and what every plot of a trajectory shares: [`Samples`] (the stored
//! samples, with cubic Hermite interpolation between them so that curves are
//! smooth even when the integrator took long steps) and [`Evaluator`] (any
//! expression of t, q, q', q'' and parameters at a sample). Phase portraits
//! are in `portrait.rs`, potentials in `potential.rs`, animations in `animate.rs`.

use std::collections::HashMap;
use std::path::Path;

use crate::model::{Model, Value};
use crate::plot::{Figure, PlotError, Series};
use crate::simulation::{CompiledSystem, MechanicalRhs, Simulation};
use crate::symbolic::{ExprArena, ExprId, SymbolId};
use crate::syntax::ast::{Command, Expr, PlotKind, StrLit};
use crate::syntax::diagnostic::Diagnostic;
use crate::syntax::span::Span;

use super::Session;
use super::report::Report;

/// A trajectory plot needs at least this many points; stored samples are
/// interpolated to reach it.
pub const MIN_POINTS: usize = 1500;
/// A trajectory plot draws at most this many points; longer runs are
/// thinned to every k-th sample (the last one kept).
pub const MAX_POINTS: usize = 20_000;

impl Session {
    /// Runs `plot …`.
    pub(crate) fn plot_command(
        &mut self,
        kind: &PlotKind,
        to: &Option<StrLit>,
        cmd: &Command,
    ) -> Result<Report, Diagnostic> {
        match kind {
            PlotKind::Series { exprs, against } => {
                let file = self.plot_file(to, format!("plot{}.png", self.plots_written + 1), cmd.span)?;
                let (figure, points) = self.series_figure(exprs, against.as_ref(), cmd.span)?;
                write(&figure, &file, to, cmd.span)?;
                if to.is_none() {
                    self.plots_written += 1;
                }
                Ok(Report::Wrote { path: file, what: format!("plot of {}, {points} points", figure.title) })
            }
            PlotKind::Phase { coord, grid } => {
                let file = self.plot_file(to, format!("phase_{}.png", coord.name), cmd.span)?;
                let (figure, what) = self.phase_figure(coord, *grid, cmd.span)?;
                write(&figure, &file, to, cmd.span)?;
                Ok(Report::Wrote { path: file, what })
            }
            PlotKind::Potential { coord, from, to: end, momenta } => {
                let file = self.plot_file(to, format!("potential_{}.png", coord.name), cmd.span)?;
                let range = match (from, end) {
                    (Some(a), Some(b)) => Some((a, b)),
                    _ => None,
                };
                let (figure, what) = self.potential_figure(coord, range, momenta, cmd.span)?;
                write(&figure, &file, to, cmd.span)?;
                Ok(Report::Wrote { path: file, what })
            }
            PlotKind::Modes => {
                let file = self.plot_file(to, "modes.png".into(), cmd.span)?;
                let settings = self.analysis.settings.clone();
                let report = self.modes_report(&settings, None, Some(cmd.span))?;
                self.write_mode_shapes(&report.modes, &report.coordinates, &file, Some(cmd.span))
            }
        }
    }

    /// Writes normal-mode shapes to `file` (PNG, or SVG for `.svg`): one
    /// panel per oscillation or zero-frequency mode, titled with ω, under a
    /// title naming the equilibrium. Non-oscillating (unstable or overdamped)
    /// directions are counted in the report but not drawn.
    pub fn write_mode_shapes(
        &self,
        modes: &crate::analysis::NormalModes,
        coordinates: &[String],
        file: &str,
        span: Option<Span>,
    ) -> Result<Report, Diagnostic> {
        let panels: Vec<crate::plot::ModePanel> =
            modes.modes.iter().map(|m| crate::plot::ModePanel { omega: m.omega, shape: m.shape.clone() }).collect();
        let at: Vec<String> = coordinates
            .iter()
            .zip(&modes.equilibrium)
            .map(|(c, q)| {
                format!("{c} = {}", crate::plot::modes::significant(if q.abs() < 1e-12 { 0.0 } else { *q }, 4))
            })
            .collect();
        let title = format!("normal modes about {}", at.join(", "));
        crate::plot::write_modes(&title, coordinates, &panels, Path::new(file)).map_err(|e| match span {
            Some(span) => plot_error(e, span),
            None => Diagnostic::error_unlocated(e.to_string()),
        })?;
        let mut what = format!("{} mode shape{}", panels.len(), if panels.len() == 1 { "" } else { "s" });
        if !modes.real_modes.is_empty() {
            what += &format!(", {} non-oscillating direction(s) not drawn", modes.real_modes.len());
        }
        Ok(Report::Wrote { path: file.to_string(), what })
    }

    /// The file a plot goes to: as given (checked for a known extension), or `default`.
    fn plot_file(&self, to: &Option<StrLit>, default: String, span: Span) -> Result<String, Diagnostic> {
        if self.system.is_none() {
            return Err(no_model(span));
        }
        match to {
            Some(file) => {
                crate::plot::Format::for_path(Path::new(&file.value)).map_err(|e| {
                    Diagnostic::error(file.span, e.to_string())
                        .with_hint("write e.g. `to \"out.png\"` or `to \"out.svg\"`")
                })?;
                Ok(file.value.clone())
            }
            None => Ok(default),
        }
    }

    /// The last run and the compiled kernels, or a located error asking for `simulate`.
    pub(crate) fn run_for_plot(&mut self, span: Span) -> Result<(Simulation, CompiledSystem), Diagnostic> {
        if self.system.is_none() {
            return Err(no_model(span));
        }
        let Some(sim) = self.last_run.clone() else {
            return Err(Diagnostic::error(span, "there is no trajectory to plot yet")
                .with_hint("run `simulate T` first (e.g. `simulate 10`)"));
        };
        if sim.outcome.trajectory.is_empty() {
            return Err(Diagnostic::error(span, "the last run has no samples").with_hint("run `simulate T` again"));
        }
        let compiled = self.compiled()?.clone();
        if sim.outcome.trajectory.dim != 2 * compiled.n {
            return Err(Diagnostic::error(span, "the last trajectory belongs to a model that has changed since")
                .with_hint("run `simulate T` again"));
        }
        Ok((sim, compiled))
    }

    /// `plot e1, e2 [vs x]`: one series per expression.
    fn series_figure(
        &mut self,
        exprs: &[Expr],
        against: Option<&Expr>,
        span: Span,
    ) -> Result<(Figure, usize), Diagnostic> {
        let (sim, compiled) = self.run_for_plot(span)?;
        let system = self.system.as_mut().ok_or_else(|| no_model(span))?;
        let model = &mut system.model;
        let ys: Vec<ExprId> = exprs.iter().map(|e| scalar(model, e)).collect::<Result<_, _>>()?;
        let x = against.map(|e| scalar(model, e)).transpose()?;
        let samples = Samples::from_run(&sim, &compiled, MIN_POINTS);
        let eval = Evaluator::new(model, &compiled.params);
        let arena = &model.arena;
        let xs: Vec<f64> = match (x, against) {
            (Some(x), Some(e)) => eval.column(arena, x, &samples, e.span)?,
            _ => samples.t.clone(),
        };
        let labels: Vec<String> = exprs.iter().map(|e| super::simulate::source_text(&self.sources, e)).collect();
        let x_label = against.map_or_else(|| "t".to_string(), |e| super::simulate::source_text(&self.sources, e));
        let mut figure = Figure::new(labels.join(", "), x_label.clone(), labels.join(", "));
        if against.is_some() {
            figure.title = format!("{} vs {x_label}", labels.join(", "));
        }
        for ((&y, e), label) in ys.iter().zip(exprs).zip(&labels) {
            let values = eval.column(arena, y, &samples, e.span)?;
            figure.series.push(Series::data(label.clone(), xs.iter().copied().zip(values).collect()));
        }
        Ok((figure, samples.len()))
    }
}

/// Writes a figure, turning plot errors into diagnostics at the file name (or the command).
fn write(figure: &Figure, file: &str, to: &Option<StrLit>, span: Span) -> Result<(), Diagnostic> {
    crate::plot::write_figure(figure, Path::new(file)).map_err(|e| plot_error(e, to.as_ref().map_or(span, |f| f.span)))
}

/// A plot error as a located diagnostic.
pub(crate) fn plot_error(e: PlotError, span: Span) -> Diagnostic {
    let hint = match &e {
        PlotError::Io { .. } => Some("check that the folder exists and is writable"),
        PlotError::UnsupportedFormat { .. } => Some("plots are `.png` or `.svg`; animations are `.gif`"),
        _ => None,
    };
    let d = Diagnostic::error(span, e.to_string());
    match hint {
        Some(h) => d.with_hint(h),
        None => d,
    }
}

pub(crate) fn no_model(span: Span) -> Diagnostic {
    Diagnostic::error(span, "no model is loaded")
        .with_hint("declare coordinates and a Lagrangian first, or `:load FILE`")
}

/// Lowers a plotted expression, which must be a scalar.
pub(crate) fn scalar(model: &mut Model, e: &Expr) -> Result<ExprId, Diagnostic> {
    match model.lower_expression(e).map_err(|err| err.to_diagnostic())? {
        Value::Scalar(s) => Ok(s),
        _ => Err(Diagnostic::error(e.span, "a plotted expression must be a scalar, not a vector")
            .with_hint("plot components, e.g. `plot r.y vs r.x` for the path of a point")),
    }
}

/// What a symbol stands for at a sample.
#[derive(Clone, Copy, Debug)]
enum Slot {
    Time,
    Param(usize),
    Position(usize),
    Velocity(usize),
    Acceleration(usize),
}

/// Evaluates expressions of t, q, q', q'' and parameters at samples.
pub(crate) struct Evaluator {
    slots: HashMap<SymbolId, Slot>,
    params: Vec<f64>,
    n: usize,
}

impl Evaluator {
    /// An evaluator for a model's symbols with the given parameter values.
    pub(crate) fn new(model: &Model, params: &[f64]) -> Evaluator {
        let mut slots = HashMap::new();
        slots.insert(model.time, Slot::Time);
        for (i, p) in model.params.iter().enumerate() {
            slots.insert(p.symbol, Slot::Param(i));
        }
        for (i, c) in model.coords.iter().enumerate() {
            slots.insert(c.q, Slot::Position(i));
            slots.insert(c.velocity, Slot::Velocity(i));
            slots.insert(c.acceleration, Slot::Acceleration(i));
        }
        Evaluator { slots, params: params.to_vec(), n: model.coords.len() }
    }

    /// The value of `e` at time `t`, state `y = (q, q')` and accelerations `acc`.
    pub(crate) fn value(&self, arena: &ExprArena, e: ExprId, t: f64, y: &[f64], acc: &[f64]) -> f64 {
        crate::symbolic::eval::eval(arena, e, &mut |s| match self.slots.get(&s) {
            Some(Slot::Time) => t,
            Some(Slot::Param(i)) => self.params[*i],
            Some(Slot::Position(i)) => y[*i],
            Some(Slot::Velocity(i)) => y[self.n + *i],
            Some(Slot::Acceleration(i)) => acc.get(*i).copied().unwrap_or(f64::NAN),
            None => f64::NAN,
        })
    }

    /// The values of `e` at every sample; a non-finite value is an error at `span`.
    pub(crate) fn column(
        &self,
        arena: &ExprArena,
        e: ExprId,
        samples: &Samples,
        span: Span,
    ) -> Result<Vec<f64>, Diagnostic> {
        let mut out = Vec::with_capacity(samples.len());
        for k in 0..samples.len() {
            let v = self.value(arena, e, samples.t[k], samples.state(k), samples.acc(k));
            if !v.is_finite() {
                return Err(Diagnostic::error(
                    span,
                    format!("this expression is undefined on the trajectory at t = {}", samples.t[k]),
                )
                .with_hint("it takes no finite value there (a logarithm or square root of a negative number, a division by zero, …)"));
            }
            out.push(v);
        }
        Ok(out)
    }
}

/// Trajectory samples with accelerations: the stored ones, plus cubic
/// Hermite interpolants between them when there are too few.
pub(crate) struct Samples {
    /// Number of coordinates.
    pub n: usize,
    /// Sample times, increasing.
    pub t: Vec<f64>,
    /// States (q, q'), 2n per sample.
    pub y: Vec<f64>,
    /// Accelerations q'', n per sample (NaN where M is singular).
    pub acc: Vec<f64>,
}

impl Samples {
    /// The samples of a run, refined to at least `min_points` points.
    pub(crate) fn from_run(sim: &Simulation, compiled: &CompiledSystem, min_points: usize) -> Samples {
        let stored = Samples::stored(sim, compiled);
        let len = stored.len();
        if len > MAX_POINTS {
            return stored.thinned(len.div_ceil(MAX_POINTS));
        }
        if len < 2 || len >= min_points {
            return stored;
        }
        let per_interval = min_points.div_ceil(len - 1).max(1);
        let n = stored.n;
        let mut out = Samples { n, t: Vec::new(), y: Vec::new(), acc: Vec::new() };
        let mut rhs = MechanicalRhs::new(compiled);
        let mut y = vec![0.0; 2 * n];
        let mut a = vec![0.0; n];
        for k in 0..len - 1 {
            let (t0, t1) = (stored.t[k], stored.t[k + 1]);
            for m in 0..per_interval {
                let t = t0 + (t1 - t0) * m as f64 / per_interval as f64;
                if m == 0 {
                    out.push(t, stored.state(k), stored.acc(k));
                    continue;
                }
                stored.interpolate(k, t, &mut y);
                if rhs.accelerations(t, &y, &mut a).is_err() {
                    a.fill(f64::NAN);
                }
                out.push(t, &y, &a);
            }
        }
        out.push(stored.t[len - 1], stored.state(len - 1), stored.acc(len - 1));
        out
    }

    /// The stored samples of a run with their accelerations.
    pub(crate) fn stored(sim: &Simulation, compiled: &CompiledSystem) -> Samples {
        let n = compiled.n;
        let traj = &sim.outcome.trajectory;
        let mut out = Samples { n, t: Vec::with_capacity(traj.len()), y: Vec::new(), acc: Vec::new() };
        let mut rhs = MechanicalRhs::new(compiled);
        let mut a = vec![0.0; n];
        for (t, y) in traj.iter() {
            if rhs.accelerations(t, y, &mut a).is_err() {
                a.fill(f64::NAN);
            }
            out.push(t, y, &a);
        }
        out
    }

    /// Every `stride`-th sample, and the last.
    fn thinned(&self, stride: usize) -> Samples {
        let mut out = Samples { n: self.n, t: Vec::new(), y: Vec::new(), acc: Vec::new() };
        let last = self.len() - 1;
        for k in (0..self.len()).filter(|&k| k % stride == 0 || k == last) {
            out.push(self.t[k], self.state(k), self.acc(k));
        }
        out
    }

    fn push(&mut self, t: f64, y: &[f64], acc: &[f64]) {
        self.t.push(t);
        self.y.extend_from_slice(y);
        self.acc.extend_from_slice(acc);
    }

    /// The number of samples.
    pub(crate) fn len(&self) -> usize {
        self.t.len()
    }

    /// The state of sample `k`.
    pub(crate) fn state(&self, k: usize) -> &[f64] {
        &self.y[2 * self.n * k..2 * self.n * (k + 1)]
    }

    /// The accelerations at sample `k`.
    pub(crate) fn acc(&self, k: usize) -> &[f64] {
        &self.acc[self.n * k..self.n * (k + 1)]
    }

    /// The state at time `t` in [t_k, t_{k+1}]: cubic Hermite in q (slopes q')
    /// and in q' (slopes q''; linear where q'' is not finite).
    pub(crate) fn interpolate(&self, k: usize, t: f64, out: &mut [f64]) {
        let n = self.n;
        let (t0, t1) = (self.t[k], self.t[k + 1]);
        let h = t1 - t0;
        let s = if h > 0.0 { (t - t0) / h } else { 0.0 };
        let (y0, y1) = (self.state(k), self.state(k + 1));
        let (a0, a1) = (self.acc(k), self.acc(k + 1));
        let h00 = (2.0 * s - 3.0) * s * s + 1.0;
        let h10 = ((s - 2.0) * s + 1.0) * s;
        let h01 = (3.0 - 2.0 * s) * s * s;
        let h11 = (s - 1.0) * s * s;
        for i in 0..n {
            out[i] = h00 * y0[i] + h10 * h * y0[n + i] + h01 * y1[i] + h11 * h * y1[n + i];
            out[n + i] = if a0[i].is_finite() && a1[i].is_finite() {
                h00 * y0[n + i] + h10 * h * a0[i] + h01 * y1[n + i] + h11 * h * a1[i]
            } else {
                (1.0 - s) * y0[n + i] + s * y1[n + i]
            };
        }
    }

    /// The state at any time within the samples (clamped to their span).
    pub(crate) fn state_at(&self, t: f64, out: &mut [f64]) {
        let len = self.len();
        if len == 1 || t <= self.t[0] {
            out.copy_from_slice(self.state(0));
            return;
        }
        if t >= self.t[len - 1] {
            out.copy_from_slice(self.state(len - 1));
            return;
        }
        let k = self.t.partition_point(|&s| s <= t).saturating_sub(1).min(len - 2);
        self.interpolate(k, t, out);
    }
}
