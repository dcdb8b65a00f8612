//! JSON documents of SPEC §6. The DTOs here are the only `Serialize`
//! types in mech; non-finite numbers are refused, never written.

use serde::Serialize;
use serde_json::{Map, Value, json};

use super::super::report::Report;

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
}

/// The report as one JSON value.
pub fn render(report: &Report) -> Result<Value, NonFinite> {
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
                        kind: c.kind,
                        function: &c.function,
                        row: &c.row,
                        gamma: &c.gamma,
                    })
                    .collect(),
                cyclic: &e.cyclic,
                autonomous: e.autonomous,
            })
            .unwrap_or(Value::Null)
        }
        Report::Lagrangian { text, latex } => json!({"lagrangian": text, "latex": latex}),
        Report::Momenta(rows) => {
            let mut m = Map::new();
            for r in rows {
                m.insert(format!("p_{}", r.coord), json!({"expr": r.expr, "conserved": r.conserved}));
            }
            json!({"momenta": m})
        }
        Report::Conserved(c) => {
            let momenta: Map<String, Value> =
                c.momenta.iter().map(|m| (format!("p_{}", m.coord), json!(m.expr))).collect();
            json!({"energy": c.energy, "energy_conserved": c.energy_conserved, "momenta": momenta})
        }
        Report::Print { expr, value } => {
            let v = match value {
                Some(vs) => Value::Array(vs.iter().map(|&x| finite(x, "value")).collect::<Result<_, _>>()?),
                None => Value::Null,
            };
            json!({"expr": expr, "value": v})
        }
        Report::Set(pairs) => {
            let mut m = Map::new();
            for (name, v) in pairs {
                m.insert(name.clone(), finite(*v, name)?);
            }
            json!({"set": m})
        }
        Report::Defined(what) => json!({"defined": what}),
        Report::Simulation(s) => simulation(s)?,
        Report::Wrote { path, what } => json!({"wrote": path, "contents": what}),
    })
}

fn simulation(s: &super::super::report::SimReport) -> Result<Value, NonFinite> {
    let mut state = Map::new();
    for (name, v) in &s.state {
        state.insert(name.clone(), finite(*v, name)?);
    }
    let mut doc = Map::new();
    doc.insert("t".into(), finite(s.t, "t")?);
    doc.insert("state".into(), Value::Object(state));
    doc.insert("steps".into(), json!(s.steps));
    doc.insert("rhs_evals".into(), json!(s.rhs_evals));
    if let Some(e) = &s.energy {
        doc.insert(
            "energy".into(),
            json!({
                "initial": finite(e.initial, "initial energy")?,
                "final": finite(e.final_, "final energy")?,
                "max_rel_drift": finite(e.max_rel_drift, "energy drift")?,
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
        doc.insert("warnings".into(), json!(s.warnings));
    }
    let t = &s.timing;
    doc.insert(
        "timing".into(),
        json!({"parse": t.parse, "derive": t.derive, "compile": t.compile, "integrate": t.integrate}),
    );
    if let Some(stop) = &s.stop {
        doc.insert("stopped".into(), json!(stop));
    }
    Ok(Value::Object(doc))
}
