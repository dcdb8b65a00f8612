//! `plot phase q [grid]` (`plot potential` is in `potential.rs`).
//!
//! - `plot phase q`: q' against q along the last trajectory, its start marked.
//! - `plot phase q grid`, one coordinate and h conserved: level sets of the
//!   energy function h(q, q') over a window around the trajectory (one
//!   period for an angle, the trajectory wrapped into it), the separatrices
//!   (the levels through the unstable equilibria, found as the maxima of
//!   h(q, 0)) highlighted, and the equilibria marked.
//! - `plot phase q grid`, otherwise: a family of trajectories started on an
//!   ellipse around the last one (only q and q' of the plotted coordinate
//!   changed), integrated over the same time span with the same method.

use std::f64::consts::PI;

use crate::numeric::ode::Options;
use crate::plot::contour::{Grid, level_sets};
use crate::plot::{Figure, Marker, MarkerKind, Series, Stroke, padded_range};
use crate::simulation::{CompiledSystem, Simulation, simulate};
use crate::syntax::ast::Ident;
use crate::syntax::diagnostic::Diagnostic;
use crate::syntax::span::Span;

use super::Session;
use super::plot::{MIN_POINTS, Samples, no_model};

/// Samples along q for equilibria (here and in `plot potential`).
pub(super) const LINE_SAMPLES: usize = 801;
/// Grid of the level-set portrait (q × q').
const GRID: (usize, usize) = (241, 181);
/// Trajectories in a family portrait.
const FAMILY: usize = 8;

impl Session {
    /// The index of a coordinate named in a plot command.
    pub(super) fn plot_coordinate(&self, coord: &Ident) -> Result<usize, Diagnostic> {
        let system = self.system.as_ref().ok_or_else(|| no_model(coord.span))?;
        system.model.coord_index(&coord.name).ok_or_else(|| {
            let names: Vec<String> = system.model.coords.iter().map(|c| format!("`{}`", c.name)).collect();
            Diagnostic::error(coord.span, format!("`{}` is not a coordinate", coord.name))
                .with_hint(format!("the coordinates are {}", names.join(", ")))
        })
    }

    /// `plot phase q [grid]`.
    pub(crate) fn phase_figure(
        &mut self,
        coord: &Ident,
        grid: bool,
        span: Span,
    ) -> Result<(Figure, String), Diagnostic> {
        let c = self.plot_coordinate(coord)?;
        let (sim, compiled) = self.run_for_plot(span)?;
        let system = self.system.as_ref().ok_or_else(|| no_model(span))?;
        let angle = system.model.coords[c].angle;
        let n = compiled.n;
        let samples = Samples::from_run(&sim, &compiled, MIN_POINTS);
        let path: Vec<(f64, f64)> =
            (0..samples.len()).map(|k| (samples.state(k)[c], samples.state(k)[n + c])).collect();
        let name = &coord.name;
        let mut figure = Figure::new(format!("phase portrait of {name}"), name.clone(), format!("{name}'"));
        if !grid {
            figure.markers.push(Marker {
                x: path[0].0,
                y: path[0].1,
                label: "start".into(),
                kind: MarkerKind::Neutral,
            });
            figure.series.push(Series::data("last run", path));
            return Ok((figure, format!("phase portrait of {name}, {} points", samples.len())));
        }
        if n == 1 && system.energy_conserved {
            let what = energy_portrait(&mut figure, &compiled, &path, angle);
            return Ok((figure, what));
        }
        // The window is the last run's (the family may wander off, as chaotic ones do).
        figure.x_range = padded_range(path.iter().map(|p| p.0), 0.35);
        figure.y_range = padded_range(path.iter().map(|p| p.1), 0.35);
        let family = trajectory_family(&sim, &compiled, &samples, c);
        let count = family.len();
        figure.series.push(Series { label: Some("nearby starts".into()), paths: family, stroke: Stroke::Faint });
        figure.markers.push(Marker { x: path[0].0, y: path[0].1, label: "start".into(), kind: MarkerKind::Neutral });
        figure.series.push(Series::data("last run", path));
        Ok((figure, format!("phase portrait of {name} with {count} nearby trajectories")))
    }
}

/// A number for a label: 4 significant digits.
pub(super) fn short(x: f64) -> String {
    if x.abs() < 1e-9 { "0".into() } else { crate::plot::modes::significant(x, 4) }
}

/// A root of f in [a, b], where f(a) and f(b) have opposite signs.
pub(super) fn bisect(f: &mut dyn FnMut(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The extremum of f in [a, b] (a maximum when `max`) by golden-section search.
fn golden(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, max: bool) -> f64 {
    let g = |x: f64| if max { -f(x) } else { f(x) };
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut gc, mut gd) = (g(c), g(d));
    for _ in 0..100 {
        if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
    }
    0.5 * (a + b)
}

/// Level sets of h for a one-coordinate conservative system; returns the report text.
fn energy_portrait(figure: &mut Figure, compiled: &CompiledSystem, path: &[(f64, f64)], angle: bool) -> String {
    let h = |q: f64, v: f64| compiled.energy_at(0.0, &[q, v], &mut [0.0; 3]);
    let traj_q = padded_range(path.iter().map(|p| p.0), 0.3).unwrap_or((-1.0, 1.0));
    let (q_lo, q_hi) = if angle { (-1.15 * PI, 1.15 * PI) } else { traj_q };
    // Equilibria: the extrema of h(q, 0) inside the window.
    let qs: Vec<f64> = (0..LINE_SAMPLES).map(|k| q_lo + (q_hi - q_lo) * k as f64 / (LINE_SAMPLES - 1) as f64).collect();
    let hs: Vec<f64> = qs.iter().map(|&q| h(q, 0.0)).collect();
    let rest = |q: f64| h(q, 0.0);
    let mut equilibria: Vec<(f64, bool)> = Vec::new();
    for k in 1..LINE_SAMPLES - 1 {
        let (a, b, c) = (hs[k - 1], hs[k], hs[k + 1]);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) {
            continue;
        }
        if b > a && b >= c {
            equilibria.push((golden(&rest, qs[k - 1], qs[k + 1], true), true));
        } else if b < a && b <= c {
            equilibria.push((golden(&rest, qs[k - 1], qs[k + 1], false), false));
        }
    }
    let mut separatrix_levels: Vec<f64> = Vec::new();
    for &(q, unstable) in &equilibria {
        let level = rest(q);
        if unstable && !separatrix_levels.iter().any(|l| (l - level).abs() <= 1e-9 * level.abs().max(1.0)) {
            separatrix_levels.push(level);
        }
    }
    // Velocity window: the trajectory's, and high enough to show every separatrix over the wells.
    let mut v_max = path.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
    for &level in &separatrix_levels {
        for &(q, unstable) in &equilibria {
            if !unstable && rest(q) < level {
                if let Some(v) = speed_at_level(&h, q, level) {
                    v_max = v_max.max(v);
                }
            }
        }
    }
    let v_max = if v_max > 0.0 { 1.25 * v_max } else { 1.0 };
    let grid = Grid::sample((q_lo, q_hi), (-v_max, v_max), GRID, &mut |q, v| h(q, v));
    let finite = || grid.z.iter().copied().filter(|z| z.is_finite());
    let (z_lo, z_hi) = (finite().fold(f64::INFINITY, f64::min), finite().fold(f64::NEG_INFINITY, f64::max));
    let mut levels = Vec::new();
    if z_lo < z_hi {
        // Evenly spaced in √(h − h_min), so the curves are evenly spaced in q'.
        for k in 1..14 {
            let level = z_lo + (z_hi - z_lo) * (k as f64 / 14.0).powi(2);
            if separatrix_levels.iter().all(|s| (s - level).abs() > 0.01 * (z_hi - z_lo)) {
                levels.push(level);
            }
        }
    }
    let faint: Vec<Vec<(f64, f64)>> = levels.iter().flat_map(|&l| level_sets(&grid, l)).collect();
    figure.series.push(Series { label: Some("h = const".into()), paths: faint, stroke: Stroke::Faint });
    let separatrices: Vec<Vec<(f64, f64)>> = separatrix_levels.iter().flat_map(|&l| level_sets(&grid, l)).collect();
    if !separatrices.is_empty() {
        figure.series.push(Series { label: Some("separatrix".into()), paths: separatrices, stroke: Stroke::Highlight });
    }
    let trajectory = if angle { wrapped(path) } else { vec![path.to_vec()] };
    figure.series.push(Series { label: Some("last run".into()), paths: trajectory, stroke: Stroke::Data });
    for &(q, unstable) in &equilibria {
        let (kind, label) = if unstable { (MarkerKind::Unstable, "unstable") } else { (MarkerKind::Stable, "stable") };
        figure.markers.push(Marker { x: q, y: 0.0, label: label.into(), kind });
    }
    figure.x_range = Some((q_lo, q_hi));
    figure.y_range = Some((-v_max, v_max));
    format!(
        "level sets of h, {} separatrix level{}, {} equilibri{}",
        separatrix_levels.len(),
        if separatrix_levels.len() == 1 { "" } else { "s" },
        equilibria.len(),
        if equilibria.len() == 1 { "um" } else { "a" }
    )
}

/// The speed v > 0 with h(q, v) = level, when h(q, 0) < level.
fn speed_at_level(h: &dyn Fn(f64, f64) -> f64, q: f64, level: f64) -> Option<f64> {
    let mut hi = 1.0;
    for _ in 0..60 {
        if h(q, hi) > level {
            return Some(bisect(&mut |v| h(q, v) - level, 0.0, hi));
        }
        hi *= 2.0;
    }
    None
}

/// An angle's path wrapped into (−π, π], broken where it wraps.
fn wrapped(path: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let wrap = |q: f64| {
        let r = (q + PI).rem_euclid(2.0 * PI) - PI;
        if r <= -PI { r + 2.0 * PI } else { r }
    };
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(q, v) in path {
        let w = wrap(q);
        if let Some(&(last, _)) = out.last().and_then(|p| p.last()) {
            if (w - last).abs() > PI {
                out.push(Vec::new());
            }
        }
        if let Some(p) = out.last_mut() {
            p.push((w, v));
        }
    }
    out
}

/// Trajectories started on an ellipse around the last run in the (q_c, q_c') plane.
fn trajectory_family(sim: &Simulation, compiled: &CompiledSystem, samples: &Samples, c: usize) -> Vec<Vec<(f64, f64)>> {
    let n = compiled.n;
    let len = samples.len();
    let (t0, t1) = (samples.t[0], samples.t[len - 1]);
    if t1 <= t0 {
        return Vec::new();
    }
    let range = |i: usize| {
        let (lo, hi) = (0..len)
            .map(|k| samples.state(k)[i])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        ((lo + hi) / 2.0, if hi > lo { 0.45 * (hi - lo) } else { 0.5 })
    };
    let ((qc, rq), (vc, rv)) = (range(c), range(n + c));
    let options = Options::new(t0, t1).with_dt((t1 - t0) / 600.0).with_tolerances(1e-8, 1e-8).with_max_steps(200_000);
    let mut family = Vec::new();
    for k in 0..FAMILY {
        let phi = 2.0 * PI * (k as f64 + 0.5) / FAMILY as f64;
        let mut y0 = samples.state(0).to_vec();
        y0[c] = qc + rq * phi.cos();
        y0[n + c] = vc + rv * phi.sin();
        let mut keep_going = |_t: f64| !super::interrupt::requested();
        if let Ok(run) = simulate(compiled, &y0, sim.method, &options, &mut keep_going) {
            family.push(run.outcome.trajectory.iter().map(|(_, y)| (y[c], y[n + c])).collect());
        }
    }
    family
}
