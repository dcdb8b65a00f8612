//! Reports in the units their quantities are shown in. Reports hold SI
//! values; a coordinate declared in another unit (`coord x: cm`, `theta:
//! deg`) is shown in that unit, and its velocity in it per second, by text,
//! JSON and CSV alike (the labels come from the same [`NamedUnits`]). Mode
//! shapes and normal coordinates stay in SI: they mix every coordinate.

use std::borrow::Cow;

use crate::engine::{EquilibriaReport, ExtremalReport, ModesReport, SimReport};
use crate::units::NamedUnits;

use super::super::report::Report;

/// The report with every coordinate's value in its shown unit; borrowed
/// as it is when nothing needs converting.
pub fn shown(report: &Report) -> Cow<'_, Report> {
    match report {
        Report::Simulation(s) if converts(s.units.as_ref()) => Cow::Owned(Report::Simulation(simulation(s))),
        Report::Equilibria(e) if converts(e.units.as_ref()) => Cow::Owned(Report::Equilibria(equilibria(e))),
        Report::Modes(m) if converts(m.units.as_ref()) => Cow::Owned(Report::Modes(modes(m))),
        Report::Extremal(e) if converts(e.units.as_ref()) => Cow::Owned(Report::Extremal(extremal(e))),
        other => Cow::Borrowed(other),
    }
}

/// True when some quantity is shown in a unit other than SI.
fn converts(units: Option<&NamedUnits>) -> bool {
    units.is_some_and(|u| u.0.iter().any(|u| u.per_si != 1.0))
}

/// `values[i]` of `names[i]` in their shown units.
fn in_units(units: &NamedUnits, names: &[String], values: &mut [f64]) {
    for (name, v) in names.iter().zip(values) {
        *v = units.shown(name, *v);
    }
}

fn simulation(s: &SimReport) -> SimReport {
    let mut s = s.clone();
    let Some(units) = s.units.clone() else { return s };
    for (name, v) in &mut s.state {
        *v = units.shown(name, *v);
    }
    let names: Vec<String> = s.state.iter().map(|(n, _)| n.clone()).collect();
    in_units(&units, &names, &mut s.initial_state);
    for c in &mut s.crossings {
        in_units(&units, &names, &mut c.state);
    }
    s
}

fn equilibria(e: &EquilibriaReport) -> EquilibriaReport {
    let mut e = e.clone();
    let Some(units) = e.units.clone() else { return e };
    let velocities: Vec<String> = e.cyclic.iter().map(|c| format!("{c}'")).collect();
    for row in &mut e.points {
        in_units(&units, &e.coordinates, &mut row.point.q);
        in_units(&units, &velocities, &mut row.velocities);
    }
    for family in &mut e.families {
        in_units(&units, &e.coordinates, &mut family.branch.representative.q);
        in_units(&units, &velocities, &mut family.velocities);
        if let Some(curve) = &mut family.branch.curve {
            for point in &mut curve.points {
                in_units(&units, &e.coordinates, point);
            }
        }
    }
    for point in &mut e.singular {
        in_units(&units, &e.coordinates, point);
    }
    e
}

fn modes(m: &ModesReport) -> ModesReport {
    let mut m = m.clone();
    let Some(units) = m.units.clone() else { return m };
    in_units(&units, &m.coordinates, &mut m.modes.equilibrium);
    let velocities: Vec<String> = m.cyclic.iter().map(|c| format!("{c}'")).collect();
    in_units(&units, &velocities, &mut m.velocities);
    m
}

fn extremal(e: &ExtremalReport) -> ExtremalReport {
    let mut e = e.clone();
    let Some(units) = e.units.clone() else { return e };
    for (name, values) in e.coordinates.iter().zip(&mut e.path) {
        for v in values {
            *v = units.shown(name, *v);
        }
    }
    e
}
