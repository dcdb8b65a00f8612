//! `animate "FILE.gif" [fps N] [duration S]`: the particles of the model
//! moving along the last trajectory, in real time from its start.
//!
//! Which rods are drawn:
//! - from particle i to a later particle j when j's position is i's plus
//!   something that does not depend on any coordinate i's position depends
//!   on (r2 = r1 + l2·(sin θ2, −cos θ2) hangs from r1; decided symbolically
//!   on r_j − r_i, the latest such i wins);
//! - otherwise, from the origin to a particle whose distance from the origin
//!   stays fixed along the whole animation (a pendulum's pivot).
//!
//! 2-D positions are drawn as (x, y); 3-D positions are projected onto the
//! two axes along which the particles move the most.

use std::path::Path;

use crate::plot::{Anchor, Animation, Body, Link};
use crate::symbolic::{ExprArena, ExprId};
use crate::syntax::ast::{Command, Expr, StrLit};
use crate::syntax::diagnostic::Diagnostic;

use super::Session;
use super::plot::{Evaluator, Samples, no_model, plot_error};
use super::report::Report;

/// Frames per second when `fps` is not given.
pub const DEFAULT_FPS: f64 = 25.0;
/// The longest default animation (seconds); `duration` may ask for more.
pub const DEFAULT_MAX_DURATION: f64 = 10.0;

impl Session {
    /// Runs `animate`.
    pub(crate) fn animate_command(
        &mut self,
        file: &StrLit,
        fps: Option<&Expr>,
        duration: Option<&Expr>,
        cmd: &Command,
    ) -> Result<Report, Diagnostic> {
        let ext = Path::new(&file.value).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if ext.as_deref() != Some("gif") {
            return Err(Diagnostic::error(
                file.span,
                format!("an animation is written as a GIF, not `{}`", file.value),
            )
            .with_hint("give a file name ending in `.gif`"));
        }
        if self.system.is_none() {
            return Err(no_model(cmd.span));
        }
        let fps = match fps {
            None => DEFAULT_FPS,
            Some(e) => {
                let f = self.constant(e, "`fps`")?;
                if !(1.0..=50.0).contains(&f) {
                    return Err(Diagnostic::error(e.span, format!("`fps` must be between 1 and 50, not {f}"))
                        .with_hint("GIF viewers do not show more than 50 frames per second"));
                }
                f
            }
        };
        let asked = match duration {
            None => None,
            Some(e) => {
                let d = self.constant(e, "`duration`")?;
                if d <= 0.0 {
                    return Err(Diagnostic::error(e.span, "`duration` must be positive"));
                }
                Some((d, e.span))
            }
        };
        let (sim, compiled) = self.run_for_plot(cmd.span)?;
        let system = self.system.as_ref().ok_or_else(|| no_model(cmd.span))?;
        let model = &system.model;
        if model.points.is_empty() {
            return Err(Diagnostic::error(cmd.span, "the model has no particles to animate")
                .with_hint("`animate` draws `particle`s; `plot r.y vs r.x` draws the path of any point"));
        }
        let samples = Samples::stored(&sim, &compiled);
        let (t0, t1) = (samples.t[0], samples.t[samples.len() - 1]);
        let span = t1 - t0;
        let duration = match asked {
            Some((d, at)) if d > span * (1.0 + 1e-9) + 1e-12 => {
                return Err(Diagnostic::error(at, format!("the last run covers only {span} s"))
                    .with_hint("simulate for longer, or ask for a shorter `duration`"));
            }
            Some((d, _)) => d,
            None => span.min(DEFAULT_MAX_DURATION),
        };
        // GIF frame delays are whole hundredths of a second.
        let delay = (100.0 / fps).round().max(2.0) as u16;
        let step = f64::from(delay) / 100.0;
        let frames = (duration / step + 1e-9).floor() as usize + 1;
        let eval = Evaluator::new(model, &compiled.params);
        let arena = &model.arena;
        let mut y = vec![0.0; 2 * compiled.n];
        let mut times = Vec::with_capacity(frames);
        let mut full: Vec<Vec<Vec<f64>>> = Vec::with_capacity(frames);
        for k in 0..frames {
            let t = (t0 + k as f64 * step).min(t1);
            samples.state_at(t, &mut y);
            let at_t: Vec<Vec<f64>> = model
                .points
                .iter()
                .map(|p| p.position.iter().map(|&e| eval.value(arena, e, t, &y, &[])).collect())
                .collect();
            if let Some((p, _)) = model.points.iter().zip(&at_t).find(|(_, r)| r.iter().any(|x| !x.is_finite())) {
                return Err(Diagnostic::error(
                    cmd.span,
                    format!("the position of `{}` is undefined at t = {t}", p.name),
                ));
            }
            times.push(t);
            full.push(at_t);
        }
        let (axes, labels) = projection(&full);
        let positions: Vec<Vec<(f64, f64)>> = full
            .iter()
            .map(|frame| {
                frame
                    .iter()
                    .map(|r| (r.get(axes.0).copied().unwrap_or(0.0), r.get(axes.1).copied().unwrap_or(0.0)))
                    .collect()
            })
            .collect();
        let params = &compiled.params;
        let masses: Vec<f64> = model.points.iter().map(|p| model.eval_constant(p.mass, params)).collect();
        let heaviest = masses.iter().copied().filter(|m| m.is_finite() && *m > 0.0).fold(0.0, f64::max);
        let bodies = model
            .points
            .iter()
            .zip(&masses)
            .map(|(p, &m)| Body {
                name: p.name.clone(),
                relative_mass: if heaviest > 0.0 && m.is_finite() && m > 0.0 { m / heaviest } else { 1.0 },
            })
            .collect();
        let mut arena = model.arena.clone();
        let coord_symbols: Vec<_> = model.coords.iter().map(|c| c.q).collect();
        let positions_exprs: Vec<Vec<ExprId>> = model.points.iter().map(|p| p.position.clone()).collect();
        let links = links(&mut arena, &coord_symbols, &positions_exprs, &full);
        let names: Vec<&str> = model.points.iter().map(|p| p.name.as_str()).collect();
        let animation = Animation {
            title: names.join(", "),
            x_label: labels.0.into(),
            y_label: labels.1.into(),
            bodies,
            links,
            times,
            positions,
            frame_delay: delay,
        };
        crate::plot::write_animation(&animation, Path::new(&file.value)).map_err(|e| plot_error(e, file.span))?;
        Ok(Report::Wrote {
            path: file.value.clone(),
            what: format!(
                "animation, {frames} frames at {} fps, t = {} to {} s",
                crate::plot::modes::significant(100.0 / f64::from(delay), 3),
                crate::plot::modes::significant(t0, 4),
                crate::plot::modes::significant(t0 + (frames - 1) as f64 * step, 4)
            ),
        })
    }
}

/// The two position components drawn, and their axis names: (x, y) in the
/// plane; for 3-D, the two along which the particles move the most.
fn projection(frames: &[Vec<Vec<f64>>]) -> ((usize, usize), (&'static str, &'static str)) {
    let dim = frames.iter().flatten().map(Vec::len).max().unwrap_or(2);
    if dim < 3 {
        return ((0, 1), ("x", "y"));
    }
    let extent = |axis: usize| {
        let values = frames.iter().flatten().filter_map(|r| r.get(axis)).filter(|v| v.is_finite());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        if hi >= lo { hi - lo } else { 0.0 }
    };
    let e = [extent(0), extent(1), extent(2)];
    let names = ["x", "y", "z"];
    let dropped = (0..3).min_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap_or(2);
    let kept: Vec<usize> = (0..3).filter(|&a| a != dropped).collect();
    ((kept[0], kept[1]), (names[kept[0]], names[kept[1]]))
}

/// The rods to draw (see the module documentation for the rule).
fn links(
    arena: &mut ExprArena,
    coords: &[crate::symbolic::SymbolId],
    positions: &[Vec<ExprId>],
    frames: &[Vec<Vec<f64>>],
) -> Vec<Link> {
    let depends = |arena: &ExprArena, es: &[ExprId]| -> Vec<bool> {
        coords.iter().map(|&q| es.iter().any(|&e| arena.depends_on(e, q))).collect()
    };
    let mut links = Vec::new();
    for j in 0..positions.len() {
        let dj = depends(arena, &positions[j]);
        let mut parent = None;
        for i in (0..j).rev() {
            if positions[i].len() != positions[j].len() {
                continue;
            }
            let di = depends(arena, &positions[i]);
            if !di.iter().any(|&d| d) || di.iter().zip(&dj).any(|(&a, &b)| a && !b) {
                continue;
            }
            let diff: Vec<ExprId> = positions[j].iter().zip(&positions[i]).map(|(&a, &b)| arena.sub(a, b)).collect();
            let dd = depends(arena, &diff);
            if !dd.iter().zip(&di).any(|(&a, &b)| a && b) {
                parent = Some(i);
                break;
            }
        }
        match parent {
            Some(i) => links.push(Link { from: Anchor::Body(i), to: j }),
            None if fixed_distance_from_origin(frames, j) => links.push(Link { from: Anchor::Origin, to: j }),
            None => {}
        }
    }
    links
}

/// Whether particle j stays at a fixed, non-zero distance from the origin.
fn fixed_distance_from_origin(frames: &[Vec<Vec<f64>>], j: usize) -> bool {
    let norms: Vec<f64> = frames.iter().map(|f| f[j].iter().map(|x| x * x).sum::<f64>().sqrt()).collect();
    let (lo, hi) = norms.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    frames.len() > 1 && lo.is_finite() && hi.is_finite() && hi > 0.0 && (hi - lo) <= 1e-6 * hi
}
