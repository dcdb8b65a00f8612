//! What phase portraits need from a compiled system: the energy landscape
//! of a one-coordinate conservative system (its equilibria on the q axis,
//! the separatrix levels through the unstable ones, and a velocity window
//! that shows them) and the trajectories started around a run.

use std::f64::consts::PI;

use crate::numeric::ode::{Method, Monitor, Options};
use crate::numeric::roots::{Extremum, bisect, golden_section};

use super::compiled::CompiledSystem;
use super::run::simulate;

/// Samples along q when looking for the equilibria of h(q, 0).
const LINE_SAMPLES: usize = 801;

/// The energy landscape of a one-coordinate system with h conserved, over a
/// window in q.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyLandscape {
    /// The window in q.
    pub q_range: (f64, f64),
    /// The window in q' is (−v_max, v_max): the path's, and high enough to
    /// show every separatrix over the wells.
    pub v_max: f64,
    /// The equilibria inside the window (the extrema of h(q, 0)), in
    /// increasing q, each with whether it is unstable (a maximum).
    pub equilibria: Vec<(f64, bool)>,
    /// The levels of h through the unstable equilibria, distinct.
    pub separatrix_levels: Vec<f64>,
}

/// The landscape of `compiled` (one coordinate, h conserved) over the
/// window `(q_lo, q_hi)`, with the velocity window high enough for a path
/// of (q, q') points.
pub fn energy_landscape(compiled: &CompiledSystem, path: &[(f64, f64)], (q_lo, q_hi): (f64, f64)) -> EnergyLandscape {
    let h = |q: f64, v: f64| compiled.energy_at(0.0, &[q, v], &mut [0.0; 3]);
    let qs: Vec<f64> = (0..LINE_SAMPLES).map(|k| q_lo + (q_hi - q_lo) * k as f64 / (LINE_SAMPLES - 1) as f64).collect();
    let rest = |q: f64| h(q, 0.0);
    let hs: Vec<f64> = qs.iter().map(|&q| rest(q)).collect();
    let mut equilibria: Vec<(f64, bool)> = Vec::new();
    for k in 1..LINE_SAMPLES - 1 {
        let (a, b, c) = (hs[k - 1], hs[k], hs[k + 1]);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) {
            continue;
        }
        if b > a && b >= c {
            equilibria.push((golden_section(&rest, qs[k - 1], qs[k + 1], Extremum::Maximum), true));
        } else if b < a && b <= c {
            equilibria.push((golden_section(&rest, qs[k - 1], qs[k + 1], Extremum::Minimum), false));
        }
    }
    let mut separatrix_levels: Vec<f64> = Vec::new();
    for &(q, unstable) in &equilibria {
        let level = rest(q);
        if unstable && !separatrix_levels.iter().any(|l| (l - level).abs() <= 1e-9 * level.abs().max(1.0)) {
            separatrix_levels.push(level);
        }
    }
    let mut v_max = path.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
    for &level in &separatrix_levels {
        for &(q, unstable) in &equilibria {
            if !unstable
                && rest(q) < level
                && let Some(v) = speed_at_level(&h, q, level)
            {
                v_max = v_max.max(v);
            }
        }
    }
    let v_max = if v_max > 0.0 { 1.25 * v_max } else { 1.0 };
    EnergyLandscape { q_range: (q_lo, q_hi), v_max, equilibria, separatrix_levels }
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

/// `count` trajectories started on the ellipse `window` (centre and
/// half-width of q_c and of q_c') in the (q_c, q_c') plane, the rest of the
/// state as in `start`, integrated over `span` with `method`; each as its
/// (q_c, q_c') path. A run that cannot start is left out; the monitor can
/// stop them (what was computed is kept).
#[allow(clippy::too_many_arguments)]
pub fn nearby_trajectories(
    compiled: &CompiledSystem,
    start: &[f64],
    c: usize,
    [(qc, rq), (vc, rv)]: [(f64, f64); 2],
    (t0, t1): (f64, f64),
    method: Method,
    count: usize,
    monitor: &mut dyn Monitor,
) -> Vec<Vec<Vec<f64>>> {
    let n = compiled.n;
    if t1 <= t0 || start.len() != 2 * n {
        return Vec::new();
    }
    let options = Options::new(t0, t1).with_dt((t1 - t0) / 600.0).with_tolerances(1e-8, 1e-8).with_max_steps(200_000);
    let mut family = Vec::new();
    for k in 0..count {
        let phi = 2.0 * PI * (k as f64 + 0.5) / count as f64;
        let mut y0 = start.to_vec();
        y0[c] = qc + rq * phi.cos();
        y0[n + c] = vc + rv * phi.sin();
        if let Ok(run) = simulate(compiled, &y0, method, &options, monitor) {
            let interrupted = matches!(run.outcome.stop, crate::numeric::ode::StopReason::Interrupted { .. });
            family.push(run.outcome.trajectory.iter().map(|(_, y)| y.to_vec()).collect());
            if interrupted {
                break;
            }
        }
    }
    family
}
