//! What phase portraits and animations draw, as data: the energy levels of
//! a one-coordinate conservative system with its separatrices, the
//! trajectories started around the last run, and the particles' positions
//! frame by frame with the rods between them. The session turns these into
//! figures.
//!
//! Which rods an animation draws:
//! - from particle i to a later particle j when j's position is i's plus
//!   something that does not depend on any coordinate i's position depends
//!   on (r2 = r1 + l2·(sin θ2, −cos θ2) hangs from r1; decided symbolically
//!   on r_j − r_i, the latest such i wins);
//! - otherwise, from the origin to a particle whose distance from the origin
//!   stays fixed along the whole animation (a pendulum's pivot).
//!
//! 2-D positions are drawn as (x, y); 3-D positions are projected onto the
//! two axes along which the particles move the most.

use std::f64::consts::PI;

use crate::Error;
use std::sync::Arc;

use crate::derive::{StateValues, System, Valuation};
use crate::numeric::ode::Monitor;
use crate::plot::contour::{Grid, level_sets};
use crate::simulation::portrait::{energy_landscape, nearby_trajectories};
use crate::simulation::{CompiledSystem, Samples};
use crate::symbolic::{ExprArena, ExprId, SymbolId};

use super::Engine;
use super::error::{EngineError, TrajectoryUse};

/// Grid of the level-set portrait (q × q').
const GRID: (usize, usize) = (241, 181);
/// Levels drawn besides the separatrices.
const LEVELS: usize = 13;

/// The level sets of h(q, q') of a one-coordinate conservative system.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyPortrait {
    /// The window in q.
    pub q_range: (f64, f64),
    /// The window on the vertical axis (q', or p_q).
    pub y_range: (f64, f64),
    /// Curves h = const at evenly spaced levels (in √(h − h_min)).
    pub levels: Vec<Vec<(f64, f64)>>,
    /// The curves through the unstable equilibria.
    pub separatrices: Vec<Vec<(f64, f64)>>,
    /// How many distinct separatrix levels there are.
    pub separatrix_levels: usize,
    /// The equilibria (q, and q' = 0 or the momentum there), each with whether it is unstable.
    pub equilibria: Vec<(f64, f64, bool)>,
    /// The last run's path, an angle's wrapped into one period (broken where it wraps).
    pub trajectory: Vec<Vec<(f64, f64)>>,
    /// The cyclic momenta held (by coordinate), when h is a reduced system's.
    pub momenta: Vec<(String, f64)>,
}

/// What the vertical axis of a phase portrait shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseAxis {
    /// The velocity q'.
    Velocity,
    /// The momentum p_q = ∂L/∂q'.
    Momentum,
}

/// The kernels a phase portrait is drawn with (see `Engine::portrait_kernels`).
struct PortraitKernels {
    /// The system: the model's, or the reduced one.
    system: Arc<System>,
    /// Its symbols' slots.
    valuation: Valuation,
    /// Its kernels.
    compiled: CompiledSystem,
    /// The plotted coordinate's index in them.
    index: usize,
    /// The model's coordinates kept by the reduction, when reduced.
    kept: Option<Vec<usize>>,
    /// The cyclic momenta held, by coordinate.
    momenta: Vec<(String, f64)>,
}

impl PortraitKernels {
    /// The momentum of the plotted coordinate at a state (q, q') of the kernels' system.
    fn momentum(&self, y: &[f64], params: &[f64]) -> f64 {
        let n = self.compiled.n;
        let Some(&p) = self.system.momenta.get(self.index) else { return f64::NAN };
        let at = StateValues { t: 0.0, params, q: &y[..n], v: &y[n..], acc: None, multipliers: None };
        self.valuation.eval(&self.system.model.arena, p, &at)
    }
}

/// The ellipse the nearby starts lie on: centre and half-width of q_c and of
/// q_c' over the samples.
fn phase_window(samples: &Samples, c: usize) -> [(f64, f64); 2] {
    let n = samples.n;
    let range = |i: usize| {
        let (lo, hi) = (0..samples.len())
            .map(|k| samples.state(k)[i])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        ((lo + hi) / 2.0, if hi > lo { 0.45 * (hi - lo) } else { 0.5 })
    };
    [range(c), range(n + c)]
}

/// A rod an animation draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rod {
    /// The particle it hangs from, or `None` for the origin.
    pub from: Option<usize>,
    /// The particle at its end.
    pub to: usize,
}

/// The particles of a model along the last run, frame by frame.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationFrames {
    /// The particles' names.
    pub names: Vec<String>,
    /// Each particle's mass relative to the heaviest (1 when not positive and finite).
    pub relative_masses: Vec<f64>,
    /// The frame times.
    pub times: Vec<f64>,
    /// Per frame, each particle's position on the drawn axes.
    pub positions: Vec<Vec<(f64, f64)>>,
    /// The position components drawn (0 = x, 1 = y, 2 = z).
    pub axes: (usize, usize),
    /// The rods between particles (or from the origin).
    pub rods: Vec<Rod>,
}

impl Engine {
    /// The kernels a phase portrait of coordinate `c` is drawn with: the
    /// model's own, or, when it has cyclic coordinates (other than `c`),
    /// those of the model reduced by them with their momenta held at their
    /// `init` values, so that every trajectory drawn is one of the same
    /// reduced system (the last run's); with the index of `c` in them and
    /// the momenta held.
    fn portrait_kernels(&mut self, c: usize) -> Result<PortraitKernels, Error> {
        let system = self.loaded()?.system.clone();
        let cyclic = crate::analysis::reducible_coordinates(&system);
        let reduction = if cyclic.is_empty() || cyclic.contains(&c) {
            None
        } else {
            let values = self.held_momenta(&super::settings::SearchSettings::default())?;
            let reduction = crate::analysis::reduce(&system, &cyclic, &values)?;
            reduction.system.map(|reduced| (reduced, reduction.kept, values))
        };
        let Some((reduced, kept, values)) = reduction else {
            return Ok(PortraitKernels {
                valuation: Valuation::of(&system),
                system,
                compiled: self.compiled()?.clone(),
                index: c,
                kept: None,
                momenta: Vec::new(),
            });
        };
        let compiled = CompiledSystem::compile(&reduced, self.parameter_values())?;
        let index = kept.iter().position(|&a| a == c).unwrap_or(0);
        let momenta = cyclic.iter().zip(&values).map(|(&a, &p)| (system.model.coords[a].name.clone(), p)).collect();
        Ok(PortraitKernels {
            valuation: Valuation::of(&reduced),
            system: Arc::new(reduced),
            compiled,
            index,
            kept: Some(kept),
            momenta,
        })
    }

    /// The momentum p_c along the samples of the last run (q, q' of the model).
    ///
    /// # Errors
    ///
    /// [`EngineError::UndefinedOnTrajectory`] where it is not finite.
    pub fn momentum_along(&self, c: usize, samples: &Samples) -> Result<Vec<f64>, Error> {
        let loaded = self.loaded()?;
        let params = self.parameter_values();
        let Some(&p) = loaded.system.momenta.get(c) else { return Ok(Vec::new()) };
        let n = samples.n;
        let mut out = Vec::with_capacity(samples.len());
        for k in 0..samples.len() {
            let y = samples.state(k);
            let at =
                StateValues { t: samples.t[k], params: &params, q: &y[..n], v: &y[n..], acc: None, multipliers: None };
            let value = loaded.valuation.eval(&loaded.system.model.arena, p, &at);
            if !value.is_finite() {
                return Err(EngineError::UndefinedOnTrajectory { index: 0, t: samples.t[k] }.into());
            }
            out.push(value);
        }
        Ok(out)
    }

    /// The level sets of h of the system coordinate `c` moves in, when it
    /// is one-dimensional and conservative: a one-coordinate model, or one
    /// whose other coordinates are cyclic (then h is the reduced system's
    /// energy, the Routhian's, with the cyclic momenta held at their `init`
    /// values); around a path of (q, q') points (over one period and a bit
    /// for an angle), or over `window` of q when given; `None` for any
    /// other system.
    ///
    /// # Errors
    ///
    /// As [`Engine::compiled`], and [`EngineError::UndefinedMomentum`].
    pub fn energy_portrait(
        &mut self,
        c: usize,
        path: &[(f64, f64)],
        window: Option<(f64, f64)>,
        axis: PhaseAxis,
    ) -> Result<Option<EnergyPortrait>, Error> {
        let system = self.loaded()?.system.clone();
        let Some(coord) = system.model.coords.get(c) else { return Ok(None) };
        let angle = coord.angle;
        let kernels = self.portrait_kernels(c)?;
        let compiled = &kernels.compiled;
        if compiled.n != 1 || !compiled.energy_conserved {
            return Ok(None);
        }
        let q_range = if let Some(window) = window {
            window
        } else if angle {
            (-1.15 * PI, 1.15 * PI)
        } else {
            crate::plot::padded_range(path.iter().map(|p| p.0), 0.3).unwrap_or((-1.0, 1.0))
        };
        let landscape = energy_landscape(compiled, path, q_range);
        let v_max = landscape.v_max;
        let h = |q: f64, v: f64| compiled.energy_at(0.0, &[q, v], &mut [0.0; 3]);
        let grid = Grid::sample(q_range, (-v_max, v_max), GRID, &mut |q, v| h(q, v));
        let finite = || grid.z.iter().copied().filter(|z| z.is_finite());
        let (z_lo, z_hi) = (finite().fold(f64::INFINITY, f64::min), finite().fold(f64::NEG_INFINITY, f64::max));
        let mut levels = Vec::new();
        if z_lo < z_hi {
            // Evenly spaced in √(h − h_min), so the curves are evenly spaced in q'.
            for k in 1..=LEVELS {
                let level = z_lo + (z_hi - z_lo) * (k as f64 / (LEVELS + 1) as f64).powi(2);
                if landscape.separatrix_levels.iter().all(|s| (s - level).abs() > 0.01 * (z_hi - z_lo)) {
                    levels.push(level);
                }
            }
        }
        let params = self.parameter_values();
        let to_axis = |curves: Vec<Vec<(f64, f64)>>| -> Vec<Vec<(f64, f64)>> {
            match axis {
                PhaseAxis::Velocity => curves,
                PhaseAxis::Momentum => curves
                    .into_iter()
                    .map(|curve| curve.into_iter().map(|(q, v)| (q, kernels.momentum(&[q, v], &params))).collect())
                    .collect(),
            }
        };
        let levels = to_axis(levels.iter().flat_map(|&l| level_sets(&grid, l)).collect());
        let separatrices = to_axis(landscape.separatrix_levels.iter().flat_map(|&l| level_sets(&grid, l)).collect());
        let trajectory = to_axis(if angle { wrapped(path) } else { vec![path.to_vec()] });
        let rest = |q: f64| if axis == PhaseAxis::Momentum { kernels.momentum(&[q, 0.0], &params) } else { 0.0 };
        let equilibria = landscape.equilibria.iter().map(|&(q, unstable)| (q, rest(q), unstable)).collect();
        let y_range = match axis {
            PhaseAxis::Velocity => (-v_max, v_max),
            PhaseAxis::Momentum => {
                let ps = levels.iter().chain(&separatrices).chain(&trajectory).flatten().map(|p| p.1);
                crate::plot::padded_range(ps, 0.05).unwrap_or((-v_max, v_max))
            }
        };
        Ok(Some(EnergyPortrait {
            q_range,
            y_range,
            levels,
            separatrices,
            separatrix_levels: landscape.separatrix_levels.len(),
            equilibria,
            trajectory,
            momenta: kernels.momenta,
        }))
    }

    /// `count` trajectories started on an ellipse around the last run in
    /// the (q_c, q_c') plane, each as its (q_c, q_c') path; with cyclic
    /// coordinates, in the reduced system (their momenta held at their
    /// `init` values, as in the run). The monitor can stop them, keeping
    /// those computed.
    ///
    /// # Errors
    ///
    /// As [`Engine::samples`].
    pub fn nearby_trajectories(
        &mut self,
        coordinate: usize,
        samples: &Samples,
        count: usize,
        axis: PhaseAxis,
        monitor: &mut dyn Monitor,
    ) -> Result<Vec<Vec<(f64, f64)>>, Error> {
        let (sim, _) = self.run_and_kernels(TrajectoryUse::Plot)?;
        let kernels = self.portrait_kernels(coordinate)?;
        if samples.len() == 0 {
            return Ok(Vec::new());
        }
        let start = samples.state(0);
        // The run's start in the kernels' coordinates.
        let n = samples.n;
        let start: Vec<f64> = match &kernels.kept {
            None => start.to_vec(),
            Some(kept) => kept.iter().map(|&a| start[a]).chain(kept.iter().map(|&a| start[n + a])).collect(),
        };
        let window = phase_window(samples, coordinate);
        let span = (samples.t[0], samples.t[samples.len() - 1]);
        let family =
            nearby_trajectories(&kernels.compiled, &start, kernels.index, window, span, sim.method, count, monitor);
        let (c, m) = (kernels.index, kernels.compiled.n);
        let params = self.parameter_values();
        Ok(family
            .into_iter()
            .map(|states| {
                states
                    .iter()
                    .map(|y| match axis {
                        PhaseAxis::Velocity => (y[c], y[m + c]),
                        PhaseAxis::Momentum => (y[c], kernels.momentum(y, &params)),
                    })
                    .collect()
            })
            .collect())
    }

    /// The particles along the last run, at frames `step` apart from its
    /// start, for `duration` seconds (default: the whole run, at most
    /// `longest_default`).
    ///
    /// # Errors
    ///
    /// [`EngineError::NoParticles`], [`EngineError::AnimationTooLong`] for a
    /// duration beyond the run, [`EngineError::PositionUndefined`], and as
    /// [`Engine::samples`].
    pub fn animation(
        &mut self,
        step: f64,
        duration: Option<f64>,
        longest_default: f64,
    ) -> Result<AnimationFrames, Error> {
        let (sim, compiled) = self.run_and_kernels(TrajectoryUse::Plot)?;
        let loaded = self.loaded()?;
        let model = &loaded.system.model;
        if model.points.is_empty() {
            return Err(EngineError::NoParticles.into());
        }
        let samples = Samples::stored(&sim, &compiled);
        let (t0, t1) = (samples.t[0], samples.t[samples.len() - 1]);
        let span = t1 - t0;
        let duration = match duration {
            Some(d) if d > span * (1.0 + 1e-9) + 1e-12 => {
                return Err(EngineError::AnimationTooLong { duration: span }.into());
            }
            Some(d) => d,
            None => span.min(longest_default),
        };
        let frames = (duration / step + 1e-9).floor() as usize + 1;
        let n = compiled.n;
        let mut y = vec![0.0; 2 * n];
        let mut times = Vec::with_capacity(frames);
        let mut full: Vec<Vec<Vec<f64>>> = Vec::with_capacity(frames);
        for k in 0..frames {
            let t = (t0 + k as f64 * step).min(t1);
            samples.state_at(t, &mut y);
            let at = StateValues { t, params: &compiled.params, q: &y[..n], v: &y[n..], acc: None, multipliers: None };
            let at_t: Vec<Vec<f64>> = model
                .points
                .iter()
                .map(|p| p.position.iter().map(|&e| loaded.valuation.eval(&model.arena, e, &at)).collect())
                .collect();
            if let Some((p, _)) = model.points.iter().zip(&at_t).find(|(_, r)| r.iter().any(|x| !x.is_finite())) {
                return Err(EngineError::PositionUndefined { name: p.name.clone(), t }.into());
            }
            times.push(t);
            full.push(at_t);
        }
        let axes = projection(&full);
        let positions = full
            .iter()
            .map(|frame| {
                frame
                    .iter()
                    .map(|r| (r.get(axes.0).copied().unwrap_or(0.0), r.get(axes.1).copied().unwrap_or(0.0)))
                    .collect()
            })
            .collect();
        let masses: Vec<f64> = model.points.iter().map(|p| model.eval_constant(p.mass, &compiled.params)).collect();
        let heaviest = masses.iter().copied().filter(|m| m.is_finite() && *m > 0.0).fold(0.0, f64::max);
        let relative_masses = masses
            .iter()
            .map(|&m| if heaviest > 0.0 && m.is_finite() && m > 0.0 { m / heaviest } else { 1.0 })
            .collect();
        let coords: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
        let position_exprs: Vec<Vec<ExprId>> = model.points.iter().map(|p| p.position.clone()).collect();
        let rods = rods(&mut model.arena.scratch(), &coords, &position_exprs, &full);
        Ok(AnimationFrames {
            names: model.points.iter().map(|p| p.name.clone()).collect(),
            relative_masses,
            times,
            positions,
            axes,
            rods,
        })
    }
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
        if let Some(&(last, _)) = out.last().and_then(|p| p.last())
            && (w - last).abs() > PI
        {
            out.push(Vec::new());
        }
        if let Some(p) = out.last_mut() {
            p.push((w, v));
        }
    }
    out
}

/// The two position components drawn: (x, y) in the plane; for 3-D, the
/// two along which the particles move the most.
fn projection(frames: &[Vec<Vec<f64>>]) -> (usize, usize) {
    let dim = frames.iter().flatten().map(Vec::len).max().unwrap_or(2);
    if dim < 3 {
        return (0, 1);
    }
    let extent = |axis: usize| {
        let values = frames.iter().flatten().filter_map(|r| r.get(axis)).filter(|v| v.is_finite());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        if hi >= lo { hi - lo } else { 0.0 }
    };
    let e = [extent(0), extent(1), extent(2)];
    let dropped = (0..3).min_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap_or(2);
    let kept: Vec<usize> = (0..3).filter(|&a| a != dropped).collect();
    (kept[0], kept[1])
}

/// The rods to draw (see the module documentation for the rule).
fn rods(arena: &mut ExprArena, coords: &[SymbolId], positions: &[Vec<ExprId>], frames: &[Vec<Vec<f64>>]) -> Vec<Rod> {
    let depends = |arena: &ExprArena, es: &[ExprId]| -> Vec<bool> {
        coords.iter().map(|&q| es.iter().any(|&e| arena.depends_on(e, q))).collect()
    };
    let mut rods = Vec::new();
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
            Some(i) => rods.push(Rod { from: Some(i), to: j }),
            None if fixed_distance_from_origin(frames, j) => rods.push(Rod { from: None, to: j }),
            None => {}
        }
    }
    rods
}

/// Whether particle j stays at a fixed, non-zero distance from the origin.
fn fixed_distance_from_origin(frames: &[Vec<Vec<f64>>], j: usize) -> bool {
    let norms: Vec<f64> = frames.iter().map(|f| f[j].iter().map(|x| x * x).sum::<f64>().sqrt()).collect();
    let (lo, hi) = norms.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    frames.len() > 1 && lo.is_finite() && hi.is_finite() && hi > 0.0 && (hi - lo) <= 1e-6 * hi
}
