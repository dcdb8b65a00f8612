//! Right-hand sides that jump across switching surfaces s_k(t, y) = 0 (dry
//! friction's sign(v)), integrated in Filippov's sense.
//!
//! The run is made of segments joined at the surfaces. A segment integrates
//! one mode until a terminal event ends it:
//! - **free**: the right-hand side, each surface kept to the side the
//!   segment starts on: past it, the field is corrected by the jump between
//!   the sides at the nearest point of the surface, so a step that reaches
//!   the surface sees the field continued smoothly and the crossing is
//!   located on a smooth interpolant; the events are the crossings of every
//!   s_k.
//! - **sliding on s_k**: the state stays on s_k = 0 (a body sticks, or rolls
//!   with a belt). The right-hand side is the convex combination
//!   α f₊ + (1 − α) f₋ of the two sides' fields that keeps ṡ_k = 0, which
//!   is what replacing sign(s_k) by the σ ∈ [−1, 1] static friction needs
//!   comes to; the events are the crossings of the other surfaces and the
//!   times a side stops pointing at the surface (the static force reaches
//!   its limit), where the motion leaves it.
//!
//! A side's field f₊ (or f₋) at a state on the surface is the right-hand
//! side at the state moved along ∇s by the smallest amount that puts s on
//! that side (10⁻¹⁵⁰ of s's units for a surface that is a velocity, so the
//! other terms do not change at all). At a crossing, with ṡ₊ = ∇s·f₊ and
//! ṡ₋ = ∇s·f₋ (∂s/∂t included):
//! - ṡ₊ < 0 < ṡ₋: both sides point at the surface: sliding begins;
//! - both of one sign: the motion crosses to that side, and the next
//!   segment starts there (so its first evaluation already sees the new
//!   side);
//! - ṡ₊ > 0 > ṡ₋ (both point away): it goes on to the side it was heading.
//!
//! The grid of samples, the step count, the monitor and the user's events
//! run across the segments as in one run.

use std::cell::RefCell;

use super::events::{Crossing, Direction, EventFunctions, EventSpec};
use super::{Method, Monitor, OdeSystem, Options, Outcome, RhsError, SetupError, StopReason};

/// The switching surfaces s_k(t, y) of a right-hand side.
pub trait SwitchingSurfaces {
    /// The number of surfaces.
    fn count(&self) -> usize;

    /// s_k(t, y); returns it with ∂s_k/∂t and writes ∂s_k/∂y into
    /// `gradient` (of the state's length).
    fn eval(&mut self, k: usize, t: f64, y: &[f64], gradient: &mut [f64]) -> (f64, f64);
}

/// What a segment integrates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// The right-hand side, each surface kept to the side the segment starts on.
    Free,
    /// On surface `k`, with Filippov's combination of its two sides.
    Sliding(usize),
}

/// Which way a state is put off a surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    /// s > 0.
    Plus,
    /// s < 0.
    Minus,
}

/// Integrates as [`super::integrate_with_events`] does, across the switching
/// `surfaces` of `system` in Filippov's sense (see the module docs). With
/// no surfaces it is exactly [`super::integrate_with_events`].
///
/// # Errors
///
/// As [`super::integrate_with_events`].
pub fn integrate_switched(
    system: &mut dyn OdeSystem,
    method: Method,
    y0: &[f64],
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn EventFunctions,
    surfaces: &mut dyn SwitchingSurfaces,
) -> Result<Outcome, SetupError> {
    if surfaces.count() == 0 {
        return super::integrate_with_events(system, method, y0, options, monitor, events);
    }
    let dim = y0.len();
    let core = RefCell::new(Core::new(system, surfaces, dim));
    monitor.begin(options.t0, options.t_end);
    let mut forward = Forward { inner: monitor };
    let (mut t, mut y) = (options.t0, y0.to_vec());
    let mut mode = core.borrow_mut().mode_at_start(t, &mut y);
    let mut whole: Option<Outcome> = None;
    let mut steps_left = options.max_steps;
    let user_events = events.specs().len();
    let outcome = loop {
        let segment_options = Options {
            t0: t,
            grid_origin: Some(options.grid_origin.unwrap_or(options.t0)),
            max_steps: steps_left,
            ..options.clone()
        };
        core.borrow_mut().pin_sides(t, &y);
        let mut rhs = Segment { core: &core, mode };
        // Only crossings that count are recorded.
        let already: Vec<usize> = (0..user_events)
            .map(|e| whole.as_ref().map_or(0, |w| w.crossings.iter().filter(|c| c.event == e).count()))
            .collect();
        let mut watched = SegmentEvents::new(&core, mode, events, &already);
        let segment =
            match super::integrate_with_events(&mut rhs, method, &y, &segment_options, &mut forward, &mut watched) {
                Ok(segment) => segment,
                // A later segment that cannot start ends the run with what it has.
                Err(e) => match whole.take() {
                    None => return Err(e),
                    Some(mut joined) => {
                        joined.stop = StopReason::RhsFailed { t, message: e.to_string() };
                        break joined;
                    }
                },
            };
        steps_left = steps_left.saturating_sub(segment.steps + segment.rejected + 1);
        let next = match segment.stop {
            StopReason::Event { event, t: t_event } if event >= user_events => {
                segment.crossings.last().map(|c| (t_event, c.y.clone(), watched.next_mode(event - user_events, c)))
            }
            _ => None,
        };
        let mut joined = join(whole.take(), segment, user_events);
        let Some((t_next, mut y_next, transition)) = next else { break joined };
        if steps_left == 0 {
            joined.stop = StopReason::TooManySteps { t: t_next };
            break joined;
        }
        // The switch is not a sample of a run on a grid (unless it is on it).
        if options.dt.is_some() && !super::dense::on_grid(options, t_next) {
            joined.trajectory.t.pop();
            joined.trajectory.y.truncate(joined.trajectory.t.len() * joined.trajectory.dim);
        }
        mode = core.borrow_mut().enter(transition, t_next, &mut y_next);
        (t, y) = (t_next, y_next);
        joined.stop = StopReason::Reached;
        whole = Some(joined);
    };
    monitor.end();
    Ok(outcome)
}

/// Appends a segment's outcome to the run's so far: its samples after the
/// first (the previous segment's last), its costs, and the crossings of the
/// user's events (the first `user_events` of the segment's).
fn join(whole: Option<Outcome>, mut segment: Outcome, user_events: usize) -> Outcome {
    segment.crossings.retain(|c| c.event < user_events);
    let Some(mut whole) = whole else { return segment };
    let dim = segment.trajectory.dim;
    whole.trajectory.t.extend_from_slice(&segment.trajectory.t[1..]);
    whole.trajectory.y.extend_from_slice(&segment.trajectory.y[dim..]);
    whole.steps += segment.steps;
    whole.rejected += segment.rejected;
    whole.rhs_evals += segment.rhs_evals;
    whole.crossings.append(&mut segment.crossings);
    whole.stop = segment.stop;
    whole
}

/// Forwards the steps of every segment to the run's monitor, which is told
/// of the run's beginning and end once.
struct Forward<'m> {
    inner: &'m mut dyn Monitor,
}

impl Monitor for Forward<'_> {
    fn on_step(&mut self, t: f64) -> bool {
        self.inner.on_step(t)
    }
}

/// What follows a switching event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Transition {
    /// A crossing of surface `k`, rising (else falling): the sides decide.
    Reached { k: usize, rising: bool },
    /// The motion leaves sliding surface `k` to `side`.
    Leaves { k: usize, side: Side },
}

/// The system and its surfaces, shared by a segment's right-hand side and
/// its events, with work buffers.
struct Core<'s> {
    system: &'s mut dyn OdeSystem,
    surfaces: &'s mut dyn SwitchingSurfaces,
    gradient: Vec<f64>,
    /// The gradient at a trial state, which only its value is wanted of.
    probe: Vec<f64>,
    on: Vec<f64>,
    moved: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
    /// The side of each surface a free segment keeps to (`None`: the
    /// surface does not depend on the state, or the segment starts on it).
    pinned: Vec<Option<Side>>,
}

/// The two sides' rates ṡ₊ and ṡ₋ at a state on a surface (their fields
/// are left in `Core::plus` and `Core::minus`).
#[derive(Clone, Copy, Debug)]
struct Sides {
    plus: f64,
    minus: f64,
}

impl Sides {
    /// Whether both sides' fields point at the surface.
    fn attract(self) -> bool {
        self.plus < 0.0 && self.minus > 0.0
    }

    /// The side the motion goes to when the sides do not attract: the one
    /// both fields carry it to, else (both point away, or a field is
    /// tangent) `heading`, the way it was going.
    fn goes_to(self, heading: Option<Side>) -> Option<Side> {
        if self.plus > 0.0 && self.minus >= 0.0 {
            Some(Side::Plus)
        } else if self.minus < 0.0 && self.plus <= 0.0 {
            Some(Side::Minus)
        } else {
            heading
        }
    }
}

impl<'s> Core<'s> {
    fn new(system: &'s mut dyn OdeSystem, surfaces: &'s mut dyn SwitchingSurfaces, dim: usize) -> Self {
        let buffer = || vec![0.0; dim];
        let surfaces_count = surfaces.count();
        Core {
            system,
            surfaces,
            gradient: buffer(),
            probe: buffer(),
            on: buffer(),
            moved: buffer(),
            plus: buffer(),
            minus: buffer(),
            pinned: vec![None; surfaces_count],
        }
    }

    /// The mode of a run that starts at `(t, y)`: sliding on a surface the
    /// state lies on when both sides point at it (a body at rest that
    /// static friction holds); else free, put off any surface it lies on
    /// to the side its motion goes.
    fn mode_at_start(&mut self, t: f64, y: &mut [f64]) -> Mode {
        for k in 0..self.surfaces.count() {
            let (s, _) = self.surfaces.eval(k, t, y, &mut self.gradient);
            if s != 0.0 {
                continue;
            }
            match self.sides(k, t, y) {
                Some(sides) if sides.attract() => {
                    self.put_on(k, t, y);
                    return Mode::Sliding(k);
                }
                Some(sides) => {
                    if let Some(side) = sides.goes_to(None) {
                        self.put_off(k, t, y, side);
                    }
                }
                None => {}
            }
        }
        Mode::Free
    }

    /// The mode after `transition` at `(t, y)`, with `y` put on the side
    /// the next segment starts on.
    fn enter(&mut self, transition: Transition, t: f64, y: &mut [f64]) -> Mode {
        let (k, side) = match transition {
            Transition::Leaves { k, side } => (k, side),
            Transition::Reached { k, rising } => {
                let Some(sides) = self.sides(k, t, y) else { return Mode::Free };
                if sides.attract() {
                    self.put_on(k, t, y);
                    return Mode::Sliding(k);
                }
                let heading = if rising { Side::Plus } else { Side::Minus };
                (k, sides.goes_to(Some(heading)).unwrap_or(heading))
            }
        };
        self.put_off(k, t, y, side);
        Mode::Free
    }

    /// Pins a free segment starting at `(t, y)` to the side of each surface
    /// it starts on.
    fn pin_sides(&mut self, t: f64, y: &[f64]) {
        for k in 0..self.pinned.len() {
            let (s, _) = self.surfaces.eval(k, t, y, &mut self.gradient);
            let moves = self.gradient.iter().any(|&g| g != 0.0);
            self.pinned[k] = match () {
                _ if !moves => None,
                _ if s > 0.0 => Some(Side::Plus),
                _ if s < 0.0 => Some(Side::Minus),
                _ => None,
            };
        }
    }

    /// The field of a free segment at `(t, y)`: the right-hand side with
    /// each surface on the side the segment keeps to, so that a step that
    /// crosses a surface sees the field continued smoothly past it and the
    /// crossing is located on a smooth interpolant. Past a surface the
    /// field there is corrected by the jump between the two sides at the
    /// nearest point of the surface, f(y) + (f_kept − f_other): continuous
    /// at the surface, smooth beyond it, and exact in whatever does not jump
    /// (q' = v).
    fn kept_field(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.system.rhs(t, y, dy)?;
        for k in 0..self.pinned.len() {
            let Some(side) = self.pinned[k] else { continue };
            let (s, _) = self.surfaces.eval(k, t, y, &mut self.probe);
            let on_side = if side == Side::Plus { s > 0.0 } else { s < 0.0 };
            if on_side || self.sides(k, t, y).is_none() {
                continue;
            }
            let sign = if side == Side::Plus { 1.0 } else { -1.0 };
            for ((d, p), m) in dy.iter_mut().zip(&self.plus).zip(&self.minus) {
                *d += sign * (p - m);
            }
        }
        Ok(())
    }

    /// Writes into `on` the state `y` moved onto surface `k` along ∇s (to
    /// first order; `y` itself where s does not depend on the state).
    fn project(&mut self, k: usize, t: f64, y: &[f64]) {
        let (s, _) = self.surfaces.eval(k, t, y, &mut self.gradient);
        let norm2: f64 = self.gradient.iter().map(|g| g * g).sum();
        let moves = s != 0.0 && s.is_finite() && norm2 != 0.0 && norm2.is_finite();
        for ((o, &yi), g) in self.on.iter_mut().zip(y).zip(&self.gradient) {
            *o = if moves { yi - s * g / norm2 } else { yi };
        }
    }

    /// Moves `y` onto surface `k`; whether it changed.
    fn put_on(&mut self, k: usize, t: f64, y: &mut [f64]) -> bool {
        self.project(k, t, y);
        let changed = self.on != y;
        y.copy_from_slice(&self.on);
        changed
    }

    /// Moves `y` (on or next to surface `k`) just to `side` of it.
    fn put_off(&mut self, k: usize, t: f64, y: &mut [f64], side: Side) {
        self.project(k, t, y);
        if self.moved_off(k, t, side).is_some() {
            y.copy_from_slice(&self.moved);
        }
    }

    /// Writes into `moved` the state `on` moved along ∇s_k by the smallest
    /// of a few amounts that puts s_k strictly on `side`, and returns
    /// ∂s_k/∂t at `on` (with ∇s_k there left in `gradient`); `None` when no
    /// amount does (a surface that does not depend on the state).
    fn moved_off(&mut self, k: usize, t: f64, side: Side) -> Option<f64> {
        let (_, ds_dt) = self.surfaces.eval(k, t, &self.on, &mut self.gradient);
        let norm2: f64 = self.gradient.iter().map(|g| g * g).sum();
        if norm2 == 0.0 || !norm2.is_finite() {
            return None;
        }
        let sign = if side == Side::Plus { 1.0 } else { -1.0 };
        for eta in [1e-150, 1e-100, 1e-50, 1e-20, 1e-15, 1e-13, 1e-11, 1e-9] {
            for ((m, o), g) in self.moved.iter_mut().zip(&self.on).zip(&self.gradient) {
                *m = o + sign * eta * g / norm2;
            }
            let (s, _) = self.surfaces.eval(k, t, &self.moved, &mut self.probe);
            if sign * s > 0.0 {
                return Some(ds_dt);
            }
        }
        None
    }

    /// ṡ₊ and ṡ₋ of surface `k` at `(t, y)` (taken as on the surface), with
    /// the two fields left in `plus` and `minus`; `None` when a side's field
    /// cannot be evaluated or the surface does not depend on the state.
    fn sides(&mut self, k: usize, t: f64, y: &[f64]) -> Option<Sides> {
        self.project(k, t, y);
        let mut rates = [0.0; 2];
        for (rate, side) in rates.iter_mut().zip([Side::Plus, Side::Minus]) {
            let ds_dt = self.moved_off(k, t, side)?;
            let field = if side == Side::Plus { &mut self.plus } else { &mut self.minus };
            self.system.rhs(t, &self.moved, field).ok()?;
            *rate = ds_dt + self.gradient.iter().zip(field.iter()).map(|(g, f)| g * f).sum::<f64>();
            if !rate.is_finite() {
                return None;
            }
        }
        Some(Sides { plus: rates[0], minus: rates[1] })
    }
}

/// A segment's right-hand side.
struct Segment<'c, 's> {
    core: &'c RefCell<Core<'s>>,
    mode: Mode,
}

impl OdeSystem for Segment<'_, '_> {
    fn dim(&self) -> usize {
        self.core.borrow().on.len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let mut core = self.core.borrow_mut();
        let Mode::Sliding(k) = self.mode else { return core.kept_field(t, y, dy) };
        let sides =
            core.sides(k, t, y).ok_or_else(|| RhsError::new("the motion along a switching surface is undefined"))?;
        // α f₊ + (1 − α) f₋ with ∇s·f = 0; α outside [0, 1] only between a
        // step's stages just before the motion leaves (the events end it).
        let denominator = sides.minus - sides.plus;
        let alpha = if denominator > 0.0 { (sides.minus / denominator).clamp(0.0, 1.0) } else { 0.5 };
        for ((d, p), m) in dy.iter_mut().zip(&core.plus).zip(&core.minus) {
            *d = alpha * p + (1.0 - alpha) * m;
        }
        Ok(())
    }

    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, RhsError> {
        let mut core = self.core.borrow_mut();
        let changed = core.system.project(t, y)?;
        let Mode::Sliding(k) = self.mode else { return Ok(changed) };
        Ok(core.put_on(k, t, y) || changed)
    }
}

/// A segment's events: the user's, then the switching ones of its mode.
struct SegmentEvents<'c, 's, 'u> {
    core: &'c RefCell<Core<'s>>,
    user: &'u mut dyn EventFunctions,
    specs: Vec<EventSpec>,
    /// What each switching event (after the user's) is.
    switching: Vec<Watched>,
}

/// One switching event of a segment.
#[derive(Clone, Copy, Debug)]
enum Watched {
    /// s_k itself.
    Surface(usize),
    /// ṡ₊ on the sliding surface k (rises through 0: leaves to the + side).
    PlusRate(usize),
    /// ṡ₋ on the sliding surface k (falls through 0: leaves to the − side).
    MinusRate(usize),
}

impl<'c, 's, 'u> SegmentEvents<'c, 's, 'u> {
    fn new(core: &'c RefCell<Core<'s>>, mode: Mode, user: &'u mut dyn EventFunctions, already: &[usize]) -> Self {
        let count = core.borrow().surfaces.count();
        let mut switching: Vec<Watched> =
            (0..count).filter(|&k| mode != Mode::Sliding(k)).map(Watched::Surface).collect();
        if let Mode::Sliding(k) = mode {
            switching.extend([Watched::PlusRate(k), Watched::MinusRate(k)]);
        }
        // A user's event that ends the run at its N-th crossing counts those of
        // the earlier segments.
        let mut specs: Vec<EventSpec> = user
            .specs()
            .iter()
            .zip(already)
            .map(|(spec, &found)| EventSpec {
                stop_after: spec.stop_after.map(|n| n.saturating_sub(found).max(1)),
                ..*spec
            })
            .collect();
        specs.extend(switching.iter().map(|w| EventSpec {
            direction: match w {
                Watched::Surface(_) => Direction::Either,
                Watched::PlusRate(_) => Direction::Rising,
                Watched::MinusRate(_) => Direction::Falling,
            },
            stop_after: Some(1),
        }));
        SegmentEvents { core, user, specs, switching }
    }

    /// What follows switching event `i` (counted after the user's).
    fn next_mode(&self, i: usize, crossing: &Crossing) -> Transition {
        match self.switching[i] {
            Watched::Surface(k) => Transition::Reached { k, rising: crossing.rising },
            Watched::PlusRate(k) => Transition::Leaves { k, side: Side::Plus },
            Watched::MinusRate(k) => Transition::Leaves { k, side: Side::Minus },
        }
    }
}

impl EventFunctions for SegmentEvents<'_, '_, '_> {
    fn specs(&self) -> &[EventSpec] {
        &self.specs
    }

    fn eval(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let (user, switching) = out.split_at_mut(self.specs.len() - self.switching.len());
        self.user.eval(t, y, user);
        let mut core = self.core.borrow_mut();
        let core = &mut *core;
        for (value, watched) in switching.iter_mut().zip(&self.switching) {
            *value = match *watched {
                Watched::Surface(k) => core.surfaces.eval(k, t, y, &mut core.probe).0,
                Watched::PlusRate(k) => core.sides(k, t, y).map_or(f64::NAN, |s| s.plus),
                Watched::MinusRate(k) => core.sides(k, t, y).map_or(f64::NAN, |s| s.minus),
            };
        }
    }
}
