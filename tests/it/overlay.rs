//! `plot poincare`: the sections of a grid of Hénon–Heiles orbits at one
//! energy — the starts on the surface at that energy, every point on the
//! energy surface, the grid window against the region's closed-form
//! extent, the skipped grid points against an independent count — and
//! its errors.

use mech::engine::{OverlayReport, OverlaySettings, SectionSettings};
use mech::numeric::ode::Direction;
use mech::session::report::Written;
use mech::syntax::ast::{Expr, ExprKind};
use mech::syntax::source::SourceId;
use mech::syntax::span::Span;
use mech::{Engine, Report, RunSettings};

use super::support::{errors, run, temp_path};

/// The Hénon–Heiles model, started on x = 0 at y = 0.1 with y' = 0 at energy E.
const HENON_HEILES: &str = "param E = 1/12, y0 = 0.1\ncoord x, y\n\
    L = (x'^2 + y'^2)/2 - (x^2 + y^2)/2 - x^2*y + y^3/3\n\
    init x = 0, y = y0, y' = 0, x' = sqrt(2*E - y0^2 + 2*y0^3/3)\n";

/// The energy of a Hénon–Heiles state (x, y, x', y'), written out independently of mech.
fn hh_energy(s: &[f64]) -> f64 {
    let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
    (vx * vx + vy * vy) / 2.0 + (x * x + y * y) / 2.0 + x * x * y - y * y * y / 3.0
}

/// An expression naming `name`, with a prime for a velocity.
fn name(name: &str) -> Expr {
    let span = Span::new(SourceId(0), 0, 0);
    let (base, primed) = match name.strip_suffix('\'') {
        Some(base) => (base, true),
        None => (name, false),
    };
    let e = Expr { kind: ExprKind::Name(base.to_string()), span };
    if primed { Expr { kind: ExprKind::Prime(Box::new(e), 1), span } } else { e }
}

/// The overlay of `x = 0 rising`, y' against y, at `energy` on a `grid` × `grid` grid, `n` points per orbit.
fn overlay(energy: f64, grid: usize, n: usize) -> Result<OverlayReport, mech::Error> {
    let mut engine = Engine::from_source("hh.mech", HENON_HEILES).expect("the model loads");
    let tight = RunSettings { rtol: 1e-12, atol: 1e-12, ..RunSettings::new(10.0) };
    engine.simulate(&tight, &mut mech::NoMonitor).expect("the run starts");
    let section = mech::engine::EventSetting {
        expr: name("x"),
        level: 0.0,
        direction: Direction::Rising,
        terminal: false,
        label: "x = 0".into(),
    };
    let settings = OverlaySettings {
        section: SectionSettings { section, count: Some(n), values: vec![name("y'"), name("y")] },
        energy: Some(energy),
        grid,
    };
    engine.poincare_overlay(&settings, &mut mech::NoMonitor)
}

/// The root of f in [a, b] (f(a) < 0 < f(b) or the reverse), by bisection.
fn root(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let sa = f(a).signum();
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m).signum() == sa { a = m } else { b = m }
    }
    0.5 * (a + b)
}

#[test]
fn a_henon_heiles_overlay_starts_at_its_energy_and_stays_on_the_energy_surface() {
    let energy = 1.0 / 12.0;
    let (grid, n) = (5, 40);
    let report = overlay(energy, grid, n).expect("the overlay runs");
    assert_eq!(report.energy, energy);
    assert_eq!(report.axes, [3, 1], "y' against y");
    assert!(!report.interrupted);

    // The window: y between the roots of y²/2 − y³/3 = E (found along y' = 0
    // to 1e-9), y' within ±√(2E) (its largest at y = 0, found along lines
    // through a few values of y: within 1 % of it, never beyond).
    let v = |y: f64| y * y / 2.0 - y * y * y / 3.0 - energy;
    let (y_lo, y_hi) = (root(v, -1.0, 0.0), root(v, 0.0, 1.0));
    let [(vy_lo, vy_hi), (wy_lo, wy_hi)] = report.window;
    assert!((wy_lo - y_lo).abs() < 1e-9 && (wy_hi - y_hi).abs() < 1e-9, "y in [{wy_lo}, {wy_hi}]");
    let vy_max = (2.0 * energy).sqrt();
    for end in [-vy_lo, vy_hi] {
        assert!(end <= vy_max + 1e-12 && end > 0.99 * vy_max, "y' reaches {end}, not {vy_max}");
    }

    // The starts skipped are the cell centres outside the region, counted independently.
    let centre = |(lo, hi): (f64, f64), i: usize| lo + (hi - lo) * (i as f64 + 0.5) / grid as f64;
    let mut outside = 0;
    for i in 0..grid {
        for j in 0..grid {
            let (vy, y) = (centre(report.window[0], i), centre(report.window[1], j));
            if vy * vy / 2.0 + y * y / 2.0 - y * y * y / 3.0 >= energy {
                outside += 1;
            }
        }
    }
    assert_eq!(report.skipped, outside);
    assert!(outside > 0 && report.orbits.len() == grid * grid - outside, "{outside} outside");

    for orbit in &report.orbits {
        let s = &orbit.start;
        assert_eq!(s[0], 0.0, "the start is on x = 0");
        assert!(s[2] > 0.0, "x' > 0 for rising crossings");
        assert!((hh_energy(s) - energy).abs() < 1e-14, "the start's energy {}", hh_energy(s));
        assert_eq!(orbit.section.points.len(), n);
        for p in &orbit.section.points {
            assert!(p.state[0].abs() < 1e-9 && p.state[2] > 0.0, "on x = 0, rising: {:?}", p.state);
            assert!(
                (hh_energy(&p.state) - energy).abs() < 1e-9,
                "off the energy surface by {}",
                hh_energy(&p.state) - energy
            );
        }
    }
    assert!(report.max_deviation < 1e-9, "{}", report.max_deviation);
}

#[test]
fn at_the_escape_energy_the_window_ends_at_the_saddle_and_above_it_is_refused() {
    let report = overlay(1.0 / 6.0, 3, 5).expect("the overlay runs");
    let [_, (_, y_hi)] = report.window;
    assert!((y_hi - 1.0).abs() < 1e-5, "the saddle at y = 1: {y_hi}");
    let Err(e) = overlay(0.2, 3, 5) else { panic!("above the escape energy the region is unbounded") };
    assert_eq!(e.code().0, "energy-unreachable");
}

#[test]
fn plot_poincare_writes_a_figure_at_the_initial_energy() {
    let path = temp_path("overlay.svg");
    let src = format!("{HENON_HEILES}plot poincare x = 0 rising grid 3 n 10 to \"{path}\"");
    let reports = run(&src).unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Wrote { content: Written::SectionOverlay { orbits, points, skipped, energy, .. }, .. }) =
        reports.last()
    else {
        panic!("plot poincare writes a figure: {reports:?}")
    };
    assert_eq!(*energy, 1.0 / 12.0, "the energy of init");
    assert_eq!(orbits + skipped, 9);
    assert_eq!(*points, 10 * orbits);
    let svg = std::fs::read_to_string(&path).expect("the figure is written");
    assert!(svg.contains("<circle") && svg.contains("Poincaré sections"), "an SVG of dots");
}

#[test]
fn bad_overlays_are_located() {
    let located = |command: &str, code: &str, at: &str| {
        let src = format!("{HENON_HEILES}{command}");
        let (d, text) = errors(&src);
        assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some(code), "{text}");
        let span = d.0[0].span.expect("located").range();
        assert_eq!(&src[span], at, "{text}");
    };
    located("plot poincare x + y = 0 y' vs y", "bad-overlay", "x + y");
    located("plot poincare x = 0 x' vs y", "bad-overlay", "x'");
    located("plot poincare x = 0 y vs y", "bad-overlay", "y");
    located("plot poincare x = 0 grid 0", "bad-option", "0");
    located("plot poincare x = 0 energy -1", "energy-unreachable", "-1");
    let (_, text) = errors(&format!("{HENON_HEILES}plot poincare x = 0 grid 2 grid 3"));
    assert!(text.contains("given twice"), "{text}");
    let driven = "param k = 1\ncoord x, y\nL = (x'^2 + y'^2)/2 - k*cos(t)*(x^2 + y^2)/2\ninit x = 0, y = 0.1, x' = 1\n";
    let (d, text) = errors(&format!("{driven}plot poincare x = 0 rising"));
    assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some("not-conservative"), "{text}");
}

#[test]
fn an_interrupted_overlay_draws_the_orbits_finished_and_fails_its_command() {
    // A display that says stop at its first call (as Ctrl-C does).
    struct StopNow;
    impl mech::Monitor for StopNow {
        fn on_step(&mut self, _: f64) -> bool {
            false
        }
    }
    let path = temp_path("interrupted_overlay.png");
    let mut session = mech::Session::new(mech::Mode::Script);
    session.set_progress(Box::new(StopNow));
    let src = format!("{HENON_HEILES}plot poincare x = 0 rising grid 6 n 300 to \"{path}\"");
    let id = session.add_source("stopped.mech", src);
    let mut written = Vec::new();
    let failed = session.run_source(id, &mut |_, r| written.push(r));
    let Err(d) = failed else { panic!("an interrupted overlay fails its command") };
    assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some("stopped-early"), "{}", d.0[0].message);
    let Some(Report::Wrote { content: Written::SectionOverlay { orbits, skipped, interrupted, .. }, .. }) =
        written.last()
    else {
        panic!("the overlay is reported: {written:?}")
    };
    assert!(*interrupted && orbits + skipped < 36, "{orbits} orbits, {skipped} skipped");
}
