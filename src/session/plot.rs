//! `plot` and `animate` (SPEC §4): the arguments are checked where they are
//! written, the engine computes what is drawn, `output::figure` words it,
//! and the file goes where the command said (or under a default name).

use std::path::Path;

use crate::Error;
use crate::engine::{ConstrainedFeature, EngineError, PhaseAxis, PotentialSettings};
use crate::syntax::ast::{Expr, ExprKind, Ident, PlotKind, StrLit};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::span::Span;

use super::Session;
use super::commands::at;
use super::error::CommandError;
use super::output::figure;
use super::report::{Report, Written};

/// A trajectory plot needs at least this many points; stored samples are
/// interpolated to reach it.
pub const MIN_POINTS: usize = 1500;
/// A trajectory plot draws at most this many points; longer runs are
/// thinned to every k-th sample (the last one kept).
pub const MAX_POINTS: usize = 20_000;
/// Trajectories in a family portrait.
const FAMILY: usize = 8;
/// Frames per second when `fps` is not given.
pub const DEFAULT_FPS: f64 = 25.0;
/// The longest default animation (seconds); `duration` may ask for more.
pub const DEFAULT_MAX_DURATION: f64 = 10.0;

impl Session {
    /// Runs `plot …`.
    pub(super) fn plot(&mut self, kind: &PlotKind, to: Option<&StrLit>, span: Span) -> Result<Report, Diagnostics> {
        match kind {
            PlotKind::Series { exprs, against, equal_aspect } => {
                let file = self.plot_file(to, format!("plot{}.png", self.plots_written + 1), span)?;
                let (mut fig, points) = self.series_figure(exprs, against.as_ref(), span)?;
                fig.equal_aspect |= *equal_aspect;
                write(&fig, &file, to, span)?;
                if to.is_none() {
                    self.plots_written += 1;
                }
                Ok(Report::Wrote { path: file, content: Written::Series { title: fig.title, points } })
            }
            PlotKind::Phase { coord, range, grid, momentum } => {
                let file = self.plot_file(to, format!("phase_{}.png", coord.name), span)?;
                let window = match range {
                    Some((a, b)) => Some(self.plot_window(a, b)?),
                    None => None,
                };
                let axis = if *momentum { PhaseAxis::Momentum } else { PhaseAxis::Velocity };
                let (fig, content) = self.phase_figure(coord, window, *grid, axis, span)?;
                write(&fig, &file, to, span)?;
                Ok(Report::Wrote { path: file, content })
            }
            PlotKind::Potential { coord, from, to: end, momenta } => {
                let file = self.plot_file(to, format!("potential_{}.png", coord.name), span)?;
                let range = match (from, end) {
                    (Some(a), Some(b)) => Some(self.plot_window(a, b)?),
                    _ => None,
                };
                if let Some(first) = momenta.first() {
                    self.engine
                        .refuse_constraints(ConstrainedFeature::HeldMomenta)
                        .map_err(|e| at(e.into(), first.name.span))?;
                }
                let cyclic = self.engine.cyclic_coordinates();
                let held = self.held_momenta(momenta, &cyclic)?;
                let settings = PotentialSettings { coordinate: coord.name.clone(), range, momenta: held };
                let curve = self.engine.potential(&settings).map_err(|e| match e {
                    e @ Error::Engine(EngineError::UnknownCoordinate { .. } | EngineError::CyclicPotential { .. }) => {
                        at(e, coord.span)
                    }
                    e => at(e, span),
                })?;
                write(&figure::potential(&curve), &file, to, span)?;
                Ok(Report::Wrote { path: file, content: Written::Potential(curve) })
            }
            PlotKind::Lyapunov => {
                let file = self.plot_file(to, "lyapunov.png".into(), span)?;
                let report = self.engine.last_lyapunov().ok_or_else(|| at(EngineError::NoExponents.into(), span))?;
                write(&figure::lyapunov(report), &file, to, span)?;
                let content = Written::Convergence { exponents: report.exponents.len(), points: report.history.len() };
                Ok(Report::Wrote { path: file, content })
            }
            PlotKind::Poincare(overlay) => self.plot_poincare(overlay, to, span),
            PlotKind::Modes => {
                let file = self.plot_file(to, "modes.png".into(), span)?;
                let settings = self.last_search.clone();
                let report = self.engine.modes(&settings, None).map_err(|e| at(e, span))?;
                self.write_mode_shapes(&report.modes, &report.coordinates, &file).map_err(|e| e.at(span).into())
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
    ) -> Result<Report, CommandError> {
        let (title, panels) = figure::mode_shapes(modes, coordinates);
        crate::plot::write_modes(&title, coordinates, &panels, Path::new(file))?;
        let content = Written::ModeShapes { drawn: panels.len(), not_drawn: modes.real_modes.len() };
        Ok(Report::Wrote { path: file.to_string(), content })
    }

    /// The file a plot goes to: as given (checked for a known extension), or `default`.
    pub(super) fn plot_file(&self, to: Option<&StrLit>, default: String, span: Span) -> Result<String, Diagnostics> {
        if self.engine.system().is_none() {
            return Err(at(EngineError::NoModel.into(), span));
        }
        match to {
            Some(file) => {
                crate::plot::Format::for_path(Path::new(&file.value))
                    .map_err(|e| Diagnostics::from(CommandError::PlotFormat(e).at(file.span)))?;
                Ok(file.value.clone())
            }
            None => Ok(default),
        }
    }

    /// `plot e1, e2 [vs x]`: the figure and its number of points.
    fn series_figure(
        &mut self,
        exprs: &[Expr],
        against: Option<&Expr>,
        span: Span,
    ) -> Result<(crate::plot::Figure, usize), Diagnostics> {
        let samples = self.engine.samples(MIN_POINTS, MAX_POINTS).map_err(|e| at(e, span))?;
        let mut all: Vec<&Expr> = exprs.iter().collect();
        all.extend(against);
        let lowered = self.engine.expressions(&all).map_err(|e| at(e, span))?;
        if let Some(i) = (0..all.len()).find(|&i| !lowered.is_scalar(i)) {
            return Err(CommandError::PlottedVector.at(all[i].span).into());
        }
        let indices: Vec<usize> = (0..all.len()).collect();
        let mut columns = self.engine.columns(&lowered, &indices, &samples).map_err(|e| match e {
            e @ Error::Engine(EngineError::UndefinedOnTrajectory { index, .. }) => at(e, all[index].span),
            e => at(e, span),
        })?;
        let xs = if against.is_some() { columns.pop().unwrap_or_default() } else { samples.t.clone() };
        let labels: Vec<String> = exprs.iter().map(|e| self.source_text(e)).collect();
        let independent = self.engine.independent();
        let x_label = against.map(|e| self.source_text(e)).or_else(|| (independent != "t").then_some(independent));
        let mut figure = figure::series(&labels, x_label.as_deref(), &xs, &columns);
        figure.equal_aspect = against.is_some_and(|x| self.is_position(x) && exprs.iter().all(|e| self.is_position(e)));
        Ok((figure, samples.len()))
    }

    /// Whether an expression is a position in space, as written: a
    /// component of a vector (`b.x`), or a coordinate that is not an angle
    /// (a path `plot y vs x` is then drawn to scale).
    fn is_position(&self, e: &Expr) -> bool {
        match &e.kind {
            ExprKind::Component(inner, _) => !matches!(inner.kind, ExprKind::Prime(..)),
            ExprKind::Name(name) => self
                .engine
                .system()
                .is_some_and(|system| system.model.coord_index(name).is_some_and(|c| !system.model.coords[c].angle)),
            _ => false,
        }
    }

    /// `from a to b` of a plot: a non-empty interval.
    fn plot_window(&self, a: &Expr, b: &Expr) -> Result<(f64, f64), Diagnostics> {
        let lo = self.constant(a, "the start of the range")?;
        let hi = self.constant(b, "the end of the range")?;
        if lo >= hi {
            return Err(CommandError::EmptyPlotRange { lo, hi }.at(b.span).into());
        }
        Ok((lo, hi))
    }

    /// `plot phase q [from a to b] [vs p] [grid]`: the figure and what it holds.
    fn phase_figure(
        &mut self,
        coord: &Ident,
        window: Option<(f64, f64)>,
        grid: bool,
        axis: PhaseAxis,
        span: Span,
    ) -> Result<(crate::plot::Figure, Written), Diagnostics> {
        let c = self.plot_coordinate(coord)?;
        let samples = self.engine.samples(MIN_POINTS, MAX_POINTS).map_err(|e| at(e, span))?;
        let n = samples.n;
        let path: Vec<(f64, f64)> =
            (0..samples.len()).map(|k| (samples.state(k)[c], samples.state(k)[n + c])).collect();
        let name = &coord.name;
        let y_label = match axis {
            PhaseAxis::Velocity => format!("{name}'"),
            PhaseAxis::Momentum => format!("p_{name}"),
        };
        if !grid {
            let content = Written::PhasePath { coordinate: name.clone(), points: samples.len() };
            let shown = self.on_axis(c, &samples, path, axis, span)?;
            let mut figure = figure::phase_path(name, &y_label, shown);
            figure.x_range = window.or(figure.x_range);
            return Ok((figure, content));
        }
        if let Some(portrait) = self.engine.energy_portrait(c, &path, window, axis).map_err(|e| at(e, span))? {
            let content = Written::EnergyLevels {
                separatrix_levels: portrait.separatrix_levels,
                equilibria: portrait.equilibria.len(),
            };
            return Ok((figure::energy_levels(name, &y_label, portrait), content));
        }
        let shown = self.on_axis(c, &samples, path, axis, span)?;
        let (engine, mut watch) = self.engine_and_watch();
        let family = engine.nearby_trajectories(c, &samples, FAMILY, axis, &mut watch).map_err(|e| at(e, span))?;
        let content = Written::Family { coordinate: name.clone(), count: family.len() };
        let mut figure = figure::family(name, &y_label, shown, family);
        figure.x_range = window.or(figure.x_range);
        Ok((figure, content))
    }

    /// The last run's (q, q') path on a phase portrait's axes: as it is, or (q, p_q).
    fn on_axis(
        &self,
        c: usize,
        samples: &crate::simulation::Samples,
        path: Vec<(f64, f64)>,
        axis: PhaseAxis,
        span: Span,
    ) -> Result<Vec<(f64, f64)>, Diagnostics> {
        match axis {
            PhaseAxis::Velocity => Ok(path),
            PhaseAxis::Momentum => {
                let p = self.engine.momentum_along(c, samples).map_err(|e| at(e, span))?;
                Ok(path.iter().zip(p).map(|(&(q, _), p)| (q, p)).collect())
            }
        }
    }

    /// The index of a coordinate named in a plot command.
    fn plot_coordinate(&self, coord: &Ident) -> Result<usize, Diagnostics> {
        let system = self.engine.system().ok_or_else(|| at(EngineError::NoModel.into(), coord.span))?;
        system.model.coord_index(&coord.name).ok_or_else(|| {
            let coordinates = system.model.coords.iter().map(|c| c.name.clone()).collect();
            at(EngineError::UnknownCoordinate { name: coord.name.clone(), coordinates }.into(), coord.span)
        })
    }

    /// Runs `animate "FILE.gif" [fps N] [duration S]`.
    pub(super) fn animate(
        &mut self,
        file: &StrLit,
        fps: Option<&Expr>,
        duration: Option<&Expr>,
        span: Span,
    ) -> Result<Report, Diagnostics> {
        let ext = Path::new(&file.value).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if ext.as_deref() != Some("gif") {
            return Err(CommandError::NotAGif { path: file.value.clone() }.at(file.span).into());
        }
        if self.engine.system().is_none() {
            return Err(at(EngineError::NoModel.into(), span));
        }
        let fps = match fps {
            None => DEFAULT_FPS,
            Some(e) => {
                let f = self.constant(e, "`fps`")?;
                if !(1.0..=50.0).contains(&f) {
                    return Err(CommandError::FramesPerSecond { fps: f }.at(e.span).into());
                }
                f
            }
        };
        let asked = match duration {
            None => None,
            Some(e) => {
                let d = self.constant(e, "`duration`")?;
                if d <= 0.0 {
                    return Err(CommandError::DurationNotPositive.at(e.span).into());
                }
                Some((d, e.span))
            }
        };
        // GIF frame delays are whole hundredths of a second.
        let delay = (100.0 / fps).round().max(2.0) as u16;
        let step = f64::from(delay) / 100.0;
        let frames =
            self.engine.animation(step, asked.map(|(d, _)| d), DEFAULT_MAX_DURATION).map_err(|e| match (e, asked) {
                (e @ Error::Engine(EngineError::AnimationTooLong { .. }), Some((_, at_duration))) => at(e, at_duration),
                (e, _) => at(e, span),
            })?;
        let count = frames.times.len();
        let first = frames.times.first().copied().unwrap_or(0.0);
        let last = first + count.saturating_sub(1) as f64 * step;
        let animation = figure::animation(frames, delay);
        crate::plot::write_animation(&animation, Path::new(&file.value))
            .map_err(|e| Diagnostics::from(CommandError::Plot(e).at(file.span)))?;
        Ok(Report::Wrote {
            path: file.value.clone(),
            content: Written::Animation { frames: count, fps: 100.0 / f64::from(delay), from: first, to: last },
        })
    }
}

/// Writes a figure; an error points at the file name (or the command).
pub(super) fn write(fig: &crate::plot::Figure, file: &str, to: Option<&StrLit>, span: Span) -> Result<(), Diagnostics> {
    crate::plot::write_figure(fig, Path::new(file))
        .map_err(|e| Diagnostics::from(CommandError::Plot(e).at(to.map_or(span, |f| f.span))))
}
