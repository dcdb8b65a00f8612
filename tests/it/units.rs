//! Units and dimensions (SPEC §13): values in units converted to SI, models
//! with units checked, and every kind of dimensional mistake a located
//! error with both spans labelled and both dimensions named.

use super::support::{errors, run};

/// Parameters and coordinates with units that the cases below build on.
const BASE: &str = "param m = 2 kg, k = 40 N/m, l = 1 m, g = 9.81 m/s^2, b = 0.5 kg/s, n = 2, t_max = 10 s
coord x: m, theta: angle, y: m
";

/// A kinetic energy in which every coordinate moves.
const KINETIC: &str = "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\n";

/// (the model after [`BASE`], the source of both labelled spans, the
/// dimensions both must show): each a dimensional mistake.
const CASES: &[(&str, [&str; 2], [&str; 2])] = &[
    // Sums whose terms disagree.
    (
        "T = 1/2*m*x'^2 + 1/2*m*x' + m*y'^2 + m*theta'^2",
        ["1/2*m*x'^2", "1/2*m*x'"],
        ["kg·m²/s² (energy)", "kg·m/s (momentum)"],
    ),
    ("L = 1/2*m*(x'^2 + y'^2) - k*x", ["1/2*m*(x'^2 + y'^2)", "k*x"], ["kg·m²/s² (energy)", "kg·m/s² (force)"]),
    ("T = 1/2*m*(x'^2 + y'^2 + theta'^2)", ["x'^2", "theta'^2"], ["m²/s²", "1/s²"]),
    (
        "let h = l*cos(theta)\nT = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*h + m*h",
        ["m*g*h", "m*h"],
        ["kg·m²/s² (energy)", "kg·m"],
    ),
    (
        "fn spring(c, d) = 1/2*c*d^2\nT = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = spring(k, x) + m*x",
        ["spring(k, x)", "m*x"],
        ["kg·m²/s² (energy)", "kg·m"],
    ),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = 1/2*k*x^2 + t",
        ["1/2*k*x^2", "t"],
        ["kg·m²/s² (energy)", "s (time)"],
    ),
    (
        "param w = sqrt(k/m) + g\nT = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2",
        ["sqrt(k/m)", "g"],
        ["1/s (frequency)", "m/s² (acceleration)"],
    ),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*sqrt(x^2 + l)", ["x^2", "l"], ["m² (area)", "m (length)"]),
    // An energy that is not one.
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = k*x", ["V", "k*x"], ["kg·m²/s² (energy)", "kg·m/s² (force)"]),
    (
        "T = 1/2*m*l*(x'^2/l^2 + y'^2/l^2 + theta'^2)",
        ["T", "1/2*m*l*(x'^2/l^2 + y'^2/l^2 + theta'^2)"],
        ["kg·m²/s² (energy)", "kg·m/s² (force)"],
    ),
    ("L = 1/2*m*x'", ["L", "1/2*m*x'"], ["kg·m²/s² (energy)", "kg·m/s (momentum)"]),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ndissipation 1/2*m*x'^2",
        ["dissipation", "1/2*m*x'^2"],
        ["kg·m²/s³ (power)", "kg·m²/s² (energy)"],
    ),
    // Functions of quantities that must be pure numbers.
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*sin(x)", ["sin", "x"], ["dimensionless", "m (length)"]),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*cos(x')",
        ["cos", "x'"],
        ["dimensionless", "m/s (velocity)"],
    ),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*exp(-t)", ["exp", "-t"], ["dimensionless", "s (time)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*log(m)", ["log", "m"], ["dimensionless", "kg (mass)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*tan(t)", ["tan", "t"], ["dimensionless", "s (time)"]),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*sinh(y')",
        ["sinh", "y'"],
        ["dimensionless", "m/s (velocity)"],
    ),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*2^t", ["2", "t"], ["dimensionless", "s (time)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*x^l", ["x", "l"], ["m (length)", "m (length)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = k*x^n", ["x", "n"], ["m (length)", "dimensionless"]),
    // Arguments, components and constraint sides that disagree.
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = m*g*l*atan2(x, t)", ["x", "t"], ["m (length)", "s (time)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nV = k*l*min(x, t)", ["x", "t"], ["m (length)", "s (time)"]),
    ("let r = (x, theta)\nparticle bob mass m at r\nT = 1/2*m*y'^2", ["x", "theta"], ["m (length)", "dimensionless"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nconstraint x' = l", ["x'", "l"], ["m/s (velocity)", "m (length)"]),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nconstraint rod: x^2 + y^2 = l",
        ["x^2 + y^2", "l"],
        ["m² (area)", "m (length)"],
    ),
    // Initial values in the wrong unit.
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ninit x = 0.5 s", ["x", "0.5 s"], ["m (length)", "s (time)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ninit x' = 2 m", ["x", "2 m"], ["m/s (velocity)", "m (length)"]),
    ("T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ninit y = 0.5", ["y", "0.5"], ["m (length)", "dimensionless"]),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ninit theta = 3 cm",
        ["theta", "3 cm"],
        ["dimensionless", "m (length)"],
    ),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ninit theta' = 1 m/s",
        ["theta", "1 m/s"],
        ["1/s (frequency)", "m/s (velocity)"],
    ),
    // Forces that are not energy per unit of their coordinate.
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nforce on x -b*x",
        ["x", "-b*x"],
        ["kg·m/s² (force)", "kg·m/s (momentum)"],
    ),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nforce on theta -b*theta'",
        ["theta", "-b*theta'"],
        ["kg·m²/s² (energy)", "kg/s²"],
    ),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nforce at (x, y) (-b*x, 0)",
        ["(x, y)", "(-b*x, 0)"],
        ["m (length)", "kg·m/s (momentum)"],
    ),
    // Particles, bodies and gravity.
    ("particle bob mass n at (x, y)\nT = 1/2*m*l^2*theta'^2", ["n", "(x, y)"], ["dimensionless", "m (length)"]),
    (
        "T = 1/2*m*(x'^2 + y'^2)\nbody rod mass m at (x, y) inertia m angle theta",
        ["m", "theta"],
        ["kg (mass)", "dimensionless"],
    ),
    (
        "particle bob mass m at (x, y)\nT = 1/2*m*l^2*theta'^2\ngravity (0, -k)",
        ["(0, -k)", "m"],
        ["kg/s² (stiffness)", "kg (mass)"],
    ),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\ncoord r: m in 0..t_max",
        ["r", "t_max"],
        ["m (length)", "s (time)"],
    ),
    // A tensor of inertia is a mass times a length squared.
    (
        "let I = inertia rod mass m length l\nT = 1/2*m*(x'^2 + y'^2) + 1/2*I[1][1]*theta'",
        ["1/2*m*(x'^2 + y'^2)", "1/2*I[1][1]*theta'"],
        ["kg·m²/s² (energy)", "kg·m²/s (angular momentum)"],
    ),
    (
        "let I = inertia cube mass m size l about (l, 0, g)\nT = 1/2*m*(x'^2 + y'^2) + 1/2*I[1][1]*theta'^2",
        ["l", "g"],
        ["m (length)", "m/s² (acceleration)"],
    ),
    // Frames: a rate of turning is 1/s, an origin a position.
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nframe spin rotating k about (0, 0, 1)",
        ["spin", "k"],
        ["1/s (frequency)", "kg/s² (stiffness)"],
    ),
    (
        "T = 1/2*m*(x'^2 + y'^2) + 1/2*m*l^2*theta'^2\nframe lift accelerating (0, 0, g*t)",
        ["lift", "(0, 0, g*t)"],
        ["m (length)", "m/s (velocity)"],
    ),
];

/// The source text of a span of `src`.
fn text_of(src: &str, span: mech::syntax::span::Span) -> &str {
    src.get(span.range()).unwrap_or_default()
}

#[test]
fn every_dimensional_mistake_shows_both_spans_and_both_dimensions() {
    assert!(CASES.len() >= 30);
    let failures: Vec<String> =
        CASES.iter().filter_map(|&(model, spans, dimensions)| mistake(model, spans, dimensions)).collect();
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), CASES.len(), failures.join("\n"));
}

/// What is wrong with the error for one case, if anything.
fn mistake(model: &str, spans: [&str; 2], dimensions: [&str; 2]) -> Option<String> {
    let src = format!("{BASE}{model}\n");
    let (diagnostics, text) = errors(&src);
    let first = &diagnostics.0[0];
    if !first.code.is_some_and(|c| mech::units::UnitsError::CODES.contains(&c)) {
        return Some(format!("not a dimension error for {model:?}:\n{text}"));
    }
    let labelled: Vec<&str> = first.labels.iter().map(|l| text_of(&src, l.span)).collect();
    if let Some(want) = spans.iter().find(|want| !labelled.contains(want)) {
        return Some(format!("no label on `{want}` for {model:?}; labels on {labelled:?}:\n{text}"));
    }
    let primary = first.span.map(|s| text_of(&src, s));
    if !primary.is_some_and(|p| spans.contains(&p)) {
        return Some(format!("primary span {primary:?} for {model:?}"));
    }
    if let Some(dimension) = dimensions.iter().find(|d| !text.contains(*d)) {
        return Some(format!("`{dimension}` not shown for {model:?}:\n{text}"));
    }
    (!text.contains("bad.mech:")).then(|| format!("not located for {model:?}:\n{text}"))
}

#[test]
fn a_missing_factor_is_suggested() {
    let src = format!("{BASE}T = 1/2*m*l*theta'^2 + 1/2*m*l*(x'^2 + y'^2)/l^2\n");
    let (_, text) = errors(&src);
    assert!(text.contains("hint: multiply by a length?"), "{text}");
    let src = format!("{BASE}L = 1/2*m*x'\n");
    let (_, text) = errors(&src);
    assert!(text.contains("hint: multiply by a velocity?"), "{text}");
}

#[test]
fn an_unknown_unit_is_located_with_a_suggestion() {
    let (d, text) = errors("param m = 2 kgg\ncoord x: m\nT = 1/2*m*x'^2\n");
    assert_eq!(d.0[0].code, Some(mech::Code("unknown-unit")));
    assert!(text.contains("bad.mech:1:13") && text.contains("did you mean `kg`?"), "{text}");
    let (_, text) = errors("coord x: length\nT = 1/2*x'^2\n");
    assert!(text.contains("unknown unit `length`") && text.contains("bad.mech:1:10"), "{text}");
}

#[test]
fn a_model_without_units_is_not_checked() {
    // The same mistake as a case above, with no unit anywhere: no error.
    let src = "param m = 2, k = 40\ncoord x\nT = 1/2*m*x'^2\nV = 1/2*k*x^2 + k*x\n";
    assert!(run(src).is_ok());
}

#[test]
fn zero_and_derived_parameters_fit_their_dimensions() {
    let src = format!(
        "{BASE}param w = sqrt(k/m), x0 = 0, v0 = l*w\n{KINETIC}V = 1/2*k*(x - x0)^2 + m*g*l*(1 - cos(theta)) + 1/2*m*w^2*y^2\n\
         init x = 30 cm, x' = v0, y = 0, theta = 90 deg, theta' = w\n"
    );
    let (session, _) = super::support::session_after(&src);
    let model = &session.system().expect("the model loads").model;
    let at = |name: &str| model.init[model.coord_index(name).expect("a coordinate")].clone();
    let value = |e| model.eval_constant(e, &model.parameter_values(&Default::default()));
    assert_eq!(value(at("x").position.expect("x has an initial value")), 0.3);
    assert_eq!(value(at("theta").position.expect("theta has an initial value")), std::f64::consts::FRAC_PI_2);
    let w = (40.0f64 / 2.0).sqrt();
    assert!((value(at("x").velocity.expect("x' has an initial value")) - w).abs() < 1e-12);
}

/// The numbers a script reports: every simulation's final state, every
/// equilibrium's coordinates, every mode's ω and every printed value.
fn numbers(src: &str) -> Vec<f64> {
    use mech::session::Report;
    let reports = run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    let mut out = Vec::new();
    for r in &reports {
        match r {
            Report::Simulation(s) => out.extend(s.state.iter().map(|(_, v)| *v)),
            Report::Equilibria(e) => out.extend(e.points.iter().flat_map(|p| p.point.q.iter().copied())),
            Report::Modes(m) => out.extend(m.modes.modes.iter().map(|mode| mode.omega)),
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => out.extend(v.iter().copied()),
            _ => {}
        }
    }
    out
}

#[test]
fn every_example_with_units_gives_the_numbers_of_its_unitless_twin() {
    for name in ["spring_pendulum", "double_pendulum"] {
        let with_units = std::fs::read_to_string(format!("examples/{name}.mech")).expect("the example exists");
        let without = std::fs::read_to_string(format!("tests/data/units/{name}.mech")).expect("its twin exists");
        assert!(with_units.contains(" kg") && !without.contains(" kg"), "{name}: one with units, one without");
        let (a, b) = (numbers(&with_units), numbers(&without));
        assert!(a.len() > 3, "{name} reports numbers");
        assert_eq!(a, b, "{name}: the same numbers with and without units");
    }
}

#[test]
fn set_converts_a_value_in_units_and_checks_its_dimension() {
    let src = format!("{BASE}{KINETIC}V = 1/2*k*x^2\nset l = 50 cm, x = 20 cm\nprint l\nprint x at start\n");
    let reports = run(&src).expect("the script runs");
    assert_eq!(super::support::printed(&reports), [0.5, 0.2]);
    let (d, text) = errors(&format!("{BASE}{KINETIC}set g = 2 s\n"));
    assert_eq!(d.0[0].code, Some(mech::Code("wrong-unit")));
    assert!(text.contains("m/s² (acceleration)") && text.contains("s (time)"), "{text}");
}

#[test]
fn outputs_carry_units_in_a_model_with_units() {
    use mech::session::output::json;
    let src = format!(
        "{BASE}{KINETIC}V = 1/2*k*x^2 + 1/2*k*y^2 + m*g*l*(1 - cos(theta))\nequilibria\nmodes\nsimulate 1\nprint m*x'\n"
    );
    let reports = run(&src).expect("the script runs");
    let doc = |i: usize| json::render(&reports[i]).expect("finite");
    let (eq, modes, sim) = (doc(0), doc(1), doc(2));
    assert_eq!(eq["units"]["x"], "m");
    assert_eq!(eq["units"]["theta"], "rad");
    assert_eq!(modes["units"]["omega"], "rad/s");
    assert_eq!(modes["units"]["frequency"], "Hz");
    assert_eq!(modes["units"]["period"], "s");
    assert_eq!(sim["units"]["x'"], "m/s");
    assert_eq!(sim["units"]["theta'"], "rad/s");
    assert_eq!(doc(3)["unit"], "kg·m/s");
    // A model without units has no `units` field at all.
    let plain = run("param k = 1\ncoord x\nT = 1/2*x'^2\nV = 1/2*k*x^2\nequilibria\n").expect("runs");
    assert!(json::render(&plain[0]).expect("finite").get("units").is_none());
}

#[test]
fn the_stdlib_constants_carry_their_units() {
    let orbit = "use \"stdlib/coords\"\nuse \"stdlib/constants\"\nparam M = 5.972e24 kg, m = 1000 kg
coord r: m, phi: angle\nparticle sat mass m at polar(r, phi)\nV = -G*M*m/r
init r = 7000 km, phi' = 1.0e-3 rad/s\nequilibria r in 1e6..1e8\n";
    let reports = run(orbit).expect("the orbit runs");
    let mech::Report::Equilibria(e) = &reports[0] else { panic!("equilibria first") };
    // The circular orbit of angular momentum p = m r0² φ0': r = p²/(G M m²).
    let p = 1000.0 * 7.0e6f64.powi(2) * 1.0e-3;
    let expected = p * p / (6.6743e-11 * 5.972e24 * 1000.0f64.powi(2));
    let r = e.points[0].point.q[0];
    assert!((r - expected).abs() < 1e-9 * expected, "r = {r}, expected {expected}");
    assert_eq!(e.units.as_ref().and_then(|u| u.get("phi'")), Some("rad/s"));
    // Without the satellite's mass the potential is an energy per mass.
    let (_, text) = errors(&orbit.replace("V = -G*M*m/r", "V = -G*M/r"));
    assert!(text.contains("m²/s² (energy per mass)") && text.contains("hint: multiply by a mass?"), "{text}");
}

#[test]
fn a_dimension_error_from_the_command_line_exits_1_located() {
    let path = super::support::temp_path("pendulum_units.mech");
    let src =
        "param m = 2 kg, l = 50 cm, g = 9.81 m/s^2\ncoord theta: angle\nT = 1/2*m*l*theta'^2\nV = -m*g*l*cos(theta)\n";
    std::fs::write(&path, src).expect("writable");
    let (code, out, err) = super::support::mech_cli(&["check", &path]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("pendulum_units.mech:3:5"), "{err}");
    assert!(err.contains("kg·m²/s² (energy)") && err.contains("kg·m/s² (force)"), "{err}");
    assert!(err.contains("hint: multiply by a length?"), "{err}");
    // With the missing length, the same file checks, and its JSON carries units.
    std::fs::write(&path, src.replace("1/2*m*l*theta'^2", "1/2*m*l^2*theta'^2")).expect("writable");
    let (code, out, err) = super::support::mech_cli(&["modes", &path, "--json"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(doc["units"]["theta"], "rad");
    let omega = doc["modes"][0]["omega"].as_f64().expect("ω");
    assert!((omega - (9.81f64 / 0.5).sqrt()).abs() < 1e-9, "ω = {omega}: 50 cm is 0.5 m");
    // `--set` takes a unit, converted to SI and checked against the quantity's dimension.
    let (code, out, err) =
        super::support::mech_cli(&["modes", &path, "--set", "l=2 m", "--set", "g=162 cm/s^2", "--json"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let omega = doc["modes"][0]["omega"].as_f64().expect("ω");
    assert!((omega - (1.62f64 / 2.0).sqrt()).abs() < 1e-12, "ω = {omega}: 162 cm/s² on a 2 m string");
    let (code, out, err) = super::support::mech_cli(&["modes", &path, "--set", "l=2 s"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("--set l=2 s:1:9") && err.contains("m (length)") && err.contains("s (time)"), "{err}");
}

#[test]
fn a_parameter_without_a_unit_is_named_as_the_likely_cause() {
    let src = "param m = 2 kg, c = 0.3\ncoord x: m\nT = 1/2*m*x'^2\nforce on x -c*x'\n";
    let (_, text) = errors(src);
    assert!(text.contains("`c` is written without a unit, so it is a pure number"), "{text}");
    assert!(text.contains("hint: multiply by a damping coefficient?"), "{text}");
}

#[test]
fn expressions_in_commands_are_checked_too() {
    let model = format!("{BASE}{KINETIC}V = 1/2*k*x^2 + 1/2*k*y^2 + m*g*l*(1 - cos(theta))\n");
    // Each command's expression, with the two parts that disagree and their dimensions.
    let cases = [
        ("print x + x'", ["x", "x'"], ["m (length)", "m/s (velocity)"]),
        ("simulate 1\nplot x + x' vs t", ["x", "x'"], ["m (length)", "m/s (velocity)"]),
        ("simulate 1\nexport \"u.csv\" t, m*x' + k*x", ["m*x'", "k*x"], ["kg·m/s (momentum)", "kg·m/s² (force)"]),
        ("events sin(x) = 0\nsimulate 1", ["x", "x"], ["m (length)", "m (length)"]),
    ];
    for (command, spans, dimensions) in cases {
        let src = format!("{model}{command}\n");
        let (d, text) = errors(&src);
        let first = &d.0[0];
        let command_start = src.len() - command.len() - 1;
        assert!(
            first.span.is_some_and(|s| s.start as usize >= command_start),
            "located in the command `{command}`:\n{text}"
        );
        for (span, dimension) in spans.iter().zip(dimensions) {
            assert!(text.contains(span) && text.contains(dimension), "`{command}`: {dimension}\n{text}");
        }
    }
    // What agrees is accepted, and `print` names its unit.
    let figure = super::support::temp_path("consistent_units.svg");
    let reports = run(&format!("{model}simulate 1\nplot x + l*theta vs t to \"{figure}\"\nprint m*x'^2/2 + k*x^2/2\n"))
        .expect("consistent expressions run");
    let Some(mech::Report::Print(p)) = reports.last() else { panic!("print last") };
    assert_eq!(p.unit.as_deref(), Some("kg·m²/s²"));
}

#[test]
fn along_x_the_integrand_s_parts_are_checked_against_each_other() {
    // The brachistochrone with units: x carries none, so y' fits any dimension,
    // and the integrand (a time per length here) has no fixed dimension.
    let model = "along x\ncoord y: m\nparam g = 9.81 m/s^2, h = 10 m\nL = sqrt((1 + y'^2)/(2*g*(h - y)))\n";
    let reports = run(&format!("{model}extremize from x = 0, y = 10 to x = 10, y = 5\n")).expect("the model checks");
    assert!(reports.iter().any(|r| matches!(r, mech::Report::Extremal(_))), "an extremal");
    // Its parts must still agree: a height less a speed is a mistake.
    let (d, text) = errors(&model.replace("(h - y)", "(h - g)"));
    assert!(!d.0.is_empty() && text.contains("m (length)") && text.contains("m/s² (acceleration)"), "{text}");
}

#[test]
fn along_x_with_a_unit_gives_derivatives_and_the_value_their_dimensions() {
    // With `along x: m`, y' is m/m (a pure number) and ∫L dx of a time per
    // length is a time: the brachistochrone's value is labelled s, and is
    // the value of the same model without units.
    let model = "along x: m\ncoord y: m\nparam g = 9.81 m/s^2, h = 10 m\nL = sqrt((1 + y'^2)/(2*g*(h - y)))\n";
    let ends = "extremize from x = 0, y = 10 to x = 10, y = 5 tol 1e-10\n";
    let extremal = |src: &str| {
        run(src)
            .expect("the model checks")
            .into_iter()
            .find_map(|r| match r {
                mech::Report::Extremal(e) => Some(e),
                _ => None,
            })
            .expect("an extremal")
    };
    let with_units = extremal(&format!("{model}{ends}"));
    let units = with_units.units.as_ref().expect("units");
    assert_eq!((units.get("value"), units.get("x"), units.get("y")), (Some("s"), Some("m"), Some("m")));
    let plain =
        extremal(&format!("along x\ncoord y\nparam g = 9.81, h = 10\nL = sqrt((1 + y'^2)/(2*g*(h - y)))\n{ends}"));
    assert_eq!(with_units.value, plain.value, "units change no number");
    // y' is a pure number and x a length: y'² added to a length, or y'·x
    // added to 1, is a mistake.
    for (wrong, dimensions) in
        [("(h + y'^2)", ["m (length)", "dimensionless"]), ("(1 + y'*x)", ["m (length)", "dimensionless"])]
    {
        let bad = model.replace("(1 + y'^2)", wrong);
        let (d, text) = errors(&bad);
        assert!(!d.0.is_empty() && dimensions.iter().all(|s| text.contains(s)), "{bad}\n{text}");
    }
    // An unknown unit on the variable is located with a suggestion.
    let (_, text) = errors("along x: mm2\ncoord y: m\nL = sqrt(1 + y'^2)\n");
    assert!(text.contains("bad.mech:1:10") && text.contains("unknown unit"), "{text}");
}

#[test]
fn a_coordinate_declared_in_a_unit_is_shown_in_it() {
    // A mass on a spring hanging under gravity, its stretch in cm, and a
    // pendulum's angle in degrees: every output shows them in those units
    // (the reports hold SI), their velocities per second, and the numbers
    // are the SI ones times 100 and 180/π.
    use mech::session::output::{json, text};
    let spring = "param m = 200 g, k = 40 N/m, g = 9.81 m/s^2\ncoord x: UNIT\nT = m*x'^2/2\nV = k*x^2/2 - m*g*x\n\
                  init x = 1 cm\nequilibria\nsimulate 1\nprint x\nprint x'\nprint k*x\n";
    let in_cm = run(&spring.replace("UNIT", "cm")).expect("runs");
    let in_m = run(&spring.replace("UNIT", "m")).expect("runs");
    let shown = |r: &mech::Report| json::render(r).expect("finite");
    let (eq_cm, eq_m) = (shown(&in_cm[0]), shown(&in_m[0]));
    assert_eq!((eq_cm["units"]["x"].as_str(), eq_m["units"]["x"].as_str()), (Some("cm"), Some("m")));
    let x0 = eq_cm["equilibria"][0]["q"]["x"].as_f64().expect("x");
    assert!((x0 - 100.0 * 0.2 * 9.81 / 40.0).abs() < 1e-12, "x0 = mg/k = {x0} cm");
    assert!(text::render(&in_cm[0]).contains("x (cm)"), "{}", text::render(&in_cm[0]));
    let (sim_cm, sim_m) = (shown(&in_cm[1]), shown(&in_m[1]));
    assert_eq!(sim_cm["units"]["x'"], "cm/s");
    for q in ["x", "x'"] {
        let (a, b) = (sim_cm["state"][q].as_f64().expect("x"), sim_m["state"][q].as_f64().expect("x"));
        assert!((a - 100.0 * b).abs() < 1e-12 * a.abs(), "{q}: {a} cm against {b} m");
    }
    let text_cm = text::render(&in_cm[1]);
    assert!(text_cm.contains(" cm, x' = ") && text_cm.contains(" cm/s"), "{text_cm}");
    // `print` of the coordinate and its velocity: in cm; of an expression: in SI.
    let (printed_cm, printed_m) = (super::support::printed(&in_cm), super::support::printed(&in_m));
    assert!(
        (printed_cm[0] - 100.0 * printed_m[0]).abs() < 1e-12 && (printed_cm[1] - 100.0 * printed_m[1]).abs() < 1e-9
    );
    assert_eq!(printed_cm[2], printed_m[2], "k x is a force, in N either way");
    let units: Vec<Option<String>> = in_cm
        .iter()
        .filter_map(|r| match r {
            mech::Report::Print(p) => Some(p.unit.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(units, [Some("cm".into()), Some("cm/s".into()), Some("kg·m/s²".into())]);

    // The CSV of the run: columns labelled and converted.
    let mut session = mech::Session::new(mech::session::Mode::Script);
    let id = session.add_source("spring.mech", &spring.replace("UNIT", "cm"));
    session.run_source(id, &mut |_, _| {}).expect("runs");
    let csv = session.trajectory_csv(&[]).expect("a run");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t [s],x [cm],x' [cm/s]"));
    assert_eq!(lines.next(), Some("0,1,0"), "init x = 1 cm is 1 in the x [cm] column");

    // An angle in degrees: the pendulum's two equilibria at 0 and 180 deg.
    let pendulum = "param m = 1 kg, l = 1 m, g = 9.81 m/s^2\ncoord th: deg\n\
                    particle b mass m at l*(sin(th), -cos(th))\ngravity (0, -g)\ninit th = 30 deg\nequilibria\n";
    let eq = shown(&run(pendulum).expect("runs")[0]);
    assert_eq!(eq["units"]["th"], "deg");
    let angles: Vec<f64> = (0..2).map(|i| eq["equilibria"][i]["q"]["th"].as_f64().expect("th")).collect();
    assert!(angles[0].abs() < 1e-9 && (angles[1].abs() - 180.0).abs() < 1e-9, "{angles:?}");
}
