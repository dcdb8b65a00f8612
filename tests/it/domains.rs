//! Coordinates' physical domains (`coord r in 0..inf`) and searches over
//! models that are undefined in part of the search region: what
//! `equilibria` and `modes` report, against closed forms, and the errors.

use mech::session::Report;
use mech::session::report::{EquilibriaReport, ModesReport};

use super::support::{assert_close, errors, mech_cli, run, temp_path};

/// The last report of a script, which must succeed.
fn last(src: &str) -> Report {
    run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}")).pop().expect("a report")
}

fn equilibria(src: &str) -> EquilibriaReport {
    match last(src) {
        Report::Equilibria(e) => e,
        other => panic!("expected equilibria, got {other:?}"),
    }
}

fn modes(src: &str) -> ModesReport {
    match last(src) {
        Report::Modes(m) => m,
        other => panic!("expected modes, got {other:?}"),
    }
}

/// A particle in a plane under an attraction k/r² and a harmonic pull r²/2
/// (m = k = 1), with p_φ = r₀²φ'₀ held. Its reduced potential is
/// V_eff = p²/(2r²) − 1/r + r²/2, whose stationary points solve
/// −p²/r³ + 1/r² + r = 0; the radial frequency there is
/// ω² = V_eff'' = 3p²/r⁴ − 2/r³ + 1. The steady-motion equation has a root
/// at r < 0 as well, where the model means nothing.
fn planet(coord: &str) -> String {
    format!(
        "param m = 1, k = 1\ncoord {coord}, phi: angle\n\
         L = 1/2*m*(r'^2 + r^2*phi'^2) + k/r - 1/2*r^2\ninit r = 1.2, phi' = 0.5\n"
    )
}

/// The positive root of −p²/r³ + 1/r² + r = 0, i.e. r⁴ + r − p² = 0, by Newton.
fn circular_radius(p: f64) -> f64 {
    let mut r = 1.0_f64;
    for _ in 0..100 {
        r -= (r.powi(4) + r - p * p) / (4.0 * r.powi(3) + 1.0);
    }
    r
}

#[test]
fn without_a_domain_the_search_also_finds_the_unphysical_negative_radius() {
    let e = equilibria(&format!("{}equilibria", planet("r")));
    assert!(e.points.iter().any(|row| row.point.q[0] < 0.0), "{e:?}");
}

#[test]
fn a_radius_in_0_to_inf_keeps_the_search_and_modes_on_the_circular_orbit() {
    let p = 1.2_f64 * 1.2 * 0.5;
    let r0 = circular_radius(p);
    let e = equilibria(&format!("{}equilibria", planet("r in 0..inf")));
    assert_eq!(e.points.len(), 1, "{e:?}");
    assert_close(e.points[0].point.q[0], r0, 1e-10, "the circular orbit's radius");
    let m = modes(&format!("{}modes", planet("r in 0..inf")));
    let omega2 = 3.0 * p * p / r0.powi(4) - 2.0 / r0.powi(3) + 1.0;
    assert_eq!(m.modes.modes.len(), 1);
    assert_close(m.modes.modes[0].omega, omega2.sqrt(), 1e-9, "the radial frequency");
}

#[test]
fn a_bounded_domain_selects_the_well_inside_it() {
    // V = (x² − 1)²: wells at x = ±1 (ω² = V'' = 8), a hump at 0.
    let model = "coord x in 0.5..3\nT = 1/2*x'^2\nV = (x^2 - 1)^2\n";
    let e = equilibria(&format!("{model}equilibria"));
    assert_eq!(e.points.len(), 1, "{e:?}");
    assert_close(e.points[0].point.q[0], 1.0, 1e-10, "the well");
    let m = modes(&format!("{model}modes"));
    assert_close(m.modes.modes[0].omega, 8.0_f64.sqrt(), 1e-9, "its frequency");
    // A closed domain keeps an equilibrium on its boundary.
    let e = equilibria("coord x in 0..inf\nT = 1/2*x'^2\nV = (x^2 - 1)^2\nequilibria");
    let xs: Vec<f64> = e.points.iter().map(|row| row.point.q[0]).collect();
    assert_eq!(xs.len(), 2, "{xs:?}");
    assert!(xs.iter().any(|&x| x.abs() < 1e-12) && xs.iter().any(|&x| (x - 1.0).abs() < 1e-10), "{xs:?}");
}

#[test]
fn a_domain_follows_the_parameters_it_is_written_with() {
    // Wells of V = −cos(2πx/a)·… every a: with x in 0..a·1.5 and a = 2, the wells at 0 and 2.
    let model = "param a = 2\ncoord x in -a/4..1.5*a\nT = 1/2*x'^2\nV = -cos(2*pi*x/a)\n";
    let wells = |src: &str| -> Vec<f64> {
        equilibria(src)
            .points
            .iter()
            .filter(|row| row.point.stability == mech::analysis::Stability::Stable)
            .map(|row| row.point.q[0])
            .collect()
    };
    let at_2 = wells(&format!("{model}equilibria"));
    assert_eq!(at_2.len(), 2, "{at_2:?}");
    let at_1 = wells(&format!("{model}set a = 1\nequilibria"));
    assert_eq!(at_1.len(), 2, "{at_1:?}");
    assert!(at_1.iter().all(|&x| (-0.25..=1.5).contains(&x)), "{at_1:?}");
    assert!(at_1.iter().any(|&x| (x - 1.0).abs() < 1e-10), "{at_1:?}");
}

#[test]
fn a_pendulum_bob_in_local_cartesian_coordinates_has_the_degenerate_pair() {
    // The bob's height −√(l² − x² − y²) is undefined beyond the circle x² + y² = l²:
    // those starts (and probes) are dropped instead of failing the command.
    let model = "param m = 1, l = 1, g = 9.81\ncoord x, y\n\
                 particle bob mass m at (x, y, -sqrt(l^2 - x^2 - y^2))\ngravity (0, 0, -g)\ninit x = 0.1\n";
    let e = equilibria(&format!("{model}equilibria"));
    assert_eq!(e.points.len(), 1, "{e:?}");
    let m = modes(&format!("{model}modes"));
    let omega: Vec<f64> = m.modes.modes.iter().map(|md| md.omega).collect();
    assert_eq!(omega.len(), 2);
    for w in omega {
        assert_close(w, 9.81_f64.sqrt(), 1e-9, "ω = √(g/l)");
    }
}

#[test]
fn a_model_undefined_at_every_start_says_where() {
    let (d, text) = errors("coord x\nT = 1/2*x'^2\nV = sqrt(-1 - x^2)\nequilibria");
    let diagnostic = &d.0[0];
    assert_eq!(diagnostic.code.map(|c| c.0), Some("undefined-everywhere"), "{text}");
    assert!(text.contains("x = "), "{text}");
    assert!(diagnostic.hints.iter().any(|h| h.contains("coord x in")), "{text}");
}

#[test]
fn bad_domains_are_located_errors() {
    // At the command that searches, with the domain shown as well.
    let src = "param l = 1\ncoord x in l..0\nT = 1/2*x'^2\nV = x^2\nequilibria";
    let (d, text) = errors(src);
    let diagnostic = &d.0[0];
    assert_eq!(diagnostic.code.map(|c| c.0), Some("empty-domain"), "{text}");
    assert_eq!(&src[diagnostic.span.expect("located").range()], "equilibria", "{text}");
    assert!(diagnostic.labels.iter().any(|l| &src[l.span.range()] == "in l..0"), "{text}");
    let cases: [(&str, &str, &str); 3] = [
        ("coord x in inf..0\nT = 1/2*x'^2\nV = x^2", "inf", "syntax"),
        ("coord x, y in x..1\nT = 1/2*(x'^2 + y'^2)\nV = x^2 + y^2", "x", "not-constant"),
        ("coord x in 0..1\nT = 1/2*x'^2\nV = x^2\nequilibria x in 2..3", "equilibria x in 2..3", "empty-domain"),
    ];
    for (src, at, code) in cases {
        let (d, text) = errors(src);
        let diagnostic = &d.0[0];
        let span = diagnostic.span.unwrap_or_else(|| panic!("unlocated:\n{text}"));
        assert_eq!(&src[span.range()], at, "{text}");
        assert_eq!(diagnostic.code.map(|c| c.0), Some(code), "{text}");
    }
}

#[test]
fn eom_json_reports_the_domains() {
    let path = temp_path("domains_planet.mech");
    std::fs::write(&path, planet("r in 0..inf")).expect("write the model");
    let (status, out, err) = mech_cli(&["eom", "--json", &path]);
    assert_eq!(status, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(doc["domains"], serde_json::json!({"r": [0.0, null]}));
    let (_, text, _) = mech_cli(&["eom", &path]);
    assert!(text.contains("domains: r in 0..inf"), "{text}");
}

#[test]
fn a_run_that_leaves_its_domain_is_warned_about_at_the_first_sample_outside() {
    use mech::session::report::Warning;
    // x = cos 2t leaves x ≥ 0 at t = π/4; samples every 0.01.
    let warnings = |domain: &str| -> Vec<Warning> {
        let src = format!("coord x in {domain}\nT = 1/2*x'^2\nV = 2*x^2\ninit x = 1\nsimulate 3 dt 0.01");
        match last(&src) {
            Report::Simulation(s) => s.warnings,
            other => panic!("expected a run, got {other:?}"),
        }
    };
    let left = warnings("0..inf");
    assert_eq!(left.len(), 1, "{left:?}");
    let Warning::LeftDomain { coordinate, t, value, .. } = &left[0] else { panic!("{left:?}") };
    assert_eq!(coordinate, "x");
    let quarter = std::f64::consts::FRAC_PI_4;
    assert!(*t > quarter && *t <= quarter + 0.01 + 1e-12, "t = {t}");
    assert_close(*value, (2.0 * t).cos(), 1e-7, "x there");
    assert!(warnings("-1.5..1.5").is_empty());
}
