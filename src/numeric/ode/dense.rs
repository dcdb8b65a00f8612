//! Output sampling: the `dt` grid, the recorder that fills the trajectory
//! from each step, and the cubic Hermite interpolant of the fixed-step
//! methods.
//!
//! The recorder never influences the steps. After an accepted step from
//! `t_a` to `t_b` the driver asks [`Recorder::wants_dense`] whether a grid
//! time lies strictly inside the step; only then does it prepare the method's
//! dense output (which may cost right-hand-side evaluations) and pass it to
//! [`Recorder::record_inside`]. Grid times that coincide with `t_b` (to a few
//! ulps) take the step's own state.

use super::{Options, SetupError, Trajectory, first_non_finite};

/// The most samples a `dt` grid may hold (800 MB for a state of dimension 10).
const MAX_GRID_SAMPLES: f64 = 1e7;
/// The most samples reserved up front for a `dt` grid.
const MAX_RESERVED_SAMPLES: usize = 1 << 16;

/// Collects the samples of one run.
pub(super) struct Recorder {
    /// The samples so far.
    trajectory: Trajectory,
    /// The sampling grid, when `dt` is set.
    grid: Option<Grid>,
    /// Scratch space for one interpolated state.
    scratch: Vec<f64>,
}

/// The grid `t0 + k * dt` for `next <= k < len`, all strictly before `t_end`
/// (`t0` here is the grid's origin).
struct Grid {
    /// The initial time.
    t0: f64,
    /// The sampling interval.
    dt: f64,
    /// The number of grid times before `t_end` (including `t0`).
    len: usize,
    /// The index of the next grid time not yet recorded.
    next: usize,
}

impl Grid {
    /// The grid time of index `k`, computed without accumulating rounding.
    fn time(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.dt
    }

    /// The next grid time not yet recorded, if any remain before `t_end`.
    fn next_time(&self) -> Option<f64> {
        (self.next < self.len).then(|| self.time(self.next))
    }
}

impl Recorder {
    /// A recorder holding the first sample `(t0, y0)`.
    pub(super) fn new(y0: &[f64], options: &Options) -> Result<Self, SetupError> {
        let (t0, t_end) = (options.t0, options.t_end);
        let grid = match options.dt {
            None => None,
            Some(dt) => {
                let span = (t_end - t0) / dt;
                if span > MAX_GRID_SAMPLES {
                    return Err(SetupError::TooManySamples { t0, t_end, dt });
                }
                // The grid counts from its origin (t0 unless the run goes on
                // from another one, whose grid it keeps). Start from
                // estimates and correct them, so that every grid time
                // recorded is strictly after t0 and strictly before t_end,
                // and not within ulps of either.
                let origin = options.grid_origin.unwrap_or(t0);
                let time = |k: usize| origin + k as f64 * dt;
                let before_end = |k: usize| time(k) < t_end && !same_time(time(k), t_end);
                let after_start = |k: usize| time(k) > t0 && !same_time(time(k), t0);
                let mut next = (((t0 - origin) / dt).max(0.0).floor() as usize).max(1);
                while next > 1 && after_start(next - 1) {
                    next -= 1;
                }
                while !after_start(next) {
                    next += 1;
                }
                let mut len = (((t_end - origin) / dt).max(0.0).floor() as usize + 1).max(next);
                while len > next && !before_end(len - 1) {
                    len -= 1;
                }
                while before_end(len) {
                    len += 1;
                }
                Some(Grid { t0: origin, dt, len, next })
            }
        };
        let mut trajectory = Trajectory::new(y0.len());
        if let Some(grid) = &grid {
            // Reserve for the whole grid, up to a bound: a run may stop early.
            let capacity = (grid.len - grid.next + 2).min(MAX_RESERVED_SAMPLES);
            trajectory.t.reserve(capacity);
            trajectory.y.reserve(capacity * y0.len());
        }
        trajectory.push(t0, y0);
        Ok(Self { trajectory, grid, scratch: vec![0.0; y0.len()] })
    }

    /// Whether a grid time lies strictly inside the step ending at `t_b`, so
    /// that the step's dense output is needed.
    pub(super) fn wants_dense(&self, t_b: f64) -> bool {
        self.grid.as_ref().and_then(Grid::next_time).is_some_and(|t| t < t_b && !same_time(t, t_b))
    }

    /// Records every grid time strictly inside the step ending at `t_b`, with
    /// the state written by `interpolate(t, out)`.
    ///
    /// Fails with the component index if an interpolated value is not finite;
    /// the samples before it are kept.
    pub(super) fn record_inside(
        &mut self,
        t_b: f64,
        mut interpolate: impl FnMut(f64, &mut [f64]),
    ) -> Result<(), usize> {
        let Some(grid) = &mut self.grid else { return Ok(()) };
        while let Some(t) = grid.next_time().filter(|&t| t < t_b && !same_time(t, t_b)) {
            interpolate(t, &mut self.scratch);
            if let Some(component) = first_non_finite(&self.scratch) {
                return Err(component);
            }
            self.trajectory.push(t, &self.scratch);
            grid.next += 1;
        }
        Ok(())
    }

    /// Records the state at the end of an accepted step if it is a sample:
    /// always without a grid; with a grid, when `t_b` is a grid time or
    /// `t_end` (`at_end`).
    pub(super) fn record_step_end(&mut self, t_b: f64, y_b: &[f64], at_end: bool) {
        match &mut self.grid {
            None => self.trajectory.push(t_b, y_b),
            Some(grid) => {
                if let Some(t) = grid.next_time().filter(|&t| same_time(t, t_b)) {
                    self.trajectory.push(t, y_b);
                    grid.next += 1;
                } else if at_end {
                    self.trajectory.push(t_b, y_b);
                }
            }
        }
    }

    /// Records the last good state of a run that stopped early, unless it is
    /// already the last sample.
    pub(super) fn record_stop(&mut self, t: f64, y: &[f64]) {
        if self.trajectory.t.last().is_some_and(|&last| last < t) {
            self.trajectory.push(t, y);
        }
    }

    /// The samples collected.
    pub(super) fn into_trajectory(self) -> Trajectory {
        self.trajectory
    }
}

/// Whether two times are equal to within a few ulps (rounding of `t0 + k dt`
/// against the step times).
/// Whether `t` is a time of the `dt` grid of `options` (to a few ulps);
/// false without a grid.
pub(super) fn on_grid(options: &Options, t: f64) -> bool {
    let Some(dt) = options.dt else { return false };
    let origin = options.grid_origin.unwrap_or(options.t0);
    same_time(origin + ((t - origin) / dt).round() * dt, t)
}

fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= 8.0 * f64::EPSILON * a.abs().max(b.abs())
}

/// The cubic Hermite interpolant of one step, from the states and
/// derivatives at both ends: writes the value at `theta = (t - t_a) / h` into
/// `out`.
///
/// Its error is `O(h^4)`, matching the local accuracy of RK4 and Gauss4.
pub(super) fn hermite(theta: f64, h: f64, ends: HermiteEnds<'_>, out: &mut [f64]) {
    let HermiteEnds { y_a, y_b, f_a, f_b } = ends;
    let bend = theta * (theta - 1.0);
    for i in 0..out.len() {
        let diff = y_b[i] - y_a[i];
        let correction = (1.0 - 2.0 * theta) * diff + (theta - 1.0) * h * f_a[i] + theta * h * f_b[i];
        out[i] = y_a[i] + theta * diff + bend * correction;
    }
}

/// Component `i` of [`hermite`]'s interpolant, alone.
pub(super) fn hermite_component(theta: f64, h: f64, ends: HermiteEnds<'_>, i: usize) -> f64 {
    let HermiteEnds { y_a, y_b, f_a, f_b } = ends;
    let diff = y_b[i] - y_a[i];
    let correction = (1.0 - 2.0 * theta) * diff + (theta - 1.0) * h * f_a[i] + theta * h * f_b[i];
    y_a[i] + theta * diff + theta * (theta - 1.0) * correction
}

/// The data at both ends of a step for [`hermite`].
#[derive(Clone, Copy)]
pub(super) struct HermiteEnds<'a> {
    /// The state at the start.
    pub(super) y_a: &'a [f64],
    /// The state at the end.
    pub(super) y_b: &'a [f64],
    /// The derivative at the start.
    pub(super) f_a: &'a [f64],
    /// The derivative at the end.
    pub(super) f_b: &'a [f64],
}
