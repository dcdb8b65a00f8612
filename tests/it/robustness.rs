//! Malformed, mutated and random inputs never panic or hang; printed
//! expressions parse back to equal values.

use proptest::prelude::*;

use mech::session::{Mode, Session};

use super::support::{mutate, run_quietly};

const SEEDS: &[&str] = &[
    "param m = 1, l = 1, g = 9.81\ncoord theta: angle\nparticle bob mass m at l*(sin(theta), -cos(theta))\ngravity (0, -g)\ninit theta = 0.5\neom\nconserved\n",
    "coord x, y\nparam q = 1, B = 2\nL = 1/2*(x'^2 + y'^2) + q*B/2*(x*y' - y*x')\nmomenta\nprint |(x, y)|\n",
    "use \"stdlib/coords\"\ncoord r, phi: angle\nparticle p mass 1 at polar(r, phi)\nV = -1/r\nlagrangian\n",
    "param M = 1, a = 2, F = 0.1\ncoord p: angle, q: angle, s: angle\nlet I = (inertia cube mass M size a about (a/2, a/2, 0)) + inertia of particles [(M, (0, a))]\nbody b mass M at (0, 0, 0) inertia [[1, -F, 0], [-F, 2, 0], [0, 0, 2.5]] euler (p, q, s) order xyz\ntorque on b (0, F, 0)\nprint I[1][2] + det(inverse(I))\ninertia rod mass M length a rotated [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]\nprincipal transpose(I) * I\n",
    "param m = 2 kg, k = 40 N/m, l = 30 cm, w = 2 Hz\ncoord x: m, theta: deg\nT = 1/2*m*x'^2 + 1/2*m*l^2*theta'^2\nV = 1/2*k*x^2 + m*l^2*w^2*cos(theta)\ninit x = 5 cm, theta = 10 deg\nprint m*x'\n",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_models_never_panic(seed in 0..SEEDS.len(), edits in prop::collection::vec((any::<usize>(), any::<u8>(), 0u8..3), 1..6)) {
        if let Some(src) = mutate(SEEDS[seed], &edits) {
            run_quietly(&src);
        }
    }

    #[test]
    fn random_text_never_panics(src in "[ -~\n]{0,200}") {
        run_quietly(&src);
    }
}

#[test]
fn absurdly_deep_nesting_is_an_error_not_a_crash() {
    let deep = format!("coord x\nL = {}x{}\n", "(".repeat(100_000), ")".repeat(100_000));
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("deep.mech", deep);
    assert!(session.run_source(id, &mut |_, _| {}).is_err());
    let minus = format!("coord x\nL = {}x\n", "-".repeat(100_000));
    let id = session.add_source("minus.mech", minus);
    assert!(session.run_source(id, &mut |_, _| {}).is_err());
}

#[test]
fn printed_equations_parse_back_to_equal_values() {
    // Every mass-matrix entry and forcing term of these models is printed,
    // parsed as a `print` expression in the same model, and compared by value.
    for seed in SEEDS {
        let model: String = seed
            .lines()
            .filter(|l| !["eom", "conserved", "momenta", "lagrangian"].contains(l) && !l.starts_with("print"))
            .collect::<Vec<_>>()
            .join("\n");
        let sys = super::support::derive(&model);
        let mut rng = mech::symbolic::identity::Rng::new(11);
        let mut exprs: Vec<mech::symbolic::ExprId> = sys.mass_matrix.clone();
        exprs.extend(&sys.forcing);
        exprs.push(sys.energy);
        for e in exprs {
            let printed = sys.model.arena.to_text(e);
            let mut arena_sys = sys.clone();
            let mut sources = mech::syntax::source::Sources::new();
            let id = sources.add("p.mech", format!("print {printed}\n"));
            let ast = mech::syntax::parse(&sources, id).unwrap_or_else(|d| panic!("`{printed}` does not parse: {d:?}"));
            let mech::syntax::ast::Stmt::Command(cmd) = &ast.stmts[0] else { panic!("not a command") };
            let mech::syntax::ast::CommandKind::Print { expr, .. } = &cmd.kind else { panic!("not print") };
            let value = arena_sys.model.lower_expression(expr).expect("lowers");
            let back = value.as_scalar().expect("scalar");
            for _ in 0..5 {
                let s = super::support::State::random(&sys, &mut rng);
                let (a, b) = (s.eval(&sys, e), s.eval(&arena_sys, back));
                if a.is_finite() {
                    super::support::assert_close(a, b, 1e-12, &printed);
                }
            }
        }
    }
}

/// Random expression source over `x`, `y`, `x'`, numbers and functions.
fn expr_source() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("x".to_string()),
        Just("y".to_string()),
        Just("x'".to_string()),
        (1u32..20, 1u32..5).prop_map(|(n, d)| if d == 1 { n.to_string() } else { format!("{n}/{d}") }),
        (1u32..999).prop_map(|n| format!("0.{n}")),
        Just("pi".to_string()),
        (1u32..30, 1u32..14).prop_map(|(n, d)| format!("{n}*pi/{d}")),
    ];
    leaf.prop_recursive(4, 40, 3, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone(), 0usize..4)
                .prop_map(|(a, b, op)| format!("({a} {} {b})", ["+", "-", "*", "/"][op])),
            (inner.clone(), -3i32..4)
                .prop_map(|(a, k)| format!("({a})^{}", if k < 0 { format!("({k})") } else { k.to_string() })),
            (inner.clone(), 0usize..8)
                .prop_map(|(a, f)| format!("{}({a})", ["sin", "cos", "atan", "tanh", "exp", "sinh", "abs", "sign"][f])),
            (inner.clone(), inner.clone(), 0usize..2).prop_map(|(a, b, f)| format!("{}({a}, {b})", ["min", "max"][f])),
            inner.clone().prop_map(|a| format!("|{a}|")),
            inner.clone().prop_map(|a| format!("sqrt(1 + ({a})^2)")),
            inner.prop_map(|a| format!("-{a}")),
        ]
    })
}

fn lower_print(session_src: &str, expr: &str) -> Option<(mech::derive::System, mech::symbolic::ExprId)> {
    let mut sys = super::support::derive(session_src);
    let mut sources = mech::syntax::source::Sources::new();
    let id = sources.add("p.mech", format!("print {expr}\n"));
    let ast = mech::syntax::parse(&sources, id).ok()?;
    let mech::syntax::ast::Stmt::Command(cmd) = &ast.stmts[0] else { return None };
    let mech::syntax::ast::CommandKind::Print { expr: e, .. } = &cmd.kind else { return None };
    let value = sys.model.lower_expression(e).ok()?;
    let s = value.as_scalar()?;
    Some((sys, s))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn printing_parses_back_to_an_equal_expression(src in expr_source(), px in -1.5f64..1.5, py in -1.5f64..1.5, pv in -1.5f64..1.5) {
        let model = "coord x, y\nL = 1/2*(x'^2 + y'^2)";
        let (sys, e) = lower_print(model, &src).expect("generated source is valid");
        let printed = sys.model.arena.to_text(e);
        let (sys2, e2) = lower_print(model, &printed).unwrap_or_else(|| panic!("`{printed}` (from `{src}`) does not parse back"));
        let state = super::support::State {
            values: [("x", px), ("y", py), ("x'", pv), ("y'", 0.0), ("t", 0.0)].iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        };
        let (a, b) = (state.eval(&sys, e), state.eval(&sys2, e2));
        prop_assume!(a.is_finite() && a.abs() < 1e8);
        prop_assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "`{}` = {} but printed `{}` = {}", src, a, printed, b);
    }
}

#[test]
fn sign_min_max_and_absolute_values_print_and_parse_back_to_the_same_expression() {
    let model = "coord x, y\nL = 1/2*(x'^2 + y'^2)";
    for (src, expected) in [
        ("sign(x')", "sign(x')"),
        ("sign(-x)", "-sign(x)"),
        ("|x - y|", "abs(x - y)"),
        ("abs(-x)*min(x, y)", "abs(x)*min(x, y)"),
        ("max(y, x) - max(x, y)", "0"),
        ("min(x, x) + max(2*x, -y)", "x + max(2*x, -y)"),
        ("-0.3*|x'|*sign(x')", "-3*abs(x')*sign(x')/10"),
    ] {
        let (sys, e) = lower_print(model, src).expect("valid");
        let printed = sys.model.arena.to_text(e);
        assert_eq!(printed, expected, "from `{src}`");
        let (sys2, e2) = lower_print(model, &printed).expect("parses back");
        assert_eq!(sys2.model.arena.to_text(e2), printed, "`{printed}` prints the same again");
    }
}

#[test]
fn multiples_of_pi_print_as_pi_fold_in_sin_and_cos_and_parse_back() {
    let model = "coord x\nL = 1/2*x'^2";
    for (src, expected) in [
        ("2*pi*x", "2*pi*x"),
        ("pi/2", "pi/2"),
        ("-pi*x", "-pi*x"),
        ("x + 3*pi/4", "x + 3*pi/4"),
        ("sin(pi*x/3)", "sin(pi*x/3)"),
        ("2*pi/sqrt(x)", "2*pi/sqrt(x)"),
        // sin and cos of multiples of π/2 are exact.
        ("cos(pi/2)*x + sin(pi)", "0"),
        ("sin(-pi/2)*x + cos(3*pi)", "-x - 1"),
        ("sin(5*pi/2)*x", "x"),
        ("cos(pi/3)*x", "x*cos(pi/3)"),
    ] {
        let (sys, e) = lower_print(model, src).expect("valid");
        let printed = sys.model.arena.to_text(e);
        assert_eq!(printed, expected, "from `{src}`");
        let (sys2, e2) = lower_print(model, &printed).expect("parses back");
        assert_eq!(sys.model.arena.to_text(e), sys2.model.arena.to_text(e2), "`{printed}` prints the same again");
    }
    // Every multiple p*pi/q written by a user prints with pi and parses back to within an ulp.
    for p in 1..=24 {
        for q in 1..=12 {
            let src = format!("{p}*pi/{q}");
            let (sys, e) = lower_print(model, &src).expect("valid");
            let printed = sys.model.arena.to_text(e);
            assert!(printed.contains("pi"), "`{src}` printed as `{printed}`");
            let (sys2, e2) = lower_print(model, &printed).expect("parses back");
            let value = |s: &mech::derive::System, e| s.model.arena.as_number(e).map_or(f64::NAN, |n| n.to_f64());
            let (a, b) = (value(&sys, e), value(&sys2, e2));
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * a.abs(), "`{src}` = {a}, printed `{printed}` = {b}");
        }
    }
}
