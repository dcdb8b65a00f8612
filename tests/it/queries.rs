//! Questions asked of a state: `print EXPR [at start | at end | at t = T |
//! at equilibrium N]`, against closed forms; and the errors.

use mech::session::Report;
use mech::session::report::{IntegralReport, PrintReport, PrintedAt};

use super::support::{assert_close, errors, mech_cli, run, temp_path};

/// The `print` reports of a script, which must succeed.
fn prints(src: &str) -> Vec<PrintReport> {
    run(src)
        .unwrap_or_else(|e| panic!("the script fails:\n{e}"))
        .into_iter()
        .filter_map(|r| match r {
            Report::Print(p) => Some(p),
            _ => None,
        })
        .collect()
}

fn value(p: &PrintReport) -> f64 {
    p.value.as_ref().expect("a finite value")[0]
}

/// x'' = −ω² x with ω = 2, from x = 1 at rest: x = cos 2t, x' = −2 sin 2t.
const OSCILLATOR: &str = "param m = 1, k = 4\ncoord x\nL = 1/2*m*x'^2 - 1/2*k*x^2\ninit x = 1\n";

#[test]
fn print_after_simulate_is_at_the_end_of_the_run_and_says_so() {
    let p = prints(&format!("{OSCILLATOR}print x\nsimulate 3 rtol 1e-12 atol 1e-12\nprint x\nprint x'"));
    assert_eq!(p[0].at, PrintedAt::Start);
    assert_close(value(&p[0]), 1.0, 1e-15, "x at the start");
    assert_eq!(p[1].at, PrintedAt::End(3.0));
    assert_close(value(&p[1]), 6.0_f64.cos(), 1e-10, "x at the end");
    assert_close(value(&p[2]), -2.0 * 6.0_f64.sin(), 1e-10, "x' at the end");
}

#[test]
fn a_constant_printed_after_a_run_names_no_state() {
    // sqrt(k/m) is the same in every state: no "(at the end of the last run)";
    // an input driven in the run is not a constant.
    let src = format!("{OSCILLATOR}input u\nsimulate 1 with u = sin(t)\nprint sqrt(k/m)\nprint x*0 + k\nprint u");
    let p = prints(&src);
    assert_eq!(p[0].at, PrintedAt::Start);
    assert_close(value(&p[0]), 2.0, 1e-15, "ω");
    assert_eq!(p[1].at, PrintedAt::Start, "x*0 simplifies away");
    assert_eq!(p[2].at, PrintedAt::End(1.0));
    assert_close(value(&p[2]), 1f64.sin(), 1e-12, "the input at the end of the run");
}

#[test]
fn print_after_the_model_changed_since_the_run_is_at_the_initial_state() {
    // A coordinate added after the run: the run no longer belongs to the model.
    let model = "coord x\nT = 1/2*x'^2\nV = 2*x^2\ninit x = 1\n";
    let src = format!("{model}simulate 1\nprint x\ncoord y\nparticle b mass 1 at (y, 0)\nprint x");
    let p = prints(&src);
    assert_eq!(p[0].at, PrintedAt::End(1.0));
    assert_eq!(p[1].at, PrintedAt::Start);
    assert_close(value(&p[1]), 1.0, 1e-15, "x at the start");
}

#[test]
fn print_at_a_time_between_long_steps_is_as_accurate_as_the_run() {
    let src = format!(
        "{OSCILLATOR}simulate 10 rtol 1e-12 atol 1e-12\nprint x at t = 1.234\nprint x'' at t = 7.5\n\
         print 1/2*m*x'^2 + 1/2*k*x^2 at start\nprint x at end"
    );
    let p = prints(&src);
    assert_eq!(p[0].at, PrintedAt::Time(1.234));
    assert_close(value(&p[0]), (2.0 * 1.234_f64).cos(), 1e-10, "x(1.234)");
    assert_close(value(&p[1]), -4.0 * 15.0_f64.cos(), 1e-9, "x''(7.5)");
    assert_eq!(p[2].at, PrintedAt::Start);
    assert_close(value(&p[2]), 2.0, 1e-15, "the energy at the start");
    assert_close(value(&p[3]), 20.0_f64.cos(), 1e-9, "x(10)");
}

#[test]
fn print_after_a_canonical_run_reads_velocities_and_momenta_off_its_phase_points() {
    let src = format!(
        "{OSCILLATOR}simulate 10 canonical rtol 1e-12 atol 1e-12\nprint x' at t = 1.234\nprint p_x\nprint x at t = 10"
    );
    let p = prints(&src);
    assert_close(value(&p[0]), -2.0 * (2.0 * 1.234_f64).sin(), 1e-9, "x'(1.234)");
    assert_eq!(p[1].at, PrintedAt::End(10.0));
    assert_close(value(&p[1]), -2.0 * 20.0_f64.sin(), 1e-9, "p_x(10) = m x'(10)");
    assert_close(value(&p[2]), 20.0_f64.cos(), 1e-9, "x(10)");
}

#[test]
fn print_at_an_equilibrium_or_steady_motion() {
    // The pendulum's second equilibrium is the top: V = m g l there.
    let pendulum = "param m = 2, l = 1.5, g = 9.81\ncoord theta: angle\n\
                    L = 1/2*m*l^2*theta'^2 + m*g*l*cos(theta)\n";
    let p = prints(&format!("{pendulum}equilibria\nprint -m*g*l*cos(theta) at equilibrium 2"));
    assert_eq!(p[0].at, PrintedAt::Equilibrium(2));
    assert_close(value(&p[0]), 2.0 * 9.81 * 1.5, 1e-12, "V at the top");
    // A circular orbit (p_φ = 0.72 held): φ' = p/(m r₀²) with r₀ = p²/(m k).
    let planet = "param m = 1, k = 1\ncoord r in 0..inf, phi: angle\n\
                  L = 1/2*m*(r'^2 + r^2*phi'^2) + k/r\ninit r = 1.2, phi' = 0.5\n";
    let p = prints(&format!("{planet}print phi' at equilibrium 1\nprint r at equilibrium 1"));
    let (momentum, r0) = (0.72_f64, 0.72_f64 * 0.72);
    assert_close(value(&p[1]), r0, 1e-10, "the orbit's radius");
    assert_close(value(&p[0]), momentum / (r0 * r0), 1e-9, "the orbit's angular velocity");
}

#[test]
fn print_at_a_time_outside_the_run_or_before_any_run_is_a_located_error() {
    let src = format!("{OSCILLATOR}simulate 3\nprint x at t = 4");
    let (d, text) = errors(&src);
    assert_eq!(d.0[0].code.map(|c| c.0), Some("time-outside-run"), "{text}");
    assert_eq!(&src[d.0[0].span.expect("located").range()], "4", "{text}");
    let (d, text) = errors(&format!("{OSCILLATOR}print x at end"));
    assert_eq!(d.0[0].code.map(|c| c.0), Some("no-trajectory"), "{text}");
    assert!(d.0[0].hints.iter().any(|h| h.contains("at start")), "{text}");
}

#[test]
fn an_empty_file_names_itself_whatever_the_command() {
    let path = temp_path("queries_empty.mech");
    std::fs::write(&path, "# nothing yet\n").expect("write");
    for command in [&["check"][..], &["eom"], &["run"], &["simulate", "--t-end", "1"], &["equilibria"]] {
        let args: Vec<&str> = command.iter().copied().chain([path.as_str()]).collect();
        let (status, _, err) = mech_cli(&args);
        assert_eq!(status, 1, "{command:?}: {err}");
        assert!(err.contains("queries_empty.mech") && err.contains("is empty"), "{command:?}: {err}");
    }
}

/// The `integral` reports of a script, which must succeed.
fn integrals(src: &str) -> Vec<IntegralReport> {
    run(src)
        .unwrap_or_else(|e| panic!("the script fails:\n{e}"))
        .into_iter()
        .filter_map(|r| match r {
            Report::Integral(i) => Some(i),
            _ => None,
        })
        .collect()
}

#[test]
fn the_action_along_an_oscillator_against_its_closed_form() {
    // x = cos 2t: L = ½x'² − 2x² = −2 cos 4t, so ∫₀ᵀ L dt = −sin(4T)/2, which
    // vanishes over a half period T = π/2; ∫₀ᵀ x'² dt = 2T − sin(4T)/2.
    let half_period = std::f64::consts::FRAC_PI_2;
    let src =
        format!("{OSCILLATOR}simulate {half_period} rtol 1e-12 atol 1e-12\nintegral L\nintegral x'^2\nintegral 1");
    let i = integrals(&src);
    assert_close(i[0].value, 0.0, 1e-10, "the action over a half period");
    assert_close(i[1].value, 2.0 * half_period, 1e-10, "∫x'² over a half period");
    assert_close(i[2].value, half_period, 1e-12, "the travel time");
    assert_close(i[2].to, half_period, 1e-15, "the run's end");
    let i = integrals(&format!("{OSCILLATOR}simulate 1.2 rtol 1e-12 atol 1e-12\nintegral L\nintegral x'^2"));
    assert_close(i[0].value, -(4.8_f64).sin() / 2.0, 1e-10, "∫₀^1.2 L dt");
    assert_close(i[1].value, 2.4 - (4.8_f64).sin() / 2.0, 1e-10, "∫₀^1.2 x'² dt");
    // Sampled with dt, the same integral.
    let i = integrals(&format!("{OSCILLATOR}simulate 1.2 dt 0.05 rtol 1e-12 atol 1e-12\nintegral L"));
    assert_close(i[0].value, -(4.8_f64).sin() / 2.0, 1e-10, "∫₀^1.2 L dt from a sampled run");
}

#[test]
fn integral_errors_are_located() {
    let (d, text) = errors(&format!("{OSCILLATOR}integral L"));
    assert_eq!(d.0[0].code.map(|c| c.0), Some("no-trajectory"), "{text}");
    let src = format!("{OSCILLATOR}simulate 1\nintegral (x, x')");
    let (d, text) = errors(&src);
    assert_eq!(&src[d.0[0].span.expect("located").range()], "(x, x')", "{text}");
    let src = format!("{OSCILLATOR}simulate 1\nintegral log(x - 2)");
    let (d, text) = errors(&src);
    assert_eq!(d.0[0].code.map(|c| c.0), Some("undefined-on-trajectory"), "{text}");
}
