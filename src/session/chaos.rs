//! The commands about chaos: `poincare` (the points where the motion
//! crosses a surface, drawn or written as CSV) and `lyapunov` (the
//! exponents of the tangent equations). Arguments are checked where
//! they are written, the engine computes, and its errors are put at the
//! part of the command at fault.

use std::path::Path;

use crate::Error;
use crate::engine::{DEFAULT_OVERLAY_GRID, EngineError, MAX_OVERLAY_GRID, OverlaySettings, SectionSettings};
use crate::syntax::ast::{Expr, Overlay, Section, StrLit};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::span::Span;

use super::Session;
use super::commands::at;
use super::error::CommandError;
use super::output::figure;
use super::report::{Report, Written};

/// The file a section's figure goes to when `plot` is given without `to`.
pub const DEFAULT_SECTION_FIGURE: &str = "poincare.png";

/// Where a section's output goes.
enum SectionFile {
    /// The points as CSV.
    Csv(String),
    /// A figure of the points.
    Figure(String),
}

impl Session {
    /// `poincare EXPR = c [rising|falling] [n N] [plot a vs b] [to "FILE"]`.
    pub(super) fn poincare(&mut self, section: &Section, span: Span) -> Result<Report, Diagnostics> {
        let setting = self.event_setting(&section.condition, false)?;
        let count = self.point_count(section.count.as_ref())?;
        let file = match &section.to {
            None => section.plot.as_ref().map(|_| SectionFile::Figure(DEFAULT_SECTION_FIGURE.into())),
            Some(to) => {
                let ext = Path::new(&to.value).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
                match ext.as_deref() {
                    Some("csv") => Some(SectionFile::Csv(to.value.clone())),
                    Some("png" | "svg") => Some(SectionFile::Figure(to.value.clone())),
                    _ => return Err(CommandError::SectionFile { path: to.value.clone() }.at(to.span).into()),
                }
            }
        };
        let (axes, labels): (Vec<Expr>, Vec<String>) = match &section.plot {
            Some((y, x)) => (vec![y.clone(), x.clone()], vec![self.source_text(y), self.source_text(x)]),
            None if matches!(file, Some(SectionFile::Figure(_))) => {
                self.engine.default_section_axes(&section.condition.expr).into_iter().unzip()
            }
            None => (Vec::new(), Vec::new()),
        };
        let lowered = self.engine.expressions(&axes.iter().collect::<Vec<_>>()).map_err(|e| at(e, span))?;
        if let Some(i) = (0..axes.len()).find(|&i| !lowered.is_scalar(i)) {
            return Err(CommandError::PlottedVector.at(axes[i].span).into());
        }
        let settings = SectionSettings { section: setting, count, values: axes.clone() };
        let (engine, mut watch) = self.engine_and_watch();
        let report = engine.poincare(&settings, &mut watch).map_err(|e| match e {
            e @ Error::Engine(EngineError::UndefinedOnTrajectory { index, .. }) => {
                at(e, axes.get(index).map_or(span, |a| a.span))
            }
            e => at(e, span),
        })?;
        let at_file = |e: CommandError| -> Diagnostics { e.at(section.to.as_ref().map_or(span, |f| f.span)).into() };
        let wrote = match file {
            None => None,
            Some(SectionFile::Csv(path)) => {
                let csv = super::output::csv::render(&report.table(&labels));
                super::files::write_text(&path, &csv).map_err(at_file)?;
                Some((path, Written::SectionPoints { points: report.points.len() }))
            }
            Some(SectionFile::Figure(path)) => {
                let fig = figure::section(&report, &labels);
                crate::plot::write_figure(&fig, Path::new(&path)).map_err(|e| at_file(CommandError::Plot(e)))?;
                Some((path, Written::SectionFigure { points: report.points.len() }))
            }
        };
        Ok(Report::Section { section: report, axes: labels, wrote })
    }

    /// `plot poincare EXPR = c [rising|falling] [A vs B] [energy E] [grid N] [n N]`.
    pub(super) fn plot_poincare(
        &mut self,
        overlay: &Overlay,
        to: Option<&StrLit>,
        span: Span,
    ) -> Result<Report, Diagnostics> {
        let file = self.plot_file(to, DEFAULT_SECTION_FIGURE.into(), span)?;
        let section = self.event_setting(&overlay.condition, false)?;
        let count = self.point_count(overlay.count.as_ref())?;
        let energy = overlay.energy.as_ref().map(|e| self.constant(e, "the energy")).transpose()?;
        let grid = match &overlay.grid {
            None => DEFAULT_OVERLAY_GRID,
            Some(e) => {
                let grid = self.constant(e, "the grid")?;
                if !(1.0..=MAX_OVERLAY_GRID as f64).contains(&grid) || grid.fract() != 0.0 {
                    return Err(CommandError::NotAGridSize { grid, max: MAX_OVERLAY_GRID }.at(e.span).into());
                }
                grid as usize
            }
        };
        let (axes, labels): (Vec<Expr>, Vec<String>) = match &overlay.axes {
            Some((y, x)) => (vec![y.clone(), x.clone()], vec![self.source_text(y), self.source_text(x)]),
            None => self.engine.default_section_axes(&overlay.condition.expr).into_iter().unzip(),
        };
        let settings =
            OverlaySettings { section: SectionSettings { section, count, values: axes.clone() }, energy, grid };
        let (engine, mut watch) = self.engine_and_watch();
        let report = engine.poincare_overlay(&settings, &mut watch).map_err(|e| match e {
            e @ Error::Engine(EngineError::OverlayAxis { index }) => at(e, axes.get(index).map_or(span, |a| a.span)),
            e @ Error::Engine(EngineError::OverlaySurface) => at(e, overlay.condition.expr.span),
            e @ Error::Engine(EngineError::OverlayUnreachable { .. }) => {
                at(e, overlay.energy.as_ref().map_or(span, |e| e.span))
            }
            e => at(e, span),
        })?;
        if report.orbits.is_empty() && report.interrupted {
            return Err(CommandError::NoOrbitDone.at(span).into());
        }
        super::plot::write(&figure::overlay(&report, &labels), &file, to, span)?;
        let content = Written::SectionOverlay {
            orbits: report.orbits.len(),
            points: report.points(),
            skipped: report.skipped,
            energy: report.energy,
            max_deviation: report.max_deviation,
            interrupted: report.interrupted,
        };
        Ok(Report::Wrote { path: file, content })
    }

    /// The number of points of `n N`, checked.
    fn point_count(&self, count: Option<&Expr>) -> Result<Option<usize>, Diagnostics> {
        let Some(e) = count else { return Ok(None) };
        let n = self.constant(e, "the number of points")?;
        if !(1.0..=1e9).contains(&n) || n.fract() != 0.0 {
            return Err(CommandError::NotAPointCount { count: n }.at(e.span).into());
        }
        Ok(Some(n as usize))
    }

    /// `lyapunov [T] [spectrum]`.
    pub(super) fn lyapunov(&mut self, t_end: Option<&Expr>, spectrum: bool, span: Span) -> Result<Report, Diagnostics> {
        let time = t_end.map(|e| self.constant(e, "the time")).transpose()?;
        let (engine, mut watch) = self.engine_and_watch();
        engine.lyapunov(time, spectrum, &mut watch).map(Report::Lyapunov).map_err(|e| match (e, t_end) {
            (e @ Error::Engine(EngineError::LyapunovTime { .. }), Some(t)) => at(e, t.span),
            (e, _) => at(e, span),
        })
    }
}
