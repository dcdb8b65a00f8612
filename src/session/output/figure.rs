//! Figures from the engine's data: titles, labels, strokes and markers for
//! `plot` (series, phase portraits, potentials, mode shapes) and `animate`.
//! The data is computed by the engine; this only words and styles it.

use crate::analysis::{Continuation, NormalModes, Stability, StationaryKind};
use crate::engine::{
    AnimationFrames, EnergyPortrait, LyapunovReport, OverlayReport, PotentialCurve, SectionReport, SweepReport,
};
use crate::numeric::ode::Direction;
use crate::plot::modes::significant;
use crate::plot::{Anchor, Animation, Body, Figure, Link, Marker, MarkerKind, ModePanel, Series, Stroke, padded_range};

/// A number for a label: 4 significant digits.
pub fn short(x: f64) -> String {
    if x.abs() < 1e-9 { "0".into() } else { significant(x, 4) }
}

/// `plot e1, e2 [vs x]`: one series per expression over a shared abscissa.
pub fn series(labels: &[String], x_label: Option<&str>, xs: &[f64], columns: &[Vec<f64>]) -> Figure {
    let x_name = x_label.unwrap_or("t").to_string();
    let mut figure = Figure::new(labels.join(", "), x_name.clone(), labels.join(", "));
    if x_label.is_some() {
        figure.title = format!("{} vs {x_name}", labels.join(", "));
    }
    for (label, values) in labels.iter().zip(columns) {
        figure.series.push(Series::data(label.clone(), xs.iter().copied().zip(values.iter().copied()).collect()));
    }
    figure
}

/// `poincare … plot a vs b`: the points of the section as dots, a against
/// b, titled with the surface and, for a conservative system, the energy.
pub fn section(report: &SectionReport, axes: &[String]) -> Figure {
    let (y_label, x_label) = match axes {
        [y, x, ..] => (y.clone(), x.clone()),
        _ => (String::new(), String::new()),
    };
    let mut title = format!("Poincaré section {}", surface_label(&report.label, report.direction));
    if let Some(energy) = report.energy {
        title += &format!(", h = {}", significant(energy.initial, 6));
    }
    let mut figure = Figure::new(title, x_label, y_label);
    let points = report.points.iter().filter_map(|p| match p.values[..] {
        [y, x, ..] => Some((x, y)),
        _ => None,
    });
    let count = report.points.len();
    let label = format!("{count} point{}", if count == 1 { "" } else { "s" });
    figure.series.push(Series { label: Some(label), paths: vec![points.collect()], stroke: Stroke::Dots });
    figure
}

/// `plot poincare`: each orbit's points as dots of its own colour, titled
/// with the surface, the energy and the number of orbits.
pub fn overlay(report: &OverlayReport, axes: &[String]) -> Figure {
    let [y, x] = report.axes;
    let label = |i: usize, axis: usize| axes.get(i).cloned().unwrap_or_else(|| report.state_names[axis].clone());
    let title = format!(
        "Poincaré sections {}, h = {}: {} orbits",
        surface_label(&report.label, report.direction),
        significant(report.energy, 6),
        report.orbits.len()
    );
    let mut figure = Figure::new(title, label(1, x), label(0, y));
    for orbit in &report.orbits {
        let points = orbit.section.points.iter().map(|p| (p.state[x], p.state[y])).collect();
        figure.series.push(Series { label: None, paths: vec![points], stroke: Stroke::Dots });
    }
    figure
}

/// A surface and its direction, for a title: `x = 0 (rising)`.
fn surface_label(label: &str, direction: Direction) -> String {
    match direction {
        Direction::Rising => format!("{label} (rising)"),
        Direction::Falling => format!("{label} (falling)"),
        Direction::Either => label.to_string(),
    }
}

/// `plot lyapunov`: each exponent's estimate against log₁₀ t, titled with the values reached.
pub fn lyapunov(report: &LyapunovReport) -> Figure {
    let values: Vec<String> = report.exponents.iter().map(|&x| significant(x, 4)).collect();
    let title = format!("Lyapunov exponents at t = {}: {}", short(report.run.t), values.join(", "));
    let mut figure = Figure::new(title, "log10 t", "estimate (per unit time)");
    for i in 0..report.exponents.len() {
        let points = report.history.iter().map(|(t, e)| (t.log10(), e[i])).collect();
        figure.series.push(Series::data(format!("λ{}", i + 1), points));
    }
    let all: Vec<f64> = report.history.iter().flat_map(|(_, e)| e.iter().copied()).collect();
    figure.y_range = crate::plot::robust_range(&all, &[]);
    figure
}

/// `plot phase q`: q' against q along the last run, its start marked.
pub fn phase_path(name: &str, y_label: &str, path: Vec<(f64, f64)>) -> Figure {
    let mut figure = phase_figure(name, y_label);
    if let Some(&(x, y)) = path.first() {
        figure.markers.push(Marker { x, y, label: "start".into(), kind: MarkerKind::Neutral });
    }
    figure.series.push(Series::data("last run", path));
    figure
}

/// `plot phase q grid` for one coordinate with h conserved: level sets,
/// separatrices, the last run and the equilibria.
pub fn energy_levels(name: &str, y_label: &str, portrait: EnergyPortrait) -> Figure {
    let mut figure = phase_figure(name, y_label);
    if !portrait.momenta.is_empty() {
        let held: Vec<String> = portrait.momenta.iter().map(|(c, p)| format!("p_{c} = {}", short(*p))).collect();
        figure.title = format!("{} at {}", figure.title, held.join(", "));
    }
    figure.series.push(Series { label: Some("h = const".into()), paths: portrait.levels, stroke: Stroke::Faint });
    if !portrait.separatrices.is_empty() {
        figure.series.push(Series {
            label: Some("separatrix".into()),
            paths: portrait.separatrices,
            stroke: Stroke::Highlight,
        });
    }
    figure.series.push(Series { label: Some("last run".into()), paths: portrait.trajectory, stroke: Stroke::Data });
    for &(q, y, unstable) in &portrait.equilibria {
        let (kind, label) = if unstable { (MarkerKind::Unstable, "unstable") } else { (MarkerKind::Stable, "stable") };
        figure.markers.push(Marker { x: q, y, label: label.into(), kind });
    }
    figure.x_range = Some(portrait.q_range);
    figure.y_range = Some(portrait.y_range);
    figure
}

/// `plot phase q grid` otherwise: the last run among trajectories started around it.
pub fn family(name: &str, y_label: &str, path: Vec<(f64, f64)>, family: Vec<Vec<(f64, f64)>>) -> Figure {
    let mut figure = phase_figure(name, y_label);
    // The window is the last run's (the family may wander off, as chaotic ones do).
    figure.x_range = padded_range(path.iter().map(|p| p.0), 0.35);
    figure.y_range = padded_range(path.iter().map(|p| p.1), 0.35);
    figure.series.push(Series { label: Some("nearby starts".into()), paths: family, stroke: Stroke::Faint });
    if let Some(&(x, y)) = path.first() {
        figure.markers.push(Marker { x, y, label: "start".into(), kind: MarkerKind::Neutral });
    }
    figure.series.push(Series::data("last run", path));
    figure
}

fn phase_figure(name: &str, y_label: &str) -> Figure {
    Figure::new(format!("phase portrait of {name}"), name.to_string(), y_label.to_string())
}

/// `plot potential`: the curve, its stationary points marked, titled with what is held.
pub fn potential(curve: &PotentialCurve) -> Figure {
    let q = &curve.coordinate;
    let label = curve.kind.symbol();
    let markers: Vec<Marker> = curve
        .stationary
        .iter()
        .map(|s| Marker {
            x: s.q,
            y: s.value,
            label: format!("{} ({q} = {})", stationary_word(s.kind), short(s.q)),
            kind: marker_kind(s.kind),
        })
        .collect();
    let momenta = curve.momenta.iter().map(|(c, p)| format!("p_{c} = {}", short(*p)));
    let held = curve.held.iter().map(|(c, x)| format!("{c} = {}", short(*x)));
    let all_held: Vec<String> = momenta.chain(held).collect();
    let mut title =
        if curve.effective() { format!("effective potential {label} along {q}") } else { format!("{label} along {q}") };
    if !all_held.is_empty() {
        title += &format!(" ({} held)", all_held.join(", "));
    }
    let mut figure = Figure::new(title, q.clone(), label.to_string());
    figure.x_range = Some(curve.range);
    let values: Vec<f64> = curve.pieces.iter().flatten().map(|p| p.1).collect();
    figure.y_range = crate::plot::robust_range(&values, &markers);
    figure.markers = markers;
    figure.series.push(Series { label: Some(label.to_string()), paths: curve.pieces.clone(), stroke: Stroke::Data });
    figure
}

/// The label word of a stationary point.
pub fn stationary_word(kind: StationaryKind) -> &'static str {
    match kind {
        StationaryKind::Minimum => "stable",
        StationaryKind::Maximum => "unstable",
        StationaryKind::Inflection => "flat",
    }
}

/// How a stationary point is marked.
fn marker_kind(kind: StationaryKind) -> MarkerKind {
    match kind {
        StationaryKind::Minimum => MarkerKind::Stable,
        StationaryKind::Maximum => MarkerKind::Unstable,
        StationaryKind::Inflection => MarkerKind::Neutral,
    }
}

/// The title and panels of a mode-shape figure: one panel per oscillation
/// or zero-frequency mode, titled with ω, under a title naming the equilibrium.
pub fn mode_shapes(modes: &NormalModes, coordinates: &[String]) -> (String, Vec<ModePanel>) {
    let panels = modes.modes.iter().map(|m| ModePanel { omega: m.omega, shape: m.shape.clone() }).collect();
    let at: Vec<String> = coordinates
        .iter()
        .zip(&modes.equilibrium)
        .map(|(c, q)| format!("{c} = {}", significant(if q.abs() < 1e-12 { 0.0 } else { *q }, 4)))
        .collect();
    (format!("normal modes about {}", at.join(", ")), panels)
}

/// The animation of the particles, with GIF frames `frame_delay` hundredths of a second apart.
pub fn animation(frames: AnimationFrames, frame_delay: u16) -> Animation {
    const AXES: [&str; 3] = ["x", "y", "z"];
    let bodies = frames
        .names
        .iter()
        .zip(&frames.relative_masses)
        .map(|(name, &relative_mass)| Body { name: name.clone(), relative_mass })
        .collect();
    let links =
        frames.rods.iter().map(|r| Link { from: r.from.map_or(Anchor::Origin, Anchor::Body), to: r.to }).collect();
    Animation {
        title: frames.names.join(", "),
        x_label: AXES.get(frames.axes.0).copied().unwrap_or("x").into(),
        y_label: AXES.get(frames.axes.1).copied().unwrap_or("y").into(),
        bodies,
        links,
        times: frames.times,
        positions: frames.positions,
        frame_delay,
    }
}

/// `sweep … equilibria plot q vs P`: the bifurcation diagram, each branch
/// of each coordinate named drawn solid where it is stable and dashed where
/// it is not, the bifurcations marked.
pub fn bifurcation_diagram(report: &SweepReport, continuation: &Continuation, columns: &[String]) -> Figure {
    let p = &report.parameter;
    let mut figure = Figure::new(format!("{} vs {p}: equilibria", columns.join(", ")), p.clone(), columns.join(", "));
    for name in columns {
        let Some(c) = report.names.iter().position(|n| n == name) else { continue };
        let (mut stable, mut unstable) = (Vec::new(), Vec::new());
        for (index, branch) in continuation.branches.iter().enumerate() {
            let mut points: Vec<(f64, f64, bool)> =
                branch.points.iter().map(|b| (b.p, b.q[c], b.stability == Stability::Stable)).collect();
            // A branch born or ended at a bifurcation is drawn from (or to) the point located.
            for b in continuation.bifurcations.iter().filter(|b| b.others.contains(&index)) {
                let (Some(&first), Some(&last)) = (points.first(), points.last()) else { continue };
                if (b.p - first.0).abs() <= (b.p - last.0).abs() {
                    points.insert(0, (b.p, b.q[c], first.2));
                } else {
                    points.push((b.p, b.q[c], last.2));
                }
            }
            for piece in crate::plot::pieces_by_flag(&points) {
                if piece.0 { stable.push(piece.1) } else { unstable.push(piece.1) }
            }
        }
        figure.series.push(Series { label: Some(format!("{name} stable")), paths: stable, stroke: Stroke::Data });
        figure.series.push(Series { label: Some(format!("{name} unstable")), paths: unstable, stroke: Stroke::Dashed });
        for b in &continuation.bifurcations {
            let label = super::sweep::bifurcation_word(b.kind).to_string();
            figure.markers.push(Marker { x: b.p, y: b.q[c], label, kind: MarkerKind::Neutral });
        }
    }
    figure
}

/// `sweep … plot a, b vs P`: columns of the rows against the parameter.
pub fn sweep_columns(parameter: &str, names: &[String], columns: Vec<Vec<(f64, f64)>>) -> Figure {
    let mut figure = Figure::new(format!("{} vs {parameter}", names.join(", ")), parameter, names.join(", "));
    for (name, points) in names.iter().zip(columns) {
        figure.series.push(Series::data(name.clone(), points));
    }
    figure
}
