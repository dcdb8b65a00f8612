//! Events (`simulate … until`, `events`) and `period`, against closed forms
//! and an independent reference integrator; and their errors.

use mech::StopReason;
use mech::session::Report;
use mech::session::report::{PeriodKind, PeriodReport, SimReport};

use super::support::{assert_close, errors, pendulum_period, run};

/// The simulation and period reports of a script, which must succeed.
fn reports(src: &str) -> (Vec<SimReport>, Vec<PeriodReport>) {
    let reports = run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    let mut sims = Vec::new();
    let mut periods = Vec::new();
    for r in reports {
        match r {
            Report::Simulation(s) => sims.push(s),
            Report::Period(p) => periods.push(p),
            _ => {}
        }
    }
    (sims, periods)
}

/// The value of a named state component of a report.
fn state(s: &SimReport, name: &str) -> f64 {
    s.state.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no `{name}` in the state")).1
}

/// A ball thrown straight up at v0 under gravity and quadratic drag
/// (terminal speed vt = sqrt(g/k)): up, y'' = −g − k y'²; down, y'' = −g + k y'².
const THROWN_UP: &str = "param g = 9.81, k = 0.05\ncoord y\nL = 1/2*y'^2 - g*y\n\
                         force on y (-k*y'*sqrt(y'^2))\ninit y = 0, y' = 20\n";

#[test]
fn the_apex_and_the_landing_of_a_ball_with_quadratic_drag_match_the_closed_forms() {
    let (g, k, v0) = (9.81_f64, 0.05_f64, 20.0_f64);
    let vt = (g / k).sqrt();
    let t_apex = vt / g * (v0 / vt).atan();
    let height = vt * vt / (2.0 * g) * (1.0 + (v0 / vt).powi(2)).ln();
    let t_land = t_apex + vt / g * (g * height / (vt * vt)).exp().acosh();
    let src = format!(
        "{THROWN_UP}simulate 10 until y' = 0 rtol 1e-13 atol 1e-13\n\
         simulate 10 until y = 0 falling rtol 1e-13 atol 1e-13"
    );
    let (sims, _) = reports(&src);
    let apex = &sims[0];
    assert!(matches!(apex.stop, StopReason::Event { event: 0, .. }), "{:?}", apex.stop);
    assert!(!apex.stopped_early(), "an event is a normal end");
    assert_close(apex.t, t_apex, 1e-12, "the time of the apex");
    assert_close(state(apex, "y"), height, 1e-11, "the height of the apex");
    assert_close(state(apex, "y'"), 0.0, 1e-11, "the speed at the apex");
    let landing = &sims[1];
    assert_close(landing.t, t_land, 1e-11, "the time of landing");
    assert_close(state(landing, "y"), 0.0, 1e-11, "the height at landing");
    // The landing speed follows from v² = vt² (1 − exp(−2 k h)).
    let v_land = vt * (1.0 - (-2.0 * k * height).exp()).sqrt();
    assert_close(state(landing, "y'"), -v_land, 1e-10, "the speed at landing");
    assert_eq!(landing.crossings.len(), 1, "the start at y = 0 is not a crossing");
}

/// The 2-D projectile with quadratic drag, integrated independently of
/// mech: classical RK4 with a tiny fixed step, and the landing located by
/// bisection on RK4 steps from the last state above the ground.
fn reference_range(g: f64, k: f64, v: [f64; 2]) -> (f64, f64) {
    let f = |s: [f64; 4]| {
        let speed = (s[2] * s[2] + s[3] * s[3]).sqrt();
        [s[2], s[3], -k * s[2] * speed, -g - k * s[3] * speed]
    };
    let step = |s: [f64; 4], h: f64| {
        let add = |a: [f64; 4], b: [f64; 4], c: f64| std::array::from_fn::<f64, 4, _>(|i| a[i] + c * b[i]);
        let k1 = f(s);
        let k2 = f(add(s, k1, h / 2.0));
        let k3 = f(add(s, k2, h / 2.0));
        let k4 = f(add(s, k3, h));
        std::array::from_fn::<f64, 4, _>(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let h = 2e-4;
    let (mut t, mut s) = (0.0, [0.0, 0.0, v[0], v[1]]);
    loop {
        let next = step(s, h);
        if next[1] < 0.0 && t > 0.0 {
            break;
        }
        (t, s) = (t + h, next);
    }
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if step(s, mid)[1] >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (t + lo, step(s, lo)[0])
}

#[test]
fn the_range_of_a_projectile_with_quadratic_drag_matches_a_tight_reference() {
    let (g, k) = (9.81, 0.02);
    let src = format!(
        "param g = {g}, k = {k}\ncoord x, y\nL = 1/2*(x'^2 + y'^2) - g*y\n\
         force on x (-k*x'*sqrt(x'^2 + y'^2))\nforce on y (-k*y'*sqrt(x'^2 + y'^2))\n\
         init x = 0, y = 0, x' = 30, y' = 40\nsimulate 100 until y = 0 rtol 1e-13 atol 1e-13"
    );
    let (sims, _) = reports(&src);
    let (t_ref, range_ref) = reference_range(g, k, [30.0, 40.0]);
    assert_close(sims[0].t, t_ref, 1e-10, "the time of flight");
    assert_close(state(&sims[0], "x"), range_ref, 1e-10, "the range");
    // The run ends at the event: its last sample is the landing state.
    assert_eq!(sims[0].crossings.len(), 1);
    assert_close(sims[0].crossings[0].t, sims[0].t, 0.0, "the terminal crossing is the end");
}

/// x'' = −x from x = 1 at rest: x = cos t.
const COSINE: &str = "coord x\nL = 1/2*x'^2 - 1/2*x^2\ninit x = 1\n";

#[test]
fn two_crossings_inside_one_step_are_both_found() {
    // x = cos t rises above 0.9999 only for |t − 2πk| < acos(0.9999) ≈ 0.0141:
    // far shorter than one step of the run.
    let c = 0.9999_f64;
    let src = format!("{COSINE}events x = {c}\nsimulate 20 rtol 1e-12 atol 1e-12");
    let (sims, _) = reports(&src);
    let s = &sims[0];
    let half_width = c.acos();
    // From x = 1 it first falls through c, then rises and falls again near each top.
    let expected: Vec<(f64, bool)> = std::iter::once((half_width, false))
        .chain((1..=3).flat_map(|k| {
            let peak = 2.0 * std::f64::consts::PI * k as f64;
            [(peak - half_width, true), (peak + half_width, false)]
        }))
        .collect();
    assert_eq!(s.crossings.len(), expected.len(), "{:?}", s.crossings);
    for (crossing, (t, rising)) in s.crossings.iter().zip(&expected) {
        assert_eq!(crossing.rising, *rising);
        // Near the top x' ≈ 0.014, so the crossing time is 70× less certain than x.
        assert_close(crossing.t, *t, 1e-8, "the time of a crossing near the top");
        assert_close(crossing.state[0], c, 1e-12, "x at the crossing");
    }
    // Both crossings of each pair lie within one step of the run (no sample between them).
    let run_times: Vec<f64> = {
        let (session, _) = super::support::session_after(&format!("{COSINE}simulate 20 rtol 1e-12 atol 1e-12"));
        super::support::last_run(&session).outcome.trajectory.t.clone()
    };
    let pairs_in_one_step =
        expected[1..].chunks(2).filter(|pair| !run_times.iter().any(|&t| t > pair[0].0 && t < pair[1].0)).count();
    assert_eq!(pairs_in_one_step, 3, "each pair lies inside one step");
}

#[test]
fn events_do_not_change_the_run_and_count_only_their_direction() {
    let plain = reports(&format!("{COSINE}simulate 10 rtol 1e-10 atol 1e-10")).0.remove(0);
    let src = format!("{COSINE}events x = 0 falling, x' = 0 rising\nsimulate 10 rtol 1e-10 atol 1e-10\nsimulate 10");
    let (sims, _) = reports(&src);
    let watched = &sims[0];
    assert_eq!(watched.steps, plain.steps, "the same steps");
    assert_eq!(watched.state, plain.state, "the same final state");
    // x = cos t falls through 0 at π/2, 5π/2; x' = −sin t rises through 0 at π, 3π.
    let times =
        |event: usize| -> Vec<f64> { watched.crossings.iter().filter(|c| c.event == event).map(|c| c.t).collect() };
    let pi = std::f64::consts::PI;
    for (t, want) in times(0).iter().zip([pi / 2.0, 5.0 * pi / 2.0]) {
        assert_close(*t, want, 1e-9, "x falling through 0");
    }
    for (t, want) in times(1).iter().zip([pi, 3.0 * pi]) {
        assert_close(*t, want, 1e-9, "x' rising through 0");
    }
    assert_eq!((times(0).len(), times(1).len()), (2, 2));
    assert!(watched.crossings.iter().all(|c| if c.event == 0 { !c.rising } else { c.rising }));
    // `events` is for the next run only.
    assert!(sims[1].events.is_empty() && sims[1].crossings.is_empty());
}

#[test]
fn every_integrator_stops_at_the_event() {
    for method in ["rk4", "rk45", "dop853", "verlet", "gauss4"] {
        let src = format!("{COSINE}simulate 10 dt 0.001 method {method} until x = 0");
        let (sims, _) = reports(&src);
        // Fixed-step methods are accurate to about dt⁴; the event is located on their interpolant.
        let tol = if method == "dop853" || method == "rk45" { 1e-8 } else { 1e-9 * 1e3 };
        assert_close(sims[0].t, std::f64::consts::FRAC_PI_2, tol, method);
        assert!(matches!(sims[0].stop, StopReason::Event { .. }), "{method}: {:?}", sims[0].stop);
    }
}

#[test]
fn events_can_use_accelerations_momenta_and_phase_space_runs() {
    // A particle in a plane with the angular momentum p_phi: the radius has
    // its minimum where r' rises through 0, and r'' there is positive.
    let src = "param mu = 1\ncoord r in 0..inf, phi: angle\nL = 1/2*(r'^2 + r^2*phi'^2) + mu/r\n\
               init r = 1, phi' = 1.2\n\
               simulate 20 until r'' = 0 rtol 1e-12 atol 1e-12\n\
               simulate 20 until p_phi*phi' = 1.44*0.5 rtol 1e-12 atol 1e-12\n\
               simulate 20 canonical until r = 1.5 rtol 1e-12 atol 1e-12";
    let (sims, _) = reports(src);
    // r'' = p²/r³ − 1/r² = 0 at r = p² = 1.44 (p = 1.2).
    assert_close(state(&sims[0], "r"), 1.44, 1e-10, "r where r'' = 0");
    // p φ' = p²/r² = 0.72 at r = sqrt(2).
    assert_close(state(&sims[1], "r"), 2f64.sqrt(), 1e-10, "r where p φ' = 0.72");
    assert_close(state(&sims[2], "r"), 1.5, 1e-11, "r of a canonical run at its event");
    assert_close(state(&sims[2], "p_phi"), 1.2, 1e-12, "the momentum is conserved");
}

#[test]
fn the_period_of_a_pendulum_matches_the_elliptic_integral() {
    let (g, l) = (9.81_f64, 1.3_f64);
    for theta0 in [0.1, 1.0, 2.0, 3.0] {
        let src = format!(
            "param g = {g}, l = {l}\ncoord theta: angle\nL = 1/2*l^2*theta'^2 + g*l*cos(theta)\n\
             init theta = {theta0}\nsimulate 40 rtol 1e-13 atol 1e-13\nperiod theta"
        );
        let (_, periods) = reports(&src);
        let p = &periods[0];
        let exact = pendulum_period((g / l).sqrt(), theta0);
        assert_eq!(p.kind, PeriodKind::Oscillation);
        assert_close(p.period, exact, 1e-10 * exact, &format!("the period at amplitude {theta0}"));
        assert!(p.cycles >= 3 && p.spread < 1e-9, "{p:?}");
    }
}

#[test]
fn the_period_of_a_rotating_pendulum_is_the_time_of_a_full_turn() {
    // Over the top: θ' never changes sign. With E = ½θ'² − ω0² cos θ, the
    // time of a turn is ∮ dθ / sqrt(2(E + ω0² cos θ)) (Gauss–Legendre here).
    let src = "coord theta: angle\nL = 1/2*theta'^2 + cos(theta)\ninit theta = 0, theta' = 2.5\n\
               simulate 30 rtol 1e-13 atol 1e-13\nperiod";
    let (_, periods) = reports(src);
    let p = &periods[0];
    assert_eq!(p.kind, PeriodKind::Rotation);
    let energy = 0.5 * 2.5_f64.powi(2) - 1.0;
    let n = 2000;
    let (mut turn, h) = (0.0, 2.0 * std::f64::consts::PI / n as f64);
    let nodes = [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];
    for i in 0..n {
        for (x, w) in nodes {
            let theta = h * (i as f64 + 0.5 + 0.5 * x);
            turn += 0.5 * h * w / (2.0 * (energy + theta.cos())).sqrt();
        }
    }
    assert_close(p.period, turn, 1e-10, "the time of one turn");
}

#[test]
fn bad_events_and_periods_are_located() {
    let (d, _) = errors(&format!("{COSINE}events q = 0"));
    assert!(d.0[0].message.contains("`q`"), "{}", d.0[0].message);
    let (d, _) = errors(&format!("{COSINE}simulate 5 until (x, 1) = 0"));
    assert!(d.0[0].message.contains("event"), "{}", d.0[0].message);
    let (d, _) = errors(&format!("{COSINE}events x = x'"));
    assert_eq!(d.0[0].message, "the level of an event must be a constant, not an expression of t or of the motion");
    let (d, _) = errors(&format!("{COSINE}period"));
    assert!(d.0[0].message.contains("no trajectory"), "{}", d.0[0].message);
    let (d, _) = errors(&format!("{COSINE}simulate 1\nperiod x"));
    assert_eq!(d.0[0].code.map(|c| c.0), Some("not-periodic"), "{}", d.0[0].message);
    let (d, _) = errors(&format!("{COSINE}simulate 10\nperiod y"));
    assert_eq!(d.0[0].code.map(|c| c.0), Some("unknown-coordinate"), "{}", d.0[0].message);
    let span = d.0[0].span.expect("located");
    assert_eq!(span.range().len(), 1, "the coordinate's name is underlined");
}

#[test]
fn undefined_event_values_and_a_start_on_the_level_are_not_crossings() {
    // log(x) is undefined once x = cos t < 0: no crossing is looked for there,
    // and the run goes on; its crossings of 0 (x = 1) are only where it is defined.
    let src = format!("{COSINE}events log(x) = -1\nsimulate 7 rtol 1e-12 atol 1e-12");
    let (sims, _) = reports(&src);
    let times: Vec<f64> = sims[0].crossings.iter().map(|c| c.t).collect();
    // x = 1/e at acos(1/e) and 2π − acos(1/e).
    let w = (-1.0_f64).exp().acos();
    assert_eq!(times.len(), 2, "{times:?}");
    assert_close(times[0], w, 1e-9, "log x falls through −1");
    assert_close(times[1], 2.0 * std::f64::consts::PI - w, 1e-9, "and rises back");
    assert!(sims[0].stop.is_reached());
    // Starting on the level is not an event: the run does not stop at t = 0.
    let (sims, _) = reports(&format!("{COSINE}simulate 2 until x = 1"));
    assert!(sims[0].t > 1.0, "{:?}", sims[0].stop);
}
