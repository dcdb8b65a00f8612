//! `plot potential q [from a to b] [, p_phi = v, …]` (SPEC §4): the
//! potential along one coordinate, or the effective potential of the
//! reduced system when the model has cyclic coordinates, with its
//! stationary points marked stable or unstable.
//!
//! - Without cyclic coordinates: V along q, the other coordinates at their
//!   initial values, t = 0; when the model gives L directly, −L at zero
//!   velocities; and V − T₀ (= −L at rest) when the kinetic energy has a part
//!   T₀ without velocities (the centrifugal potential of a frame turned at a
//!   given rate, as for the bead on a spinning hoop).
//! - With cyclic coordinates (and no constraints): each cyclic momentum is
//!   held at its value in the initial state, or as given (`p_phi = 2`,
//!   exactly as in `equilibria`), the model is Routh-reduced
//!   ([`crate::analysis::reduce`]), and the curve is the **effective
//!   potential** V_eff = −R at zero kept velocities, R the Routhian. For a
//!   natural system that is V + ½ pᵀ M_cc⁻¹ p (the centrifugal barrier
//!   p²/(2 m r²) of a central force); its stationary points are exactly
//!   the steady motions `equilibria` reports, since those are the
//!   equilibria of the reduced system. A held momentum of 0 gives V_eff = V.
//!
//! Stationary points are the sign changes of ∂V/∂q between samples, refined
//! by bisection; a sign change through a pole (where M_cc vanishes, ∂V_eff
//! passes through infinity) is not one. A minimum is stable, a maximum
//! unstable — stability along this coordinate alone. Non-finite samples are
//! left out of the curve, which is broken there.

use std::collections::HashMap;
use std::f64::consts::PI;

use crate::model::Model;
use crate::plot::{Figure, Marker, MarkerKind, Series, Stroke, padded_range};
use crate::symbolic::ExprId;
use crate::syntax::ast::{Assign, Expr, Ident};
use crate::syntax::diagnostic::Diagnostic;
use crate::syntax::span::Span;

use super::Session;
use super::analysis::{SearchSettings, located, reduction};
use super::plot::Evaluator;
use super::portrait::{LINE_SAMPLES, bisect, short};

/// A potential sampled along one coordinate, with its stationary points.
#[derive(Clone, Debug, PartialEq)]
pub struct PotentialCurve {
    /// The coordinate along which it is sampled.
    pub coordinate: String,
    /// What is sampled: `V`, `−L at rest`, or `V_eff` (the effective potential).
    pub label: String,
    /// Whether this is the effective potential of the Routh-reduced system.
    pub effective: bool,
    /// The held cyclic momenta: coordinate name (without `p_`) and value.
    pub momenta: Vec<(String, f64)>,
    /// The other non-cyclic coordinates, held at their initial values.
    pub held: Vec<(String, f64)>,
    /// The range sampled along the coordinate.
    pub range: (f64, f64),
    /// The curve as polylines of (q, value), broken where the value is not finite.
    pub pieces: Vec<Vec<(f64, f64)>>,
    /// The stationary points, in increasing q.
    pub stationary: Vec<StationaryPoint>,
}

/// A stationary point of a potential along one coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationaryPoint {
    /// Where it is.
    pub q: f64,
    /// The potential there.
    pub value: f64,
    /// `Stable` at a minimum, `Unstable` at a maximum, `Neutral` at an inflection.
    pub kind: MarkerKind,
}

/// Where errors point: the coordinate and the command, when written.
#[derive(Clone, Copy)]
struct At {
    coord: Option<Span>,
    command: Option<Span>,
}

impl Session {
    /// `plot potential q [from a to b] [, p_phi = v, …]`: the figure and the report text.
    pub(crate) fn potential_figure(
        &mut self,
        coord: &Ident,
        range: Option<(&Expr, &Expr)>,
        momenta: &[Assign],
        span: Span,
    ) -> Result<(Figure, String), Diagnostic> {
        let c = self.plot_coordinate(coord)?;
        let range = match range {
            Some((a, b)) => {
                let lo = self.constant(a, "the start of the range")?;
                let hi = self.constant(b, "the end of the range")?;
                if lo >= hi {
                    return Err(Diagnostic::error(b.span, format!("the range {lo} to {hi} is empty"))
                        .with_hint("write `from LOW to HIGH`"));
                }
                Some((lo, hi))
            }
            None => None,
        };
        if !momenta.is_empty() {
            self.refuse_constraints(
                Some(momenta[0].name.span),
                "held momenta",
                "the effective potential ignores constraints; `plot potential` without `p_… = …` draws V",
            )?;
        }
        let cyclic = self.cyclic_names();
        let mut held = Vec::new();
        for assign in momenta {
            let name = self.held_momentum_coordinate(assign, &cyclic)?;
            let value = self.constant(&assign.value, "a momentum")?;
            held.push((name, value));
        }
        let curve = self.potential_along(c, range, &held, At { coord: Some(coord.span), command: Some(span) })?;
        Ok(figure_of(&curve))
    }

    /// The potential along `coordinate` as `plot potential` draws it: V, or
    /// the effective potential when the model has cyclic coordinates, with
    /// their momenta as in the initial state unless given in `momenta`
    /// (coordinate name without `p_`, value). `range` defaults as in the
    /// plot.
    ///
    /// # Errors
    ///
    /// An unknown or cyclic coordinate, an empty range, a momentum that is
    /// not of a cyclic coordinate, a reduction that fails, or a potential
    /// that is nowhere finite on the range.
    pub fn potential_curve(
        &mut self,
        coordinate: &str,
        range: Option<(f64, f64)>,
        momenta: &[(String, f64)],
    ) -> Result<PotentialCurve, Diagnostic> {
        let system = self.system.as_ref().ok_or_else(|| located(None, "no model is loaded"))?;
        let c = system
            .model
            .coord_index(coordinate)
            .ok_or_else(|| located(None, format!("`{coordinate}` is not a coordinate")))?;
        if range.is_some_and(|(lo, hi)| !lo.is_finite() || !hi.is_finite() || lo >= hi) {
            return Err(located(None, "the range is empty or not finite").with_hint("give (LOW, HIGH)"));
        }
        let cyclic = self.cyclic_names();
        if let Some((name, _)) = momenta.iter().find(|(name, _)| !cyclic.contains(name)) {
            return Err(located(None, format!("`{name}` is not a cyclic coordinate")));
        }
        if !momenta.is_empty() {
            self.refuse_constraints(None, "held momenta", "the effective potential ignores constraints")?;
        }
        self.potential_along(c, range, momenta, At { coord: None, command: None })
    }

    /// The potential along coordinate `c` (see [`Session::potential_curve`]).
    fn potential_along(
        &mut self,
        c: usize,
        range: Option<(f64, f64)>,
        momenta: &[(String, f64)],
        at: At,
    ) -> Result<PotentialCurve, Diagnostic> {
        let params = self.parameter_values();
        let (q0, _) = self.initial_state().ok_or_else(|| located(at.command, "no model is loaded"))?;
        let traj_range = self
            .last_run
            .as_ref()
            .filter(|sim| sim.outcome.trajectory.dim == 2 * q0.len())
            .and_then(|sim| padded_range(sim.outcome.trajectory.iter().map(|(_, y)| y[c]), 0.5));
        let system = self.system.as_ref().ok_or_else(|| located(at.command, "no model is loaded"))?;
        let name = system.model.coords[c].name.clone();
        // A constrained model is not reduced (as in `equilibria`): it gets V.
        let cyclic = crate::analysis::reducible_coordinates(system);
        if cyclic.contains(&c) {
            return Err(located(
                at.coord.or(at.command),
                format!("`{name}` is cyclic: the potential does not depend on it"),
            )
            .with_hint(format!(
                "its momentum p_{name} is conserved and held; plot the effective potential along another coordinate"
            )));
        }
        let range = range.unwrap_or_else(|| {
            if system.model.coords[c].angle {
                (-1.25 * PI, 1.25 * PI)
            } else {
                traj_range.unwrap_or((q0[c] - q0[c].abs().max(1.0), q0[c] + q0[c].abs().max(1.0)))
            }
        });
        let kept: Vec<usize> = (0..q0.len()).filter(|a| !cyclic.contains(a)).collect();
        let held: Vec<(String, f64)> =
            kept.iter().filter(|&&a| a != c).map(|&a| (system.model.coords[a].name.clone(), q0[a])).collect();
        let mut state: Vec<f64> = kept.iter().map(|&a| q0[a]).collect();
        state.extend(std::iter::repeat_n(0.0, kept.len()));
        let index = kept.iter().position(|&a| a == c).unwrap_or(0);
        let (sampled, label, held_momenta) = if cyclic.is_empty() {
            let system = self.system.as_mut().ok_or_else(|| located(at.command, "no model is loaded"))?;
            let model = &mut system.model;
            // −L at rest is V − T₀; it differs from V when T has a part without
            // velocities (a frame turned at a given rate, as for the bead on a
            // spinning hoop), and then its stationary points are the equilibria.
            let at_rest = minus_at_rest(model, model.lagrangian);
            let (v, label) = match (model.potential, model.kinetic) {
                (Some(v), _) if differs(model, v, at_rest) => (at_rest, "V − T₀"),
                (Some(v), _) => (v, "V"),
                (None, Some(_)) => (model.arena.zero(), "V"),
                (None, None) => (at_rest, "−L at rest"),
            };
            (sample(model, v, index, &mut state, &params, range), label, Vec::new())
        } else {
            let settings = SearchSettings { ranges: Vec::new(), momenta: momenta.to_vec() };
            let values = self.held_momenta(&settings, at.command)?;
            let system = self.system.as_ref().ok_or_else(|| located(at.command, "no model is loaded"))?;
            let held_momenta: Vec<(String, f64)> =
                cyclic.iter().zip(&values).map(|(&a, &p)| (system.model.coords[a].name.clone(), p)).collect();
            let mut reduced = reduction(system, &cyclic, &values, at.command)?;
            let Some(reduced) = reduced.system.as_mut() else {
                return Err(located(at.command, "every coordinate is cyclic: there is no potential to draw"));
            };
            let model = &mut reduced.model;
            let v = minus_at_rest(model, model.lagrangian);
            (sample(model, v, index, &mut state, &params, range), "V_eff", held_momenta)
        };
        let Some((pieces, stationary)) = sampled else {
            return Err(located(
                at.command,
                format!("{label} is undefined for {name} from {} to {}", range.0, range.1),
            )
            .with_hint("choose another range with `from A to B`"));
        };
        Ok(PotentialCurve {
            coordinate: name,
            label: label.to_string(),
            effective: !cyclic.is_empty(),
            momenta: held_momenta,
            held,
            range,
            pieces,
            stationary,
        })
    }
}

/// Whether `a` and `b` differ somewhere (decided by random evaluation).
fn differs(model: &mut Model, a: ExprId, b: ExprId) -> bool {
    let difference = model.arena.sub(a, b);
    let mut rng = crate::symbolic::identity::Rng::new(31);
    !crate::symbolic::identity::is_identically_zero(&model.arena, difference, &mut |_, r| r.uniform(0.5, 2.0), &mut rng)
}

/// −e at zero velocities: −L at rest, or −R at rest (the effective potential).
fn minus_at_rest(model: &mut Model, e: ExprId) -> ExprId {
    let zero = model.arena.zero();
    let rest: HashMap<_, _> = model.coords.iter().map(|co| (co.velocity, zero)).collect();
    let e = model.arena.substitute(e, &rest);
    model.arena.neg(e)
}

/// The finite pieces of a sampled curve and its stationary points.
type Sampled = (Vec<Vec<(f64, f64)>>, Vec<StationaryPoint>);

/// Samples `v` along coordinate `c` of `model` over `range`, the state
/// (q, q') otherwise as in `state`, at t = 0: the finite pieces of the
/// curve and the stationary points; `None` when `v` is nowhere finite.
fn sample(
    model: &mut Model,
    v: ExprId,
    c: usize,
    state: &mut [f64],
    params: &[f64],
    (lo, hi): (f64, f64),
) -> Option<Sampled> {
    let q_symbol = model.coords[c].q;
    let dv = model.arena.diff(v, q_symbol);
    let d2v = model.arena.diff(dv, q_symbol);
    let eval = Evaluator::new(model, params);
    let arena = &model.arena;
    let mut at = |e: ExprId, q: f64| {
        state[c] = q;
        eval.value(arena, e, 0.0, state, &[])
    };
    let qs: Vec<f64> = (0..LINE_SAMPLES).map(|k| lo + (hi - lo) * k as f64 / (LINE_SAMPLES - 1) as f64).collect();
    let vs: Vec<f64> = qs.iter().map(|&q| at(v, q)).collect();
    if vs.iter().all(|v| !v.is_finite()) {
        return None;
    }
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut broken = true;
    for (&q, &value) in qs.iter().zip(&vs) {
        if !value.is_finite() {
            broken = true;
            continue;
        }
        if broken {
            pieces.push(Vec::new());
            broken = false;
        }
        if let Some(piece) = pieces.last_mut() {
            piece.push((q, value));
        }
    }
    let ds: Vec<f64> = qs.iter().map(|&q| at(dv, q)).collect();
    let mut slopes: Vec<f64> = ds.iter().map(|d| d.abs()).filter(|d| d.is_finite()).collect();
    slopes.sort_by(f64::total_cmp);
    let slope_scale = slopes.get(slopes.len() / 2).copied().unwrap_or(0.0);
    let mut stationary = Vec::new();
    let mut zeros = 0;
    for k in 0..LINE_SAMPLES - 1 {
        let (a, b) = (ds[k], ds[k + 1]);
        let (q, kind) = if a == 0.0 {
            zeros += 1;
            let left = if k > 0 { ds[k - 1] } else { f64::NAN };
            let curvature = at(d2v, qs[k]);
            (qs[k], classify(left, b, curvature))
        } else if a * b < 0.0 {
            let root = bisect(&mut |q| at(dv, q), qs[k], qs[k + 1]);
            // Through a pole ∂V/∂q changes sign via infinity: it does not shrink as
            // bisection closes in, and is not small on the scale of the curve's slopes.
            let slope = at(dv, root).abs();
            if !(slope < 1e-3 * a.abs().min(b.abs()) || slope <= 1e-6 * slope_scale) {
                continue;
            }
            (root, if a < 0.0 { MarkerKind::Stable } else { MarkerKind::Unstable })
        } else {
            continue;
        };
        let value = at(v, q);
        if value.is_finite() {
            stationary.push(StationaryPoint { q, value, kind });
        }
    }
    if zeros > 10 {
        // ∂V/∂q vanishes on a whole stretch: no isolated stationary points to mark.
        stationary.clear();
    }
    Some((pieces, stationary))
}

/// The kind of a stationary point at a sample where ∂V/∂q is exactly 0,
/// from the slopes at the neighbouring samples, or else the curvature.
fn classify(left: f64, right: f64, curvature: f64) -> MarkerKind {
    let usable = |s: f64| s.is_finite() && s != 0.0;
    if usable(left) && usable(right) {
        return match (left < 0.0, right < 0.0) {
            (true, false) => MarkerKind::Stable,
            (false, true) => MarkerKind::Unstable,
            _ => MarkerKind::Neutral,
        };
    }
    if curvature > 0.0 {
        MarkerKind::Stable
    } else if curvature < 0.0 {
        MarkerKind::Unstable
    } else {
        MarkerKind::Neutral
    }
}

/// The figure of a potential curve and the report text.
fn figure_of(curve: &PotentialCurve) -> (Figure, String) {
    let q = &curve.coordinate;
    let label = &curve.label;
    let markers: Vec<Marker> = curve
        .stationary
        .iter()
        .map(|s| Marker { x: s.q, y: s.value, label: format!("{} ({q} = {})", word(s.kind), short(s.q)), kind: s.kind })
        .collect();
    let momenta: Vec<String> = curve.momenta.iter().map(|(c, p)| format!("p_{c} = {}", short(*p))).collect();
    let held: Vec<String> = curve.held.iter().map(|(c, x)| format!("{c} = {}", short(*x))).collect();
    let all_held: Vec<String> = momenta.iter().chain(&held).cloned().collect();
    let mut title =
        if curve.effective { format!("effective potential {label} along {q}") } else { format!("{label} along {q}") };
    if !all_held.is_empty() {
        title += &format!(" ({} held)", all_held.join(", "));
    }
    let mut figure = Figure::new(title, q.clone(), label.clone());
    figure.x_range = Some(curve.range);
    let values: Vec<f64> = curve.pieces.iter().flatten().map(|p| p.1).collect();
    figure.y_range = robust_range(&values, &markers);
    let list = |kind: MarkerKind| {
        let at: Vec<String> = curve.stationary.iter().filter(|s| s.kind == kind).map(|s| short(s.q)).collect();
        (!at.is_empty()).then(|| format!("{} at {q} = {}", word(kind), at.join(", ")))
    };
    let found: Vec<String> =
        [MarkerKind::Stable, MarkerKind::Unstable, MarkerKind::Neutral].into_iter().filter_map(list).collect();
    let mut what = format!("{label} along {q}");
    if !momenta.is_empty() {
        what += &format!(" with {}", momenta.join(", "));
    }
    if found.is_empty() {
        what += ", no stationary point";
    } else {
        what += &format!("; {}", found.join("; "));
    }
    figure.markers = markers;
    figure.series.push(Series { label: Some(label.clone()), paths: curve.pieces.clone(), stroke: Stroke::Data });
    (figure, what)
}

/// The label word of a stationary point.
fn word(kind: MarkerKind) -> &'static str {
    match kind {
        MarkerKind::Stable => "stable",
        MarkerKind::Unstable => "unstable",
        MarkerKind::Neutral => "flat",
    }
}

/// The vertical range of a curve that may blow up (−1/r or a centrifugal
/// barrier near 0): the full range, unless the extreme 2 % of the values
/// stretch it tenfold; then the middle half of the values widened by 75 %
/// of its height each way (within the full range), and the marked points.
fn robust_range(values: &[f64], markers: &[Marker]) -> Option<(f64, f64)> {
    let mut finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    finite.sort_by(f64::total_cmp);
    let full = padded_range(finite.iter().copied().chain(markers.iter().map(|m| m.y)), 0.08)?;
    if finite.is_empty() {
        return Some(full);
    }
    let len = finite.len();
    let k = len / 50;
    let (p_lo, p_hi) = (finite[k], finite[len - 1 - k]);
    if (full.1 - full.0) <= 10.0 * (p_hi - p_lo) || p_hi <= p_lo {
        return Some(full);
    }
    let (q1, q3) = (finite[len / 4], finite[(3 * len) / 4]);
    let widen = 0.75 * (q3 - q1).max(1e-9 * q1.abs().max(q3.abs())).max(f64::MIN_POSITIVE);
    let lo = (q1 - widen).max(finite[0]);
    let hi = (q3 + widen).min(finite[len - 1]);
    padded_range([lo, hi].into_iter().chain(markers.iter().map(|m| m.y)), 0.08)
}
