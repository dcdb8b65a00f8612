//! The calculus of variations (SPEC §8): `along x`, `extremize` against
//! closed forms (the straight line, the brachistochrone's cycloid, the
//! catenary of a given length, the catenoid's two branches and its critical
//! ring spacing, a free end's natural boundary condition), the compiled
//! Jacobian against finite differences, and every kind of bad input as a
//! located message.

use mech::engine::ExtremalReport;
use mech::numeric::bvp::BvpSystem;
use mech::session::Report;
use mech::simulation::extremal::{CompiledExtremal, EndCondition};

use super::support::{run, session_after};

/// The extremal reports of a script, in order.
fn extremals(src: &str) -> Vec<ExtremalReport> {
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    reports
        .into_iter()
        .filter_map(|r| match r {
            Report::Extremal(e) => Some(e),
            _ => None,
        })
        .collect()
}

/// The one extremal of a script.
fn extremal(src: &str) -> ExtremalReport {
    extremals(src).pop().expect("an extremize command")
}

/// The error a script stops with, rendered.
fn failure(src: &str) -> String {
    match run(src) {
        Ok(_) => panic!("the script should fail:\n{src}"),
        Err(e) => e,
    }
}

/// A root of f in [a, b] by bisection to the last bit.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    assert!(f(a) * f(b) <= 0.0, "no sign change in [{a}, {b}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        if f(a) * f(m) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

fn relative(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

#[test]
fn the_shortest_path_is_the_straight_line() {
    let e = extremal("along x\ncoord y\nL = sqrt(1 + y'^2)\nextremize from x = 0, y = 0 to x = 2, y = 1 tol 1e-12\n");
    assert!(relative(e.value, 5f64.sqrt()) < 1e-13, "length {}", e.value);
    for (x, y) in e.x.iter().zip(&e.path[0]) {
        assert!((y - x / 2.0).abs() < 1e-13, "y({x}) = {y}");
    }
    // Both first integrals hold: y is cyclic and L does not depend on x.
    let names: Vec<&str> = e.integrals.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["beltrami", "p_y"]);
    assert!(relative(e.integrals[1].value, 1.0 / 5f64.sqrt()) < 1e-13);
    assert!(e.others.is_empty() && !e.stretched);
}

/// The brachistochrone from rest at (0, h) to (b, h − d): the cycloid
/// x = R(θ − sin θ), h − y = R(1 − cos θ) through the end, with θ_b from
/// (θ − sin θ)/(1 − cos θ) = b/d, takes T = θ_b √(R/g).
fn cycloid_time(g: f64, b: f64, d: f64) -> (f64, f64, f64) {
    let theta = bisect(|t| (t - t.sin()) / (1.0 - t.cos()) - b / d, 1e-6, 2.0 * std::f64::consts::PI - 1e-6);
    let r = d / (1.0 - theta.cos());
    (theta * (r / g).sqrt(), theta, r)
}

#[test]
fn the_brachistochrone_from_rest_is_the_cycloid() {
    let src = "along x\ncoord y\nparam g = 9.81, h = 10\nL = sqrt((1 + y'^2)/(2*g*(h - y)))\n\
               extremize from x = 0, y = 10 to x = 10, y = 5 tol 1e-12\n\
               extremize from x = 0, y = 10 to x = 3, y = 2 tol 1e-12\n";
    let all = extremals(src);
    for (e, (b, d)) in all.iter().zip([(10.0, 5.0), (3.0, 8.0)]) {
        let (time, theta_end, r) = cycloid_time(9.81, b, d);
        // Every sample of the path on the cycloid x = R(θ − sin θ),
        // y = 10 − R(1 − cos θ), the samples between nodes too.
        for (&x, &y) in e.x.iter().zip(&e.path[0]) {
            let theta = bisect(|t| r * (t - t.sin()) - x, 0.0, theta_end * (1.0 + 1e-9));
            let want = 10.0 - r * (1.0 - theta.cos());
            assert!((y - want).abs() < 1e-12 * d, "y({x}) = {y} against the cycloid's {want}");
        }
        // The terms of order 1/s² in the stretched equations that cancel
        // are evaluated in double-double next to the cusp (see
        // docs/variations.md), so the value is good to the tolerance.
        let error = relative(e.value, time);
        assert!(error <= 1e-12, "T = {} against {time}: relative error {error:.1e}", e.value);
        assert!(e.stretched, "the start is singular");
        // The Beltrami integral of the cycloid: 1/√(2g · 2R).
        let beltrami = &e.integrals[0];
        assert!(relative(beltrami.value, 1.0 / (4.0 * 9.81 * r).sqrt()) < 1e-10, "{beltrami:?}");
    }
}

#[test]
fn the_catenary_of_a_given_length_and_its_multiplier() {
    // y = C cosh(x/C) − λ through (±1, 1) with length 2C sinh(1/C) = 3.
    let e = extremal(
        "along x\ncoord y\nL = y*sqrt(1 + y'^2)\n\
         extremize from x = -1, y = 1 to x = 1, y = 1 subject to integral sqrt(1 + y'^2) = 3 as lam tol 1e-12\n",
    );
    let c = bisect(|c| 2.0 * c * (1.0 / c).sinh() - 3.0, 0.2, 2.0);
    let lambda = c * (1.0 / c).cosh() - 1.0;
    let (name, got) = &e.multipliers[0];
    assert_eq!(name, "lam");
    assert!(relative(*got, lambda) < 1e-12, "λ = {got} against {lambda}");
    // The shape at every sample of the path, between the nodes too.
    assert!(e.x.len() > 1000, "{} samples", e.x.len());
    for (&x, &y) in e.x.iter().zip(&e.path[0]) {
        let want = c * (x / c).cosh() - lambda;
        assert!((y - want).abs() < 1e-12, "y({x}) = {y} against {want}");
    }
    // The potential energy ∫ y ds = C (sinh(1/C) cosh(1/C) + 1/C)·C/… in closed form:
    // ∫ (C cosh(x/C) − λ) cosh(x/C) dx over [−1, 1].
    let energy = c * (1.0 + c * (1.0 / c).sinh() * (1.0 / c).cosh()) - lambda * 2.0 * c * (1.0 / c).sinh();
    assert!(relative(e.value, energy) < 1e-12, "∫y ds = {} against {energy}", e.value);
    // The hanging chain is the least value; the arch above is the other extremal.
    assert_eq!(e.others.len(), 1);
    assert!(e.others[0].value > e.value);
    assert!(relative(e.integrals[0].value, c) < 1e-10, "the Beltrami integral is C: {:?}", e.integrals[0]);
}

/// The catenoid's branches y = a cosh(x/a) through (±d, R): a cosh(d/a) = R,
/// with the area over 2π, ∫ y √(1 + y'²) dx = a d + (a²/2) sinh(2d/a).
fn catenoid_branches(d: f64, r: f64) -> [f64; 2] {
    // u = d/a: cosh(u)/u = R/d has two roots either side of u* (u tanh u = 1).
    let critical = bisect(|u| u * u.tanh() - 1.0, 0.5, 2.0);
    let f = |u: f64| u.cosh() / u - r / d;
    [bisect(f, 1e-3, critical), bisect(f, critical, 20.0)].map(|u| d / u)
}

#[test]
fn the_catenoid_has_two_branches_until_the_rings_are_too_far_apart() {
    let critical = bisect(|u| u * u.tanh() - 1.0, 0.5, 2.0);
    let spacing = critical / critical.cosh();
    assert!((spacing - 0.662_743_4).abs() < 1e-6, "half spacing over radius at the fold: {spacing}");
    let d = 0.9 * spacing;
    let src = format!(
        "along x\ncoord y\nL = y*sqrt(1 + y'^2)\nextremize from x = {}, y = 1 to x = {d}, y = 1 tol 1e-12\n",
        -d
    );
    let e = extremal(&src);
    let area = |a: f64| a * d + 0.5 * a * a * (2.0 * d / a).sinh();
    let [shallow, deep] = catenoid_branches(d, 1.0);
    assert!(relative(e.value, area(shallow)) < 1e-12, "the shallow branch: {} against {}", e.value, area(shallow));
    assert_eq!(e.others.len(), 1, "both branches are found");
    assert!(relative(e.others[0].value, area(deep)) < 1e-12, "the deep branch: {}", e.others[0].value);
    assert!(relative(e.integrals[0].value, shallow) < 1e-10, "the Beltrami integral is a");
    // Past the fold no catenoid joins the rings.
    let d = 1.05 * spacing;
    let src = format!("along x\ncoord y\nL = y*sqrt(1 + y'^2)\nextremize from x = {}, y = 1 to x = {d}, y = 1\n", -d);
    let message = failure(&src);
    assert!(message.contains("no extremal joins the ends"), "{message}");
    assert!(message.contains("rings are too far apart"), "{message}");
    assert!(message.contains("test.mech:4:1"), "located at the command: {message}");
}

#[test]
fn both_branches_are_found_up_to_the_fold_and_none_beyond_it() {
    // The critical half spacing d* = u*/cosh u* (u* tanh u* = 1), bracketed
    // to 1e-4: just inside it both catenoids are found to 1e-12 (their
    // areas differ by 1e-6 there), just outside it none.
    let critical = bisect(|u| u * u.tanh() - 1.0, 0.5, 2.0);
    let spacing = critical / critical.cosh();
    let catenoid = |d: f64| {
        format!(
            "along x\ncoord y\nL = y*sqrt(1 + y'^2)\nextremize from x = {}, y = 1 to x = {d}, y = 1 tol 1e-12\n",
            -d
        )
    };
    let d = (1.0 - 1e-4) * spacing;
    let e = extremal(&catenoid(d));
    let area = |a: f64| a * d + 0.5 * a * a * (2.0 * d / a).sinh();
    let [shallow, deep] = catenoid_branches(d, 1.0);
    assert!(relative(e.value, area(shallow)) < 1e-12, "the shallow branch: {} against {}", e.value, area(shallow));
    assert_eq!(e.others.len(), 1, "both branches are found next to the fold");
    assert!(relative(e.others[0].value, area(deep)) < 1e-12, "the deep branch: {}", e.others[0].value);
    assert!(relative(e.others[0].value, e.value) > 1e-7, "two distinct branches");
    let message = failure(&catenoid((1.0 + 1e-4) * spacing));
    assert!(message.contains("no extremal joins the ends"), "{message}");
}

#[test]
fn several_constraints_have_one_multiplier_each() {
    // L = y'²/2 with ∫y = 1 and ∫x y = 0.3 from (0, 0) to (1, 0): y'' = λ + μ x,
    // a cubic; the two conditions are linear in (λ, μ): λ = −84, μ = 144.
    let e = extremal(
        "along x\ncoord y\nL = 1/2*y'^2\nextremize from x = 0, y = 0 to x = 1, y = 0 \
         subject to integral y = 1 as lam, integral x*y = 0.3 as mu tol 1e-12\n",
    );
    let names: Vec<&str> = e.multipliers.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["lam", "mu"]);
    assert!(
        relative(e.multipliers[0].1, -84.0) < 1e-12 && relative(e.multipliers[1].1, 144.0) < 1e-12,
        "{:?}",
        e.multipliers
    );
    // ∫ y'²/2 for y = −42x² + 24x³ + 18x: ½ ∫ (72x² − 84x + 18)² dx.
    let exact = 0.5 * (5184.0 / 5.0 - 12096.0 / 4.0 + 9648.0 / 3.0 - 3024.0 / 2.0 + 324.0);
    assert!(relative(e.value, exact) < 1e-12, "{} against {exact}", e.value);
}

#[test]
fn geodesics_on_the_sphere_are_great_circles() {
    // The energy ½(θ'² + sin²θ φ'²) over s ∈ [0, 1] is d²/2 along the
    // great circle, d the central angle between the ends.
    let e = extremal(
        "along s\ncoord th, ph\nL = 1/2*(th'^2 + sin(th)^2*ph'^2)\n\
         extremize from s = 0, th = 1, ph = 0 to s = 1, th = 1.2, ph = 1.5 tol 1e-12\n",
    );
    let d = (1f64.cos() * 1.2f64.cos() + 1f64.sin() * 1.2f64.sin() * 1.5f64.cos()).acos();
    assert!(relative(e.value, d * d / 2.0) < 1e-12, "{} against {}", e.value, d * d / 2.0);
    // Clairaut: ∂L/∂φ' = sin²θ φ' is constant; and the speed, 2 × energy = d².
    let names: Vec<&str> = e.integrals.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["beltrami", "p_ph"]);
    assert!(relative(-2.0 * e.integrals[0].value, d * d) < 1e-10, "{:?}", e.integrals[0]);
}

#[test]
fn a_free_end_takes_the_natural_boundary_condition() {
    // L = y'²/2 + y: y'' = 1, y(0) = 0, y'(1) = 0 ⇒ y = x²/2 − x, ∫L dx = −1/6.
    let e = extremal("along x\ncoord y\nL = 1/2*y'^2 + y\nextremize from x = 0, y = 0 to x = 1, y free tol 1e-12\n");
    assert!(relative(e.value, -1.0 / 6.0) < 1e-12, "{}", e.value);
    for &i in &e.mesh {
        let x = e.x[i];
        assert!((e.path[0][i] - (x * x / 2.0 - x)).abs() < 1e-12);
    }
    // The brachistochrone to a vertical line x = b: it meets it horizontally,
    // at the bottom of the cycloid (θ = π, R = b/π), in T = π √(R/g).
    let e = extremal(
        "along x\ncoord y\nparam g = 9.81, h = 10\nL = sqrt((1 + y'^2)/(2*g*(h - y)))\n\
         extremize from x = 0, y = 10 to x = 4, y free tol 1e-12\n",
    );
    let r = 4.0 / std::f64::consts::PI;
    let time = std::f64::consts::PI * (r / 9.81).sqrt();
    assert!(relative(e.value, time) <= 1e-12, "T = {} against {time}", e.value);
    let last = *e.path[0].last().expect("a path");
    assert!((last - (10.0 - 2.0 * r)).abs() < 1e-9, "it ends at the bottom, y = {last}");
}

#[test]
fn the_extremal_is_the_last_trajectory() {
    let dir = std::env::temp_dir().join(format!("mech-variations-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let csv = dir.join("path.csv");
    let png = dir.join("path.png");
    let src = format!(
        "along x\ncoord y\nL = y*sqrt(1 + y'^2)\nextremize from x = -0.5, y = 1 to x = 0.5, y = 1\n\
         plot y vs x to \"{}\"\nexport \"{}\"\nprint y at end\n",
        png.display(),
        csv.display()
    );
    let (_, reports) = session_after(&src);
    let text = std::fs::read_to_string(&csv).expect("the export");
    assert!(text.starts_with("x,y,y'"), "{}", &text[..40.min(text.len())]);
    assert!(png.exists());
    let Some(Report::Print(p)) = reports.last() else { panic!("print reports last") };
    assert!((p.value.as_ref().expect("a value")[0] - 1.0).abs() < 1e-12);
}

#[test]
fn print_evaluates_along_the_extremal_at_a_value_of_x() {
    // The direct ray of the mirage (n² = 1 + y, see the Fermat test):
    // y = c² − 1 + (x − x₀)²/(4c²), y' = (x − x₀)/(2c²), x₀ = 1 − c²/2.
    let src = "along x\ncoord y\nL = sqrt(1 + y)*sqrt(1 + y'^2)\n\
               extremize from x = 0, y = 0 to x = 2, y = 0.5 tol 1e-12\nprint y at x = 1.3\nprint y' at x = 0.4\n";
    let values = super::support::printed(&run(src).unwrap_or_else(|e| panic!("{e}")));
    let c2 = (10.0 + 4.0 * 2f64.sqrt()) / 17.0;
    let x0 = 1.0 - c2 / 2.0;
    assert!((values[0] - (c2 - 1.0 + (1.3 - x0).powi(2) / (4.0 * c2))).abs() < 1e-10, "{values:?}");
    assert!((values[1] - (0.4 - x0) / (2.0 * c2)).abs() < 1e-9, "{values:?}");
    // Along x, `at t = …` names the wrong variable: a located error.
    let e = failure(
        "along x\ncoord y\nL = sqrt(1 + y'^2)\nextremize from x = 0, y = 0 to x = 1, y = 1\nprint y at t = 1\n",
    );
    assert!(e.contains(":5:12") && e.contains("write `at x = …`"), "{e}");
}

#[test]
fn along_x_renames_the_independent_variable() {
    let reports = run("along x\ncoord y\nL = sqrt(1 + y'^2)/y\neom\nconserved\ninit y = 1, y' = 1\nsimulate 0.5\n")
        .unwrap_or_else(|e| panic!("{e}"));
    let texts: Vec<String> = reports.iter().map(mech::session::output::text::render).collect();
    assert!(texts[0].contains("Euler–Lagrange equation") && texts[0].contains("d/dx ("), "{}", texts[0]);
    assert!(texts[1].contains("Beltrami integral") && !texts[1].contains("energy"), "{}", texts[1]);
    assert!(texts[2].contains("integrated x = 0 → 0.5"), "{}", texts[2]);
    let json = mech::session::output::json::render(&reports[2]).expect("json");
    assert!(json.get("x").is_some() && json.get("t").is_none(), "{json}");
    assert!(json.get("beltrami").is_some(), "{json}");
    // `t` means nothing along x.
    let message = failure("along x\ncoord y\nL = y'^2 + t\n");
    assert!(message.contains("`t` is not defined in a model along `x`") && message.contains("3:12"), "{message}");
    let message = failure("along x\ncoord x\nL = x'^2\n");
    assert!(message.contains("defined twice") || message.contains("twice"), "{message}");
}

#[test]
fn the_compiled_jacobian_matches_finite_differences() {
    let src = "along x\ncoord y\nparam g = 9.81, h = 10\nL = sqrt((1 + y'^2)/(2*g*(h - y)))*(1 + x/7)\n";
    let engine = mech::Engine::from_source("b.mech", src).expect("loads");
    let system = engine.system().expect("derived");
    let value = system.model.lagrangian;
    let compiled = CompiledExtremal::compile(system, &[], &[], value, vec![9.81, 10.0]).expect("compiles");
    let mut p = compiled.problem([0.0, 10.0], vec![EndCondition::Fixed(9.9)], vec![EndCondition::Free], vec![]);
    let z = [8.0, -0.7, 0.3];
    let d = 3;
    let (mut f, mut j) = (vec![0.0; d], vec![0.0; d * d]);
    p.rhs(1.3, &z, &mut f, &mut j).expect("defined");
    for col in 0..d {
        let e = 1e-6;
        let (mut zp, mut zm) = (z, z);
        zp[col] += e;
        zm[col] -= e;
        let (mut fp, mut fm, mut scratch) = (vec![0.0; d], vec![0.0; d], vec![0.0; d * d]);
        p.rhs(1.3, &zp, &mut fp, &mut scratch).expect("defined");
        p.rhs(1.3, &zm, &mut fm, &mut scratch).expect("defined");
        for row in 0..d {
            let fd = (fp[row] - fm[row]) / (2.0 * e);
            assert!(
                (j[row * d + col] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                "J[{row}][{col}] {} vs {fd}",
                j[row * d + col]
            );
        }
    }
    // The natural condition's row: ∂L/∂y' and its derivatives.
    let (mut r, mut jac) = (vec![0.0; 1], vec![0.0; d]);
    p.end_conditions(&z, &mut r, &mut jac).expect("defined");
    for col in 0..2 {
        let e = 1e-6;
        let (mut zp, mut zm) = (z, z);
        zp[col] += e;
        zm[col] -= e;
        let (mut rp, mut rm, mut scratch) = (vec![0.0; 1], vec![0.0; 1], vec![0.0; d]);
        p.end_conditions(&zp, &mut rp, &mut scratch).expect("defined");
        p.end_conditions(&zm, &mut rm, &mut scratch).expect("defined");
        let fd = (rp[0] - rm[0]) / (2.0 * e);
        assert!((jac[col] - fd).abs() < 1e-7 * (1.0 + fd.abs()), "∂p/∂z[{col}] {} vs {fd}", jac[col]);
    }
}

#[test]
fn bad_functionals_and_ends_are_located_errors() {
    // The length along s: reparametrization invariant, M singular.
    let message = failure("along s\ncoord x, y\nL = sqrt(x'^2 + y'^2)\n");
    assert!(message.contains("does not depend on how the path is parametrized"), "{message}");
    assert!(message.contains("1/2*(x'^2 + y'^2)") && message.contains("test.mech:3:1"), "{message}");
    let base = "along x\ncoord y\nL = y*sqrt(1 + y'^2)\n";
    // A length shorter than the chord.
    let line = "extremize from x = -1, y = 1 to x = 1, y = 1 subject to integral sqrt(1 + y'^2) = 1.5 as lam";
    let message = failure(&format!("{base}{line}\n"));
    let column = line.find("integral").expect("a constraint") + 1;
    assert!(message.contains("cannot be met") && message.contains(&format!("4:{column}")), "{message}");
    // The ends in the wrong variable, a coordinate missing, a name twice.
    let message = failure(&format!("{base}extremize from t = 0, y = 1 to x = 1, y = 1\n"));
    assert!(message.contains("independent variable is `x`") && message.contains("4:16"), "{message}");
    let message = failure(&format!("{base}extremize from x = 0, y = 1 to x = 1, z = 1\n"));
    assert!(message.contains("`z` is not a coordinate"), "{message}");
    let message = failure(&format!("{base}extremize from x = 1, y = 1 to x = 0, y = 1\n"));
    assert!(message.contains("larger `x`"), "{message}");
    let message = failure(&format!("{base}extremize from x = 0, y free to x = 1, y free\n"));
    assert!(message.contains("free at both ends"), "{message}");
    // An integrand that is not finite anywhere on the way.
    let message =
        failure("along x\ncoord y\nL = sqrt(y - 2)*sqrt(1 + y'^2)\nextremize from x = 0, y = 0 to x = 1, y = 1\n");
    assert!(message.contains("not finite on the path"), "{message}");
    let message = failure(&format!("{base}extremize from x = 0, y = 1 to x = 1, y = 1 mesh 1.5\n"));
    assert!(message.contains("whole number of intervals"), "{message}");
}

#[test]
fn mech_extremize_prints_json() {
    let dir = std::env::temp_dir().join(format!("mech-extremize-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let file = dir.join("catenary.mech");
    std::fs::write(
        &file,
        "along x\ncoord y\nL = y*sqrt(1 + y'^2)\n\
         extremize from x = -1, y = 1 to x = 1, y = 1 subject to integral sqrt(1 + y'^2) = 3 as lam\n",
    )
    .expect("written");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech"))
        .args(["extremize", file.to_str().expect("a path"), "--json"])
        .output()
        .expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    for key in ["value", "multipliers", "integrals", "nodes", "residual", "path"] {
        assert!(v.get(key).is_some(), "no `{key}` in {v}");
    }
    assert!(v["multipliers"]["lam"].as_f64().is_some());
    let (x, y) = (v["path"]["x"].as_array().expect("x"), v["path"]["y"].as_array().expect("y"));
    assert_eq!(x.len(), y.len());
    // A file without `extremize` is exit status 1.
    let model = dir.join("model.mech");
    std::fs::write(&model, "along x\ncoord y\nL = y'^2\n").expect("written");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech"))
        .args(["extremize", model.to_str().expect("a path")])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no `extremize` command"));
}

/// ∫ f over [a, b] by 16-point Gauss–Legendre on `panels` equal panels.
fn gauss(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    // Nodes and weights on [-1, 1] by Newton on the Legendre polynomial.
    let n = 16;
    let mut rule = Vec::new();
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        rule.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    let h = (b - a) / panels as f64;
    (0..panels)
        .map(|k| {
            let mid = a + (k as f64 + 0.5) * h;
            rule.iter().map(|&(x, w)| w * f(mid + 0.5 * h * x)).sum::<f64>() * 0.5 * h
        })
        .sum()
}

#[test]
fn geodesics_on_the_cone_the_torus_and_the_hyperbolic_plane() {
    // A cone of half-angle a unrolls into a plane wedge: in the slant
    // distance r, ½(r'² + r² sin²a φ'²) is the plane's ½|r'|² at the
    // polar angle φ sin a, so d² = r₁² + r₂² − 2 r₁ r₂ cos(Δφ sin a).
    let cone = extremal(
        "along s\ncoord r, ph\nparam a = 0.5\nL = 1/2*(r'^2 + (r*sin(a))^2*ph'^2)\n\
         extremize from s = 0, r = 1, ph = 0 to s = 1, r = 2, ph = 2 tol 1e-12\n",
    );
    let d2 = 1.0 + 4.0 - 4.0 * (2.0 * 0.5f64.sin()).cos();
    assert!(relative(cone.value, d2 / 2.0) < 1e-12, "cone: {} against {}", cone.value, d2 / 2.0);

    // The Poincaré half-plane, ds² = (dx² + dy²)/y²: the geodesics are
    // semicircles on the x-axis, cosh d = 1 + |Δr|²/(2 y₁ y₂).
    let half = extremal(
        "along s\ncoord x, y\nL = 1/2*(x'^2 + y'^2)/y^2\n\
         extremize from s = 0, x = 0, y = 1 to s = 1, x = 2, y = 1.5 tol 1e-12\n",
    );
    let d = (1.0 + (4.0 + 0.25) / (2.0 * 1.5f64)).acosh();
    assert!(relative(half.value, d * d / 2.0) < 1e-12, "half-plane: {} against {}", half.value, d * d / 2.0);
    // x is cyclic: ∂L/∂x' = x'/y² is constant; on the semicircle of centre
    // c and radius ρ, traced at the constant speed d, it is d/ρ.
    let c = (2.0f64.powi(2) + 1.5f64.powi(2) - 1.0) / 4.0;
    let rho = (c * c + 1.0f64).sqrt();
    let p_x = half.integrals.iter().find(|i| i.name == "p_x").expect("x is cyclic");
    assert!(relative(p_x.value, d / rho) < 1e-10, "{p_x:?} against {}", d / rho);

    // On a torus (tube radius a about a circle of radius R) the outer
    // equator and the meridians are geodesics, and Clairaut's
    // (R + a cos θ)² φ' is constant along every geodesic.
    let torus = "along s\ncoord th, ph\nparam R = 2, a = 1\nL = 1/2*(a^2*th'^2 + (R + a*cos(th))^2*ph'^2)\n";
    let equator =
        extremal(&format!("{torus}extremize from s = 0, th = 0, ph = 0 to s = 1, th = 0, ph = 1.3 tol 1e-12\n"));
    assert!(relative(equator.value, (3.0f64 * 1.3).powi(2) / 2.0) < 1e-12, "equator: {}", equator.value);
    let meridian =
        extremal(&format!("{torus}extremize from s = 0, th = 0.2, ph = 0.5 to s = 1, th = 2.5, ph = 0.5 tol 1e-12\n"));
    assert!(relative(meridian.value, 2.3f64.powi(2) / 2.0) < 1e-12, "meridian: {}", meridian.value);
    let oblique =
        extremal(&format!("{torus}extremize from s = 0, th = 0.3, ph = 0 to s = 1, th = 1, ph = 1.2 tol 1e-12\n"));
    let clairaut = oblique.integrals.iter().find(|i| i.name == "p_ph").expect("ph is cyclic");
    assert!(clairaut.deviation < 1e-10 * clairaut.value.abs(), "{clairaut:?}");
}

#[test]
fn fermat_rays_bend_toward_the_denser_medium() {
    // A mirage: n² = 1 + y (denser upward). n/√(1 + y'²) = c is the
    // Beltrami integral, so the rays are parabolas y = c² − 1 + (x − x₀)²/(4c²),
    // and the optical length ∫n ds = ∫(1 + y)/c dx. Through (0, 0) and
    // (2, 1/2): x₀ = 1 − c²/2 and 17c⁴/4 − 5c² + 1 = 0, two rays.
    let rays = extremals(
        "along x\ncoord y\nL = sqrt(1 + y)*sqrt(1 + y'^2)\n\
         extremize from x = 0, y = 0 to x = 2, y = 0.5 tol 1e-12\n",
    );
    let e = &rays[0];
    let mut lengths: Vec<(f64, f64)> = [1.0, -1.0]
        .iter()
        .map(|sign| {
            let c2: f64 = (10.0 + sign * 4.0 * 2f64.sqrt()) / 17.0;
            let (c, x0) = (c2.sqrt(), 1.0 - c2 / 2.0);
            ((2.0 * c2 + ((2.0 - x0).powi(3) + x0.powi(3)) / (12.0 * c2)) / c, c)
        })
        .collect();
    lengths.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(relative(e.value, lengths[0].0) < 1e-12, "{} against {:?}", e.value, lengths);
    assert!(relative(e.integrals[0].value, lengths[0].1) < 1e-12, "{:?}", e.integrals[0]);
    assert_eq!(e.others.len(), 1, "the second ray: {:?}", e.others);
    assert!(relative(e.others[0].value, lengths[1].0) < 1e-12, "{:?} against {:?}", e.others, lengths);

    // Snell's law: across a layer where n rises from 1 to 1.5 (a smooth
    // step of width 0.05), the path x(y) has x cyclic, so
    // p = n x'/√(1 + x'²) = n sin θ is the same on both sides. p is fixed
    // by the ends: ∫ p/√(n² − p²) dy = Δx; the optical length is
    // ∫ n²/√(n² − p²) dy.
    let ray = extremal(
        "along y\ncoord x\nparam n1 = 1, n2 = 1.5, eps = 0.05\n\
         L = (n1 + (n2 - n1)/(1 + exp(-y/eps)))*sqrt(1 + x'^2)\n\
         extremize from y = -1, x = 0 to y = 1, x = 1.5 tol 1e-12\n",
    );
    let n = |y: f64| 1.0 + 0.5 / (1.0 + (-y / 0.05).exp());
    let offset = |p: f64| gauss(|y| p / (n(y).powi(2) - p * p).sqrt(), -1.0, 1.0, 400);
    let p = bisect(|p| offset(p) - 1.5, 0.0, 0.999);
    let length = gauss(|y| n(y).powi(2) / (n(y).powi(2) - p * p).sqrt(), -1.0, 1.0, 400);
    let p_x = ray.integrals.iter().find(|i| i.name == "p_x").expect("x is cyclic");
    assert!(relative(p_x.value, p) < 1e-10, "{p_x:?} against {p}");
    assert!(relative(ray.value, length) < 1e-12, "{} against {length}", ray.value);
    // n sin θ at the two ends, from the path's slopes.
    let last = ray.x.len() - 1;
    let slope = |i: usize, j: usize| (ray.path[0][j] - ray.path[0][i]) / (ray.x[j] - ray.x[i]);
    let sin = |s: f64| s / (1.0 + s * s).sqrt();
    let (first, end) = (sin(slope(0, 1)), sin(slope(last - 1, last)));
    assert!((1.0 * first - p).abs() < 1e-3 && (1.5 * end - p).abs() < 1e-3, "n sin θ: {first}, {end} against {p}");
}

#[test]
fn the_euler_equation_and_beltrami_integral_print_in_the_course_s_form() {
    // The brachistochrone: y'' = (1 + y'²)/(2(h − y)), and the Beltrami
    // integral 1/√(2g(h − y)(1 + y'²)), not sums of square roots.
    let src = "along x\ncoord y\nparam g = 9.81, h = 10\nL = sqrt((1 + y'^2)/(2*g*(h - y)))\neom\nconserved\n";
    let text: String =
        run(src).unwrap_or_else(|e| panic!("{e}")).iter().map(mech::session::output::text::render).collect();
    assert!(text.contains("y'' = 1/(2*(h - y)) + y'^2/(2*(h - y))"), "{text}");
    assert!(text.contains("= 1/(2*g*sqrt((y'^2 + 1)/(2*g*(h - y)))*(h - y))"), "{text}");
}
