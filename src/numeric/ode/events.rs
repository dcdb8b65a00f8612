//! Events: the times at which scalar functions g_k(t, y) of the state cross
//! zero, located on each accepted step's dense output.
//!
//! After every accepted step from `t_a` to `t_b` the watch samples each g_k
//! at [`SAMPLES`] equally spaced points of the step's interpolant (the
//! method's own dense output for DOPRI5 and DOP853, the cubic Hermite
//! interpolant of the step's ends for the fixed-step methods) and isolates
//! the roots between them:
//! - a change of sign between two neighbouring samples brackets a crossing;
//! - a sample where |g| is smaller than at both neighbours, with no change
//!   of sign around it, may hide two crossings close together: the extremum
//!   of g between the neighbours is found by golden-section search and, when
//!   it lies on the other side of zero, brackets both.
//!
//! So two crossings are missed only when they lie closer together than the
//! interpolant can show at all. A method whose dense output costs
//! evaluations (DOP853: three per step) first screens each step on the cubic
//! Hermite interpolant of its ends, which is free: only a step where that
//! shows a change of sign or a dip towards zero gets the dense output and
//! the search above. Each bracket is narrowed by Brent's method
//! to [`TIME_TOLERANCE`] in t (relative to |t| beyond 1) on the interpolant;
//! the state there is interpolated and, for a constrained system, projected.
//!
//! Zero counts as positive: g rising from −1 to exactly 0 is a crossing,
//! and leaving 0 upwards is not another one. A crossing at the initial time
//! is never reported. Watching events changes no step: a run with events
//! takes the same steps and samples as one without (a terminal event ends it
//! at the event instead).

use super::dense::{HermiteEnds, hermite, hermite_component};
use super::{Rhs, StepFailure};

/// Points per step at which each event function is sampled (besides the
/// step's start, whose values are the previous step's end).
pub const SAMPLES: usize = 8;
/// The width, in t, to which a crossing is located (times |t| when |t| > 1).
pub const TIME_TOLERANCE: f64 = 1e-13;

/// Which crossings of zero an event counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From non-negative to negative.
    Falling,
    /// Both.
    Either,
}

impl Direction {
    /// Whether a crossing that rises (`rising`) or falls counts.
    fn counts(self, rising: bool) -> bool {
        match self {
            Direction::Rising => rising,
            Direction::Falling => !rising,
            Direction::Either => true,
        }
    }
}

/// How one event behaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EventSpec {
    /// Which crossings count.
    pub direction: Direction,
    /// The run ends at this crossing of the event (`Some(1)`: the first
    /// that counts, as `until` asks; `Some(500)`: a Poincaré section of
    /// 500 points); `None`: the crossings are only recorded.
    pub stop_after: Option<usize>,
}

impl EventSpec {
    /// An event whose crossings are recorded and never end the run.
    pub fn recorded(direction: Direction) -> EventSpec {
        EventSpec { direction, stop_after: None }
    }

    /// An event whose first crossing that counts ends the run.
    pub fn terminal(direction: Direction) -> EventSpec {
        EventSpec { direction, stop_after: Some(1) }
    }
}

/// The event functions g_k(t, y) of a run.
pub trait EventFunctions {
    /// One spec per event function.
    fn specs(&self) -> &[EventSpec];

    /// Writes g_k(t, y) for every event into `out` (as long as
    /// [`EventFunctions::specs`]). A value that is not finite carries no
    /// information: no crossing is looked for next to it.
    fn eval(&mut self, t: f64, y: &[f64], out: &mut [f64]);

    /// `Some((i, c))` when g_event is one component of the state plus a
    /// constant, y_i + c (`x = 0`, `theta = pi`), exactly as `eval` computes
    /// it: the screen of a step then reads that component's interpolant and
    /// evaluates nothing. `None` by default.
    fn component(&self, _event: usize) -> Option<(usize, f64)> {
        None
    }
}

/// No events: what [`super::integrate`] watches.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoEvents;

impl EventFunctions for NoEvents {
    fn specs(&self) -> &[EventSpec] {
        &[]
    }

    fn eval(&mut self, _t: f64, _y: &[f64], _out: &mut [f64]) {}
}

/// One located crossing.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    /// The index of the event function.
    pub event: usize,
    /// The time of the crossing.
    pub t: f64,
    /// The state there.
    pub y: Vec<f64>,
    /// Whether g rose through zero (else it fell).
    pub rising: bool,
}

/// The events of one run and the crossings found so far.
pub(super) struct EventWatch<'a> {
    /// The event functions.
    functions: &'a mut dyn EventFunctions,
    /// The specs, copied so the functions can be borrowed mutably.
    specs: Vec<EventSpec>,
    /// The run's initial time (no crossing is reported there).
    t0: f64,
    /// g at the start of the current step.
    start: Vec<f64>,
    /// g at the step's samples, `SAMPLES + 1` rows (the start first) of one
    /// value per event.
    values: Vec<f64>,
    /// Scratch for one interpolated state and one row of g.
    state: Vec<f64>,
    row: Vec<f64>,
    /// The crossings found so far, in time order.
    pub(super) crossings: Vec<Crossing>,
    /// The crossings found so far of each event.
    counts: Vec<usize>,
    /// When every g is a component of the state plus a constant, those (i, c).
    components: Option<Vec<(usize, f64)>>,
}

/// A bracket of one crossing within a step, in t.
struct Bracket {
    event: usize,
    t: [f64; 2],
    g: [f64; 2],
}

impl<'a> EventWatch<'a> {
    /// A watch over `functions` for a run starting at `(t0, y0)`; `None`
    /// when there are no events.
    pub(super) fn new(functions: &'a mut dyn EventFunctions, t0: f64, y0: &[f64]) -> Option<Self> {
        let specs = functions.specs().to_vec();
        if specs.is_empty() {
            return None;
        }
        let k = specs.len();
        let mut start = vec![0.0; k];
        functions.eval(t0, y0, &mut start);
        let components = (0..k).map(|event| functions.component(event).filter(|&(i, _)| i < y0.len())).collect();
        Some(EventWatch {
            functions,
            specs,
            t0,
            start,
            values: vec![0.0; (SAMPLES + 1) * k],
            state: vec![0.0; y0.len()],
            row: vec![0.0; k],
            crossings: Vec::new(),
            counts: vec![0; k],
            components,
        })
    }

    /// Looks for crossings in the accepted step from `t_a` to `t_b` (ending
    /// at `y_b`), with `interpolate(t, out)` the step's dense output; records
    /// those that count up to and including the first that ends the run (an
    /// event's crossing number [`EventSpec::stop_after`]), whose index into
    /// the crossings it returns. The state of a crossing is
    /// projected by `rhs` (onto a constrained system's manifold).
    pub(super) fn scan(
        &mut self,
        [t_a, t_b]: [f64; 2],
        y_b: &[f64],
        interpolate: &mut dyn FnMut(f64, &mut [f64]),
        rhs: &mut Rhs<'_>,
    ) -> Result<Option<usize>, StepFailure> {
        let k = self.specs.len();
        let time = sample_times([t_a, t_b]);
        self.sample([t_a, t_b], y_b, interpolate);
        self.start.copy_from_slice(&self.values[SAMPLES * k..]);

        let mut brackets = Vec::new();
        for event in 0..k {
            let mut column = [0.0; SAMPLES + 1];
            for (j, value) in column.iter_mut().enumerate() {
                *value = self.values[j * k + event];
            }
            let g = |j: usize| column[j];
            for j in 0..SAMPLES {
                let (g0, g1) = (g(j), g(j + 1));
                if !(g0.is_finite() && g1.is_finite()) {
                    continue;
                }
                if (g0 >= 0.0) != (g1 >= 0.0) {
                    brackets.push(Bracket { event, t: [time(j), time(j + 1)], g: [g0, g1] });
                }
            }
            // A dip towards zero that turns back may cross twice.
            for j in 1..SAMPLES {
                let (gl, gm, gr) = (g(j - 1), g(j), g(j + 1));
                let same_side = (gl >= 0.0) == (gm >= 0.0) && (gm >= 0.0) == (gr >= 0.0);
                if !(gl.is_finite() && gm.is_finite() && gr.is_finite()) || !same_side {
                    continue;
                }
                if gm.abs() < gl.abs() && gm.abs() <= gr.abs() {
                    let [tl, tr] = [time(j - 1), time(j + 1)];
                    let positive = gm >= 0.0;
                    let mut towards_zero = |t: f64| {
                        let value = self.value_at(event, t, interpolate);
                        if positive { value } else { -value }
                    };
                    // Below zero once g has crossed to the other side.
                    let (t_m, beyond) = lowest(&mut towards_zero, tl, tr);
                    if beyond.is_finite() && beyond < 0.0 {
                        let g_m = if positive { beyond } else { -beyond };
                        brackets.push(Bracket { event, t: [tl, t_m], g: [gl, g_m] });
                        brackets.push(Bracket { event, t: [t_m, tr], g: [g_m, gr] });
                    }
                }
            }
        }
        let mut found: Vec<(f64, usize, bool)> = Vec::new();
        for bracket in brackets {
            let rising = bracket.g[0] < 0.0;
            if !self.specs[bracket.event].direction.counts(rising) {
                continue;
            }
            let t = self.locate(&bracket, interpolate);
            if t > self.t0 {
                found.push((t, bracket.event, rising));
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (t, event, rising) in found {
            let mut y = vec![0.0; self.state.len()];
            if t == t_b {
                y.copy_from_slice(y_b);
            } else {
                interpolate(t, &mut y);
                rhs.project_sample(t, &mut y);
            }
            super::check_finite(&y)?;
            self.crossings.push(Crossing { event, t, y, rising });
            self.counts[event] += 1;
            if self.specs[event].stop_after.is_some_and(|n| self.counts[event] >= n) {
                return Ok(Some(self.crossings.len() - 1));
            }
        }
        Ok(None)
    }

    /// Samples every g on the step's interpolant into `values` (the start
    /// row is the previous step's end).
    fn sample(&mut self, [t_a, t_b]: [f64; 2], y_b: &[f64], interpolate: &mut dyn FnMut(f64, &mut [f64])) {
        let k = self.specs.len();
        let time = sample_times([t_a, t_b]);
        self.values[..k].copy_from_slice(&self.start);
        for j in 1..=SAMPLES {
            if j == SAMPLES {
                self.functions.eval(t_b, y_b, &mut self.row);
            } else {
                interpolate(time(j), &mut self.state);
                self.functions.eval(time(j), &self.state, &mut self.row);
            }
            self.values[j * k..(j + 1) * k].copy_from_slice(&self.row);
        }
    }

    /// Whether the step from `t_a` to `t_b` may hold a crossing, judged on
    /// the cubic Hermite interpolant of its ends (`ends`, step `h`): a change
    /// of sign between its samples, or a sample closer to zero than both
    /// neighbours. When not, the step is done with (its end values start the
    /// next one) and the method's own dense output is never needed for it.
    /// Events that are components of the state read only that component's
    /// cubic.
    pub(super) fn may_cross(&mut self, [t_a, t_b]: [f64; 2], y_b: &[f64], h: f64, ends: HermiteEnds<'_>) -> bool {
        let k = self.specs.len();
        match &self.components {
            Some(components) => {
                for (event, &(i, c)) in components.iter().enumerate() {
                    self.values[event] = self.start[event];
                    for j in 1..SAMPLES {
                        self.values[j * k + event] = hermite_component(j as f64 / SAMPLES as f64, h, ends, i) + c;
                    }
                    self.values[SAMPLES * k + event] = y_b[i] + c;
                }
            }
            None => self.sample([t_a, t_b], y_b, &mut |s, out| hermite((s - t_a) / h, h, ends, out)),
        }
        let may = (0..k).any(|event| {
            let g = |j: usize| self.values[j * k + event];
            let changes = (0..SAMPLES).any(|j| (g(j) >= 0.0) != (g(j + 1) >= 0.0));
            let dips = (1..SAMPLES).any(|j| g(j).abs() < g(j - 1).abs() && g(j).abs() <= g(j + 1).abs());
            changes || dips
        });
        if !may {
            self.start.copy_from_slice(&self.values[SAMPLES * k..]);
        }
        may
    }

    /// g_event at time `t` of the step's interpolant.
    fn value_at(&mut self, event: usize, t: f64, interpolate: &mut dyn FnMut(f64, &mut [f64])) -> f64 {
        interpolate(t, &mut self.state);
        self.functions.eval(t, &self.state, &mut self.row);
        self.row[event]
    }

    /// The crossing in a bracket, located by Brent's method: the point of
    /// the final bracket (at most the tolerance wide) where |g| is smaller.
    fn locate(&mut self, bracket: &Bracket, interpolate: &mut dyn FnMut(f64, &mut [f64])) -> f64 {
        let [a, b] = bracket.t;
        let tol = TIME_TOLERANCE * a.abs().max(b.abs()).max(1.0);
        let event = bracket.event;
        let mut g = |t: f64| if t == b { bracket.g[1] } else { self.value_at(event, t, interpolate) };
        crate::numeric::roots::brent(&mut g, [a, b], bracket.g, tol)
    }

    /// The crossings found, in time order.
    pub(super) fn into_crossings(self) -> Vec<Crossing> {
        self.crossings
    }
}

/// The sample times of the step from `t_a` to `t_b`, by index (the last is `t_b` itself).
fn sample_times([t_a, t_b]: [f64; 2]) -> impl Fn(usize) -> f64 {
    move |j| if j == SAMPLES { t_b } else { t_a + (t_b - t_a) * (j as f64 / SAMPLES as f64) }
}

/// The lowest value of `f` on [a, b] by golden-section search (60
/// evaluations narrow the bracket by 10⁻¹²), stopping early once it is
/// negative: where and what.
fn lowest(f: &mut dyn FnMut(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..60 {
        if fc < 0.0 {
            return (c, fc);
        }
        if fd < 0.0 {
            return (d, fd);
        }
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc < fd { (c, fc) } else { (d, fd) }
}
