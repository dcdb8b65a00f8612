//! JSON documents of SPEC §6. The DTOs here are the only `Serialize`
//! types in mech; non-finite numbers are refused, never written.

use serde::Serialize;

use crate::units::NamedUnits;
use serde_json::{Map, Value, json};

use super::super::report::{
    EquilibriaReport, LinearizeReport, LinearizedAbout, LyapunovReport, ModesReport, PeriodKind, PrintedAt, Report,
    RunSummary, SectionReport, Written,
};
use crate::analysis::{Equilibrium, Stability};
use crate::numeric::ode::{Direction, StopReason};

/// A non-finite number met while writing JSON.
#[derive(Debug, thiserror::Error)]
#[error("the result contains a non-finite number ({what})")]
pub struct NonFinite {
    /// Which quantity.
    pub what: String,
}

/// A finite JSON number, or an error naming the quantity.
pub fn finite(x: f64, what: &str) -> Result<Value, NonFinite> {
    if x.is_finite() { Ok(json!(x)) } else { Err(NonFinite { what: what.to_string() }) }
}

#[derive(Serialize)]
struct Constraint<'a> {
    name: &'a str,
    kind: &'a str,
    function: &'a str,
    row: &'a [String],
    gamma: &'a str,
}

#[derive(Serialize)]
struct Eom<'a> {
    coordinates: &'a [String],
    parameters: Map<String, Value>,
    mass_matrix: &'a [Vec<String>],
    forcing: &'a [String],
    constraints: Vec<Constraint<'a>>,
    cyclic: &'a [String],
    autonomous: bool,
    domains: Map<String, Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    along: Option<&'a str>,
}

/// The report as one JSON value.
pub fn render(report: &Report) -> Result<Value, NonFinite> {
    let report = &*super::shown::shown(report);
    Ok(match report {
        Report::Eom(e) => {
            let mut parameters = Map::new();
            for (name, v) in &e.parameters {
                parameters.insert(name.clone(), finite(*v, name)?);
            }
            serde_json::to_value(Eom {
                coordinates: &e.coordinates,
                parameters,
                mass_matrix: &e.mass_matrix,
                forcing: &e.forcing,
                constraints: e
                    .constraints
                    .iter()
                    .map(|c| Constraint {
                        name: &c.name,
                        kind: match c.kind {
                            crate::derive::ConstraintKind::Holonomic => "holonomic",
                            crate::derive::ConstraintKind::Velocity => "velocity",
                        },
                        function: &c.function,
                        row: &c.row,
                        gamma: &c.gamma,
                    })
                    .collect(),
                cyclic: &e.cyclic,
                autonomous: e.autonomous,
                domains: e
                    .domains
                    .iter()
                    .map(|(name, d)| {
                        let end = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
                        (name.clone(), json!([end(d.lo), end(d.hi)]))
                    })
                    .collect(),
                along: e.along.as_deref(),
            })
            .unwrap_or(Value::Null)
        }
        Report::Lagrangian(l) => json!({"lagrangian": l.text, "latex": l.latex}),
        Report::Momenta(rows) => {
            let mut m = Map::new();
            for r in rows {
                m.insert(format!("p_{}", r.coord), json!({"expr": r.expr, "conserved": r.conserved}));
            }
            json!({"momenta": m})
        }
        Report::Hamiltonian(h) => {
            let mut equations = Map::new();
            for r in &h.equations {
                if let Some(rate) = &r.coordinate_rate {
                    equations.insert(format!("{}'", r.coord), json!(rate));
                }
                equations.insert(format!("{}'", r.momentum), json!(r.momentum_rate));
            }
            json!({
                "form": if h.hamiltonian.is_some() { "exact" } else { "structured" },
                "hamiltonian": h.hamiltonian,
                "latex": h.latex,
                "coordinates": h.coordinates,
                "momenta": h.momenta,
                "mass_matrix": h.mass_matrix,
                "b": h.offset,
                "effective_potential": h.effective_potential,
                "blocks": h.blocks,
                "equations": equations,
                "separable": h.separable,
                "verlet": h.verlet,
                "conserved": h.energy_conserved,
            })
        }
        Report::Conserved(c) => {
            let momenta: Map<String, Value> =
                c.momenta.iter().map(|m| (format!("p_{}", m.coord), json!(m.expr))).collect();
            match &c.along {
                Some(x) => json!({"along": x, "beltrami": c.energy, "beltrami_conserved": c.energy_conserved,
                                  "momenta": momenta}),
                None => json!({"energy": c.energy, "energy_conserved": c.energy_conserved, "jacobi": c.jacobi,
                               "momenta": momenta}),
            }
        }
        Report::Fictitious(f) => {
            let rows: Vec<Value> =
                f.rows.iter().map(|r| json!({"coord": r.coord, "kind": r.kind.name(), "expr": r.expr})).collect();
            json!({"frames": f.frames, "fictitious": rows})
        }
        Report::Print(p) => {
            let expr = &p.expr;
            let v = match &p.value {
                Some(vs) => Value::Array(vs.iter().map(|&x| finite(x, "value")).collect::<Result<_, _>>()?),
                None => Value::Null,
            };
            let at = match p.at {
                PrintedAt::Start => json!({"state": "start", "t": 0.0}),
                PrintedAt::End(t) => json!({"state": "end", "t": finite(t, "time")?}),
                PrintedAt::Time(t) => json!({"state": "time", "t": finite(t, "time")?}),
                PrintedAt::Equilibrium(n) => json!({"state": "equilibrium", "number": n}),
            };
            let mut doc = json!({"expr": expr, "value": v, "at": at});
            if let Some(unit) = &p.unit {
                doc["unit"] = json!(unit);
            }
            if let Some(columns) = p.columns {
                doc["columns"] = json!(columns);
            }
            doc
        }
        Report::Inertia(r) => super::inertia::inertia_json(r)?,
        Report::Principal(r) => json!({
            "tensor": super::inertia::tensor_json(&r.tensor)?,
            "principal": super::inertia::principal_json(&r.principal)?,
        }),
        Report::Integral(i) => json!({
            "integral": finite(i.value, "integral")?,
            "expr": i.expr,
            "from": finite(i.from, "time")?,
            "to": finite(i.to, "time")?,
        }),
        Report::EventsArmed(events) => {
            let list: Vec<Value> =
                events.iter().map(|(label, d)| json!({"event": label, "direction": direction(*d)})).collect();
            json!({"events": list})
        }
        Report::Period(p) => json!({
            "period": finite(p.period, "period")?,
            "coordinate": p.coordinate,
            "kind": match p.kind { PeriodKind::Oscillation => "oscillation", PeriodKind::Rotation => "rotation" },
            "cycles": p.cycles,
            "from": finite(p.from, "time")?,
            "to": finite(p.to, "time")?,
            "spread": finite(p.spread, "period spread")?,
        }),
        Report::Set(pairs) => {
            let mut m = Map::new();
            for (name, v) in pairs {
                m.insert(name.clone(), finite(*v, name)?);
            }
            json!({"set": m})
        }
        Report::Defined(what) => json!({"defined": super::text::defined(what)}),
        Report::Simulation(s) => simulation(s)?,
        Report::Equilibria(e) => equilibria(e)?,
        Report::Modes(m) => modes(m)?,
        Report::Linearize(r) => linearize(r)?,
        Report::Extremal(e) => extremal(e)?,
        Report::Wrote { path, content } => json!({"wrote": path, "contents": super::text::written(content)}),
        Report::Section { section, axes, wrote } => poincare(section, axes, wrote.as_ref())?,
        Report::Lyapunov(l) => lyapunov(l)?,
        Report::Swept { sweep, files } => super::sweep::json(sweep, files)?,
    })
}

/// `lyapunov`: the exponents and every estimate of the history.
fn lyapunov(l: &LyapunovReport) -> Result<Value, NonFinite> {
    let numbers = |xs: &[f64], what: &str| xs.iter().map(|&x| finite(x, what)).collect::<Result<Vec<_>, _>>();
    let mut history = Vec::with_capacity(l.history.len());
    for (t, estimate) in &l.history {
        history.push(json!({"t": finite(*t, "time")?, "exponents": numbers(estimate, "exponent")?}));
    }
    let mut doc = run_json(&l.run)?;
    doc.insert("exponents".into(), json!(numbers(&l.exponents, "exponent")?));
    doc.insert("sum".into(), finite(l.exponents.iter().sum(), "sum")?);
    doc.insert("history".into(), json!(history));
    let (names, values): (Vec<String>, Vec<f64>) = l.state.iter().cloned().unzip();
    doc.insert("state".into(), named(names, &values, "state")?);
    doc.insert("interval".into(), finite(l.interval, "interval")?);
    Ok(Value::Object(doc))
}

/// The run behind a report: final time, time reached, method, cost,
/// timing, and `stopped` after an early stop.
fn run_json(r: &RunSummary) -> Result<Map<String, Value>, NonFinite> {
    let (t, stop) = (&r.timing, &r.stop);
    let value = json!({
        "t_end": finite(r.t_end, "final time")?, "t": finite(r.t, "t")?, "method": r.method.name(),
        "rtol": r.rtol, "atol": r.atol, "steps": r.steps, "rhs_evals": r.rhs_evals,
        "timing": {"parse": t.parse, "derive": t.derive, "compile": t.compile, "integrate": t.integrate},
        "stopped": r.stopped_early().then(|| json!({"code": super::text::stop_code(stop), "message": stop.to_string()})),
    });
    Ok(value.as_object().cloned().unwrap_or_default())
}

/// `poincare`: every point with its time, state and the values asked for (null where absent).
fn poincare(s: &SectionReport, axes: &[String], wrote: Option<&(String, Written)>) -> Result<Value, NonFinite> {
    let mut points = Vec::with_capacity(s.points.len());
    for p in &s.points {
        let (state, values) =
            (named(s.state_names.iter().cloned(), &p.state, "state")?, named(axes.to_vec(), &p.values, "value")?);
        points.push(json!({"t": finite(p.t, "section time")?, "state": state, "values": values}));
    }
    let energy = match s.energy {
        Some(e) => {
            json!({"initial": finite(e.initial, "energy")?, "max_deviation": finite(e.max_deviation, "energy deviation")?})
        }
        None => Value::Null,
    };
    let mut doc = run_json(&s.run)?;
    doc.insert("section".into(), json!({"event": s.label, "direction": direction(s.direction)}));
    doc.insert("points".into(), json!(points));
    doc.insert("count".into(), json!(s.points.len()));
    doc.insert("asked".into(), json!(s.asked));
    doc.insert("energy".into(), energy);
    let wrote = wrote.map(|(path, content)| json!({"path": path, "contents": super::text::written(content)}));
    doc.insert("wrote".into(), json!(wrote));
    Ok(Value::Object(doc))
}

/// `extremize` (SPEC §8): value, multipliers, first integrals, nodes, residual, path.
fn extremal(e: &super::super::report::ExtremalReport) -> Result<Value, NonFinite> {
    let mut multipliers = Map::new();
    for (name, v) in &e.multipliers {
        multipliers.insert(name.clone(), finite(*v, name)?);
    }
    let mut integrals = Map::new();
    for i in &e.integrals {
        integrals.insert(i.name.clone(), finite(i.value, &i.label)?);
    }
    let mut path = Map::new();
    let numbers = |xs: &[f64], what: &str| -> Result<Value, NonFinite> {
        Ok(Value::Array(xs.iter().map(|&x| finite(x, what)).collect::<Result<_, _>>()?))
    };
    path.insert(e.independent.clone(), numbers(&e.x, "the path")?);
    for (name, values) in e.coordinates.iter().zip(&e.path) {
        path.insert(name.clone(), numbers(values, "the path")?);
    }
    let mut others = Vec::new();
    for o in &e.others {
        let mut m = Map::new();
        for (name, v) in &o.multipliers {
            m.insert(name.clone(), finite(*v, name)?);
        }
        others.push(json!({"value": finite(o.value, "value")?, "multipliers": m, "nodes": o.nodes}));
    }
    let mut doc = json!({
        "value": finite(e.value, "the value of the functional")?,
        "multipliers": multipliers,
        "integrals": integrals,
        "nodes": e.nodes,
        "residual": finite(e.residual, "residual")?,
        "error": finite(e.error, "error estimate")?,
        "stretched": e.stretched,
        "tol": e.tol,
        "limited": e.limited,
        "others": others,
        "path": path,
        "starts": e.starts,
        "iterations": e.iterations,
        "rhs_evals": e.rhs_evals,
        "timing": {"total": e.seconds, "derive": e.derive_seconds},
    });
    if let Value::Object(map) = &mut doc {
        units_field(map, e.units.as_ref(), &[]);
    }
    Ok(doc)
}

fn simulation(s: &super::super::report::SimReport) -> Result<Value, NonFinite> {
    let mut state = Map::new();
    for (name, v) in &s.state {
        state.insert(name.clone(), finite(*v, name)?);
    }
    let mut doc = Map::new();
    let independent = s.along.as_deref().unwrap_or("t");
    doc.insert(independent.into(), finite(s.t, independent)?);
    doc.insert("state".into(), Value::Object(state));
    doc.insert("steps".into(), json!(s.steps));
    doc.insert("rhs_evals".into(), json!(s.rhs_evals));
    if let (Some(e), Some(_)) = (&s.energy, &s.along) {
        doc.insert(
            "beltrami".into(),
            json!({
                "initial": finite(-e.initial, "initial Beltrami integral")?,
                "final": finite(-e.final_, "final Beltrami integral")?,
                "max_rel_drift": finite(e.max_rel_drift, "Beltrami integral drift")?,
            }),
        );
    } else if let Some(e) = &s.energy {
        doc.insert(
            "energy".into(),
            json!({
                "initial": finite(e.initial, "initial energy")?,
                "final": finite(e.final_, "final energy")?,
                "max_rel_drift": finite(e.max_rel_drift, "energy drift")?,
                "jacobi": e.jacobi,
            }),
        );
    }
    if !s.multipliers.is_empty() {
        let mut multipliers = Map::new();
        for (name, v) in &s.multipliers {
            multipliers.insert(name.clone(), finite(*v, name)?);
        }
        doc.insert("multipliers".into(), Value::Object(multipliers));
    }
    if let Some((position, velocity)) = s.constraint_residual {
        doc.insert(
            "constraint_residual".into(),
            json!({"position": finite(position, "constraint residual")?,
                   "velocity": finite(velocity, "constraint residual")?}),
        );
    }
    if !s.warnings.is_empty() {
        let warnings: Vec<String> = s.warnings.iter().map(super::text::warning).collect();
        doc.insert("warnings".into(), json!(warnings));
    }
    let t = &s.timing;
    doc.insert(
        "timing".into(),
        json!({"parse": t.parse, "derive": t.derive, "compile": t.compile, "integrate": t.integrate}),
    );
    if s.canonical {
        doc.insert("canonical".into(), json!(true));
    }
    if s.stopped_early() {
        let stopped = json!({"code": super::text::stop_code(&s.stop), "message": super::text::stop_failure(s)});
        doc.insert("stopped".into(), stopped);
    }
    if !s.events.is_empty() {
        let events: Vec<Value> = s
            .events
            .iter()
            .map(|e| json!({"event": e.label, "direction": direction(e.direction), "terminal": e.terminal}))
            .collect();
        doc.insert("events".into(), Value::Array(events));
        let mut crossings = Vec::with_capacity(s.crossings.len());
        for c in &s.crossings {
            let names = s.state.iter().map(|(name, _)| name.clone());
            crossings.push(json!({
                "event": c.event,
                "t": finite(c.t, "event time")?,
                "direction": if c.rising { "rising" } else { "falling" },
                "state": named(names, &c.state, "state")?,
            }));
        }
        doc.insert("crossings".into(), Value::Array(crossings));
    }
    if let StopReason::Event { t, event } = s.stop {
        doc.insert("stopped_at_event".into(), json!({"event": event, "t": finite(t, "event time")?}));
    }
    units_field(&mut doc, s.units.as_ref(), &[("t", "s"), ("energy", "kg·m²/s²")]);
    Ok(Value::Object(doc))
}

/// `"units": {"x": "m", "x'": "m/s", …}` with the report's own quantities
/// (`extra`), in a model with units; nothing in a model without.
fn units_field(doc: &mut Map<String, Value>, units: Option<&NamedUnits>, extra: &[(&str, &str)]) {
    let Some(units) = units else { return };
    let mut map: Map<String, Value> = units.0.iter().map(|u| (u.name.clone(), json!(u.unit))).collect();
    map.extend(extra.iter().map(|(n, u)| (n.to_string(), json!(u))));
    doc.insert("units".into(), Value::Object(map));
}

/// The word of an event's direction.
fn direction(d: Direction) -> &'static str {
    match d {
        Direction::Rising => "rising",
        Direction::Falling => "falling",
        Direction::Either => "either",
    }
}

/// `{"name": value, …}` from names and finite values.
fn named(names: impl IntoIterator<Item = String>, values: &[f64], what: &str) -> Result<Value, NonFinite> {
    let mut m = Map::new();
    for (name, &v) in names.into_iter().zip(values) {
        let value = finite(v, &format!("{what} {name}"))?;
        m.insert(name, value);
    }
    Ok(Value::Object(m))
}

/// The SPEC §6 word for a stability class.
fn stability(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Unstable => "unstable",
        Stability::Marginal => "marginal",
    }
}

/// The fields of one equilibrium: `q`, `stability`, `eigenvalues`, `frequencies`.
fn equilibrium_fields(coordinates: &[String], p: &Equilibrium) -> Result<Map<String, Value>, NonFinite> {
    let mut doc = Map::new();
    doc.insert("q".into(), named(coordinates.iter().cloned(), &p.q, "coordinate")?);
    doc.insert("stability".into(), json!(stability(p.stability)));
    let eigenvalues = p
        .eigenvalues
        .iter()
        .map(|&(re, im)| Ok(json!([finite(re, "eigenvalue")?, finite(im, "eigenvalue")?])))
        .collect::<Result<Vec<Value>, NonFinite>>()?;
    doc.insert("eigenvalues".into(), Value::Array(eigenvalues));
    let frequencies = p.frequencies.iter().map(|&w| finite(w, "frequency")).collect::<Result<Vec<_>, _>>()?;
    doc.insert("frequencies".into(), Value::Array(frequencies));
    Ok(doc)
}

/// Adds `momenta` and `velocities` of a steady motion (nothing without cyclic coordinates).
fn steady_fields(
    doc: &mut Map<String, Value>,
    cyclic: &[String],
    momenta: &[f64],
    velocities: &[f64],
) -> Result<(), NonFinite> {
    if cyclic.is_empty() {
        return Ok(());
    }
    doc.insert("momenta".into(), named(cyclic.iter().map(|c| format!("p_{c}")), momenta, "momentum")?);
    doc.insert("velocities".into(), named(cyclic.iter().map(|c| format!("{c}'")), velocities, "velocity")?);
    Ok(())
}

/// `{"equilibria": [...]}`, plus `continuum` and `singular` when there are any.
fn equilibria(e: &EquilibriaReport) -> Result<Value, NonFinite> {
    let mut points = Vec::with_capacity(e.points.len());
    for row in &e.points {
        let mut doc = equilibrium_fields(&e.coordinates, &row.point)?;
        steady_fields(&mut doc, &e.cyclic, &e.momenta, &row.velocities)?;
        multiplier_field(&mut doc, &e.constraints, &row.multipliers)?;
        points.push(Value::Object(doc));
    }
    let mut top = Map::new();
    top.insert("equilibria".into(), Value::Array(points));
    units_field(&mut top, e.units.as_ref(), &[("frequencies", "rad/s"), ("eigenvalues", "1/s")]);
    if !e.families.is_empty() {
        let mut families = Vec::with_capacity(e.families.len());
        for family in &e.families {
            let b = &family.branch;
            let mut doc = equilibrium_fields(&e.coordinates, &b.representative)?;
            let free: Vec<&String> = b.free_coords.iter().filter_map(|&a| e.coordinates.get(a)).collect();
            doc.insert("free".into(), json!(free));
            let tangent = b
                .tangent
                .iter()
                .map(|t| named(e.coordinates.iter().cloned(), t, "tangent"))
                .collect::<Result<_, _>>()?;
            doc.insert("tangent".into(), Value::Array(tangent));
            if let Some(curve) = &b.curve {
                let points = curve
                    .points
                    .iter()
                    .map(|p| named(e.coordinates.iter().cloned(), p, "curve point"))
                    .collect::<Result<Vec<_>, _>>()?;
                doc.insert("curve".into(), json!({"closed": curve.closed, "points": points}));
            }
            steady_fields(&mut doc, &e.cyclic, &e.momenta, &family.velocities)?;
            multiplier_field(&mut doc, &e.constraints, &family.multipliers)?;
            families.push(Value::Object(doc));
        }
        top.insert("continuum".into(), Value::Array(families));
    }
    if !e.singular.is_empty() {
        let singular = e
            .singular
            .iter()
            .map(|q| Ok(json!({"q": named(e.coordinates.iter().cloned(), q, "coordinate")?})))
            .collect::<Result<Vec<Value>, NonFinite>>()?;
        top.insert("singular".into(), Value::Array(singular));
    }
    Ok(Value::Object(top))
}

/// `"multipliers": {"rod": λ, …}` at rest, for a model with constraints.
fn multiplier_field(doc: &mut Map<String, Value>, names: &[String], values: &[f64]) -> Result<(), NonFinite> {
    if !names.is_empty() && names.len() == values.len() {
        doc.insert("multipliers".into(), named(names.iter().cloned(), values, "multiplier")?);
    }
    Ok(())
}

/// `{"equilibrium": {...}, "modes": [...]}` (SPEC §6), plus steady-motion and non-oscillating parts.
fn modes(m: &ModesReport) -> Result<Value, NonFinite> {
    let names = || m.coordinates.iter().cloned();
    let mut doc = Map::new();
    doc.insert("equilibrium".into(), named(names(), &m.modes.equilibrium, "coordinate")?);
    let mut modes = Vec::with_capacity(m.modes.modes.len());
    for md in &m.modes.modes {
        let mut mode = Map::new();
        mode.insert("omega".into(), finite(md.omega, "omega")?);
        mode.insert("frequency".into(), finite(md.frequency, "frequency")?);
        let period = match md.period {
            Some(p) => finite(p, "period")?,
            None => Value::Null,
        };
        mode.insert("period".into(), period);
        mode.insert("shape".into(), named(names(), &md.shape, "shape")?);
        if md.quadrature.iter().any(|&x| x != 0.0) {
            mode.insert("quadrature".into(), named(names(), &md.quadrature, "quadrature")?);
        }
        if md.damping_rate != 0.0 {
            mode.insert("damping_rate".into(), finite(md.damping_rate, "damping rate")?);
        }
        if let Some(family) = md.family {
            mode.insert("degenerate_family".into(), json!(family));
        }
        modes.push(Value::Object(mode));
    }
    doc.insert("modes".into(), Value::Array(modes));
    if !m.modes.real_modes.is_empty() {
        let real = m
            .modes
            .real_modes
            .iter()
            .map(|r| {
                Ok(json!({"exponent": finite(r.exponent, "exponent")?, "shape": named(names(), &r.shape, "shape")?}))
            })
            .collect::<Result<Vec<Value>, NonFinite>>()?;
        doc.insert("non_oscillating".into(), Value::Array(real));
    }
    steady_fields(&mut doc, &m.cyclic, &m.momenta, &m.velocities)?;
    if m.full {
        doc.insert("full".into(), json!(true));
    }
    let d = &m.decomposition;
    let amplitudes = d
        .amplitudes
        .iter()
        .map(|a| {
            let optional = |x: Option<f64>, what| x.map_or(Ok(Value::Null), |x| finite(x, what));
            Ok(json!({"coordinate": finite(a.coordinate, "normal coordinate")?,
                      "velocity": finite(a.velocity, "normal velocity")?,
                      "amplitude": optional(a.amplitude, "amplitude")?, "phase": optional(a.phase, "phase")?}))
        })
        .collect::<Result<Vec<Value>, NonFinite>>()?;
    let (q, v) = d.unexplained;
    let mut initial = json!({"amplitudes": amplitudes,
                             "unexplained": [finite(q, "unexplained")?, finite(v, "unexplained")?]});
    if !d.non_oscillating.is_empty() {
        let coefficients =
            d.non_oscillating.iter().map(|&c| finite(c, "coefficient")).collect::<Result<Vec<Value>, NonFinite>>()?;
        initial["non_oscillating"] = Value::Array(coefficients);
    }
    doc.insert("initial".into(), initial);
    units_field(&mut doc, m.units.as_ref(), &[("omega", "rad/s"), ("frequency", "Hz"), ("period", "s")]);
    Ok(Value::Object(doc))
}

/// The `linearize` document: the state, the matrices as rows, A, its eigenvalues, ω² and λ.
fn linearize(r: &LinearizeReport) -> Result<Value, NonFinite> {
    let rows = |m: &[Vec<f64>], what: &str| -> Result<Value, NonFinite> {
        let rows = m.iter().map(|row| row.iter().map(|&x| finite(x, what)).collect::<Result<Vec<Value>, _>>());
        Ok(Value::Array(rows.map(|r| r.map(Value::Array)).collect::<Result<Vec<Value>, _>>()?))
    };
    let numbers = |xs: &[f64], what: &str| xs.iter().map(|&x| finite(x, what)).collect::<Result<Vec<Value>, _>>();
    let names = || r.coordinates.iter().cloned();
    let mut doc = Map::new();
    let about = match r.about {
        LinearizedAbout::Equilibrium { number, .. } => json!({"equilibrium": number}),
        LinearizedAbout::State => json!("state"),
    };
    doc.insert("about".into(), about);
    doc.insert("coordinates".into(), json!(r.coordinates));
    doc.insert("q".into(), named(names(), &r.q, "coordinate")?);
    doc.insert("q'".into(), named(r.coordinates.iter().map(|c| format!("{c}'")), &r.v, "velocity")?);
    if let Some(z) = &r.directions {
        doc.insert("directions".into(), rows(z, "allowed direction")?);
    }
    for (key, m) in
        [("M", &r.mass), ("K", &r.stiffness), ("C", &r.damping), ("G", &r.gyroscopic), ("A", &r.first_order)]
    {
        doc.insert(key.into(), rows(m, key)?);
    }
    let eigenvalues = r
        .eigenvalues
        .iter()
        .map(|&(re, im)| Ok(json!([finite(re, "eigenvalue")?, finite(im, "eigenvalue")?])))
        .collect::<Result<Vec<Value>, NonFinite>>()?;
    doc.insert("eigenvalues".into(), Value::Array(eigenvalues));
    doc.insert("stability".into(), json!(stability(r.stability)));
    doc.insert("natural".into(), json!(r.natural));
    if r.state_space {
        doc.insert("state_space".into(), json!(true));
    }
    doc.insert("omega_squared".into(), Value::Array(numbers(&r.omega_squared, "omega squared")?));
    if let Some(scale) = &r.scale {
        let powers: Map<String, Value> = scale.iter().map(|(n, p)| (n.clone(), json!(p))).collect();
        doc.insert("scale".into(), Value::Object(powers));
        doc.insert("lambda".into(), Value::Array(numbers(&r.lambda, "lambda")?));
    }
    if !r.inputs.is_empty() {
        doc.insert("inputs".into(), json!(r.inputs));
        doc.insert("F_u".into(), rows(&r.input_forces, "F_u")?);
        doc.insert("B".into(), rows(&r.input_matrix, "B")?);
    }
    doc.insert("residual".into(), finite(r.residual.largest, "residual")?);
    doc.insert("balanced".into(), json!(r.residual.balanced()));
    steady_fields(&mut doc, &r.cyclic, &r.momenta, &r.cyclic.iter().map(|c| velocity_of(r, c)).collect::<Vec<_>>())?;
    Ok(Value::Object(doc))
}

/// The velocity of coordinate `c` in a `linearize` report.
fn velocity_of(r: &LinearizeReport, c: &str) -> f64 {
    r.coordinates.iter().position(|x| x == c).map_or(0.0, |i| r.v[i])
}
