//! `plot poincare`: the Poincaré sections of many orbits at one energy —
//! the picture of regular islands in a chaotic sea. The starts lie on the
//! surface `q = c`, on a grid over the two plotted components of the state
//! (coordinates or velocities), with q' solved from the energy (h is
//! quadratic in it) on the side the crossings go; grid points where the
//! energy cannot be reached are skipped. The other components keep their
//! initial values. Each orbit's section is taken as `poincare` takes one
//! (the last `simulate`'s settings), the orbits in parallel as a sweep's
//! values are, and the caller's monitor sees how many are done.

use std::time::Instant;

use crate::Error;
use crate::numeric::ode::{Direction, Monitor};
use crate::numeric::shell::{quadratic_level, quadratic_minimum, sublevel_window};
use crate::syntax::ast::{Expr, ExprKind};

use super::error::EngineError;
use super::report::SectionReport;
use super::section::SectionSettings;
use super::{Engine, Target};

/// The default number of starts along each axis of the grid.
pub const DEFAULT_OVERLAY_GRID: usize = 6;
/// The largest number of starts along each axis of the grid.
pub const MAX_OVERLAY_GRID: usize = 40;

/// What `plot poincare` asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlaySettings {
    /// The surface (a coordinate at a level), the count of points per orbit,
    /// and the ordinate and abscissa as `values` (each a coordinate or a velocity).
    pub section: SectionSettings,
    /// The energy of every start; `None`: that of the initial state.
    pub energy: Option<f64>,
    /// Starts along each axis.
    pub grid: usize,
}

/// One orbit of an overlay.
#[derive(Clone, Debug)]
pub struct OverlayOrbit {
    /// Its start (q, q'), on the surface and at the energy.
    pub start: Vec<f64>,
    /// Its section.
    pub section: SectionReport,
}

/// What `plot poincare` found.
#[derive(Clone, Debug)]
pub struct OverlayReport {
    /// The surface as written (`x = 0`).
    pub label: String,
    /// Which crossings count.
    pub direction: Direction,
    /// The names of the state's components (`q`, then `q'`).
    pub state_names: Vec<String>,
    /// The state components drawn: the ordinate's, then the abscissa's.
    pub axes: [usize; 2],
    /// The energy of the starts.
    pub energy: f64,
    /// Starts along each axis.
    pub grid: usize,
    /// The window the grid covers: the ordinate's range, then the abscissa's.
    pub window: [(f64, f64); 2],
    /// The orbits, in grid order (those finished, when interrupted).
    pub orbits: Vec<OverlayOrbit>,
    /// Grid points where the energy cannot be reached (skipped).
    pub skipped: usize,
    /// The largest |h − energy| over every point of every orbit.
    pub max_deviation: f64,
    /// The overlay was stopped (Ctrl-C) before every orbit was done.
    pub interrupted: bool,
    /// Seconds of wall time for the orbits.
    pub seconds: f64,
}

impl OverlayReport {
    /// The number of points over all orbits.
    pub fn points(&self) -> usize {
        self.orbits.iter().map(|o| o.section.points.len()).sum()
    }
}

impl Engine {
    /// The sections of a grid of starts at one energy (see the module
    /// documentation). The engine's own initial values and last run are
    /// left as they were.
    ///
    /// # Errors
    ///
    /// [`EngineError::OverlaySurface`] unless the surface is a coordinate;
    /// [`EngineError::OverlayAxis`] for an axis that is not another
    /// coordinate or velocity; [`EngineError::OverlayNotConservative`],
    /// [`EngineError::OverlayUnreachable`], [`EngineError::OverlayUnbounded`];
    /// and the first orbit's error, as [`Engine::poincare`].
    pub fn poincare_overlay(
        &mut self,
        settings: &OverlaySettings,
        monitor: &mut dyn Monitor,
    ) -> Result<OverlayReport, Error> {
        let loaded = self.loaded()?;
        let model = &loaded.system.model;
        let n = model.coords.len();
        let surface = &settings.section.section;
        let ExprKind::Name(name) = &surface.expr.kind else { return Err(EngineError::OverlaySurface.into()) };
        let Some(k) = model.coord_index(name) else { return Err(EngineError::OverlaySurface.into()) };
        let mut axes = [0; 2];
        for (index, axis) in settings.section.values.iter().take(2).enumerate() {
            match state_index(axis, |c| model.coord_index(c), n) {
                Some(i) if i != k && i != n + k && (index == 0 || i != axes[0]) => axes[index] = i,
                _ => return Err(EngineError::OverlayAxis { index }.into()),
            }
        }
        if settings.section.values.len() != 2 {
            return Err(EngineError::OverlayAxis { index: settings.section.values.len() }.into());
        }
        if !loaded.system.constraints.is_empty() || !loaded.system.energy_conserved {
            return Err(EngineError::OverlayNotConservative.into());
        }
        let (q, v) = self.initial_state()?;
        let initial = [q, v].concat();
        let mut base = initial.clone();
        base[k] = surface.level;
        let compiled = self.compiled()?;
        let state_names: Vec<String> = (0..2 * n).map(|i| compiled.state_name(i)).collect();
        let h = |y: &[f64]| compiled.energy_at(0.0, y, &mut vec![0.0; 1 + 2 * n]);
        let energy = settings.energy.unwrap_or_else(|| h(&initial));
        if !energy.is_finite() {
            return Err(EngineError::OverlayUnreachable { energy }.into());
        }
        let sign = if surface.direction == Direction::Falling { -1.0 } else { 1.0 };
        let tol = 1e-12 * energy.abs().max(1.0);
        let at = |u: f64, w: f64| {
            let mut y = base.clone();
            (y[axes[0]], y[axes[1]]) = (u, w);
            y
        };
        let with_velocity = |y: &[f64], s: f64| {
            let mut y = y.to_vec();
            y[n + k] = s;
            h(&y)
        };
        let least = |u: f64, w: f64| {
            let y = at(u, w);
            quadratic_minimum(&|s| with_velocity(&y, s))
        };
        // A seed inside the region: the initial values, else with the velocities drawn at rest.
        let rest = |i: usize, x: f64| if i >= n { 0.0 } else { x };
        let seeds = [[base[axes[0]], base[axes[1]]], [rest(axes[0], base[axes[0]]), rest(axes[1], base[axes[1]])]];
        let Some(seed) = seeds.into_iter().find(|&[u, w]| least(u, w) <= energy) else {
            return Err(EngineError::OverlayUnreachable { energy }.into());
        };
        let window = sublevel_window(&least, energy, seed)
            .map_err(|e| EngineError::OverlayUnbounded { energy, axis: state_names[axes[e.axis]].clone() })?;
        let grid = settings.grid;
        let centre = |(lo, hi): (f64, f64), i: usize| lo + (hi - lo) * (i as f64 + 0.5) / grid as f64;
        let mut starts = Vec::new();
        for i in 0..grid {
            for j in 0..grid {
                let y = at(centre(window[0], grid - 1 - i), centre(window[1], j));
                if let Some(s) = quadratic_level(&|s| with_velocity(&y, s), energy, sign, tol) {
                    let mut start = y;
                    start[n + k] = s;
                    starts.push(start);
                }
            }
        }
        let skipped = grid * grid - starts.len();

        let clock = Instant::now();
        let section = SectionSettings { values: Vec::new(), ..settings.section.clone() };
        let (results, interrupted) = self.in_parallel(&starts, monitor, |engine, start, token| {
            for (i, &x) in start.iter().enumerate() {
                let target = if i < n { Target::Position(i) } else { Target::Velocity(i - n) };
                engine.set_target(target, x)?;
            }
            engine.poincare(&section, token)
        });
        let seconds = clock.elapsed().as_secs_f64();
        let mut orbits = Vec::with_capacity(results.len());
        for (index, result) in results {
            orbits.push(OverlayOrbit { start: starts[index].clone(), section: result? });
        }
        let compiled = self.compiled()?;
        let mut vars = vec![0.0; 1 + 2 * n];
        let max_deviation = orbits
            .iter()
            .flat_map(|o| o.section.points.iter())
            .map(|p| (compiled.energy_at(p.t, &p.state, &mut vars) - energy).abs())
            .fold(0.0, f64::max);
        Ok(OverlayReport {
            label: surface.label.clone(),
            direction: surface.direction,
            state_names,
            axes,
            energy,
            grid,
            window,
            orbits,
            skipped,
            max_deviation,
            interrupted,
            seconds,
        })
    }
}

/// The state index an axis names: coordinate i → i, its velocity → n + i.
fn state_index(axis: &Expr, coord: impl Fn(&str) -> Option<usize>, n: usize) -> Option<usize> {
    match &axis.kind {
        ExprKind::Name(name) => coord(name),
        ExprKind::Prime(inner, 1) => match &inner.kind {
            ExprKind::Name(name) => coord(name).map(|i| n + i),
            _ => None,
        },
        _ => None,
    }
}
