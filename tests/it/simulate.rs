//! Simulations end to end (SPEC §4–§6): the n-link pendulum against the
//! reference states, `mech simulate --json`, CSV from `--csv` and `export`,
//! runs that fail part-way, parameters changed without recompiling, and
//! every integrator from a script.

use std::collections::HashSet;

use mech::session::Report;
use mech::session::report::SimReport;
use serde_json::Value;

use super::support::{assert_close, chain_source, errors, mech_cli, run, temp_path};

/// Reference states of the planar n-link pendulum, computed with SymPy and
/// SciPy (see `tests/data/reference/README.md` upstream).
const REFERENCE: &str = include_str!("../data/reference/reference_states.json");

fn reference() -> Value {
    serde_json::from_str(REFERENCE).expect("the reference file is JSON")
}

/// The reference case of the `n`-link chain at time `t_end`.
fn reference_case(n: usize, t_end: f64) -> Value {
    let cases = reference()["cases"].as_array().expect("cases").clone();
    cases
        .into_iter()
        .find(|c| c["n"].as_u64() == Some(n as u64) && c["T"].as_f64() == Some(t_end))
        .unwrap_or_else(|| panic!("no reference case n = {n}, T = {t_end}"))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// The `simulate` reports of a script that must succeed.
fn simulations(src: &str) -> Vec<SimReport> {
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    reports
        .into_iter()
        .filter_map(|r| match r {
            Report::Simulation(s) => Some(s),
            _ => None,
        })
        .collect()
}

fn value(s: &SimReport, name: &str) -> f64 {
    s.state.iter().find(|(n, _)| n == name).map(|(_, v)| *v).unwrap_or_else(|| panic!("no `{name}` in the state"))
}

/// `q1..qn` then `q1'..qn'`: the reference's state order.
fn chain_state_names(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("q{i}")).chain((1..=n).map(|i| format!("q{i}'"))).collect()
}

/// Every number in a JSON document.
fn numbers(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Number(x) => out.push(x.as_f64().expect("an f64")),
        Value::Array(xs) => xs.iter().for_each(|x| numbers(x, out)),
        Value::Object(m) => m.values().for_each(|x| numbers(x, out)),
        _ => {}
    }
}

/// A CSV file as its header and rows of numbers, every one finite.
fn read_csv(path: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let mut lines = text.lines();
    let header = lines.next().expect("a header row").split(',').map(str::to_string).collect::<Vec<_>>();
    let rows: Vec<Vec<f64>> = lines
        .map(|line| {
            let row: Vec<f64> = line
                .split(',')
                .map(|cell| cell.parse::<f64>().unwrap_or_else(|_| panic!("`{cell}` is not a number in {path}")))
                .collect();
            assert_eq!(row.len(), header.len(), "a row as wide as the header in {path}");
            assert!(row.iter().all(|x| x.is_finite()), "a non-finite value in {path}: {line}");
            row
        })
        .collect();
    (header, rows)
}

fn check_chain_against_reference(n: usize) {
    let case = reference_case(n, 10.0);
    let src = chain_source(n) + "simulate 10 rtol 1e-12 atol 1e-12\n";
    let sims = simulations(&src);
    let sim = &sims[0];
    assert_eq!(sim.t, 10.0);
    assert!(sim.stop.is_reached(), "{:?}", sim.stop);
    let expected = floats(&case["y_final_tight"]);
    for (name, want) in chain_state_names(n).iter().zip(expected) {
        let got = value(sim, name);
        assert!((got - want).abs() < 1e-8, "{n}-link chain at t = 10: {name} = {got}, reference {want}");
    }
    let energy = sim.energy.as_ref().expect("the chain conserves energy");
    assert_close(energy.initial, case["energy0"].as_f64().expect("energy0"), 1e-13, "initial energy");
    assert!(energy.max_rel_drift < 1e-10, "energy drift {}", energy.max_rel_drift);
}

#[test]
fn double_pendulum_matches_the_reference_at_t_10() {
    check_chain_against_reference(2);
}

/// `method taylor` on the chains, whose mass matrix varies (the series of
/// M enters every order): the independent reference to 1e-9.
#[test]
fn taylor_meets_the_chain_references_at_t_10() {
    for n in [2, 5] {
        let case = reference_case(n, 10.0);
        let sims = simulations(&(chain_source(n) + "simulate 10 method taylor rtol 1e-14 atol 1e-14\n"));
        let sim = &sims[0];
        assert!(sim.stop.is_reached(), "{:?}", sim.stop);
        for (name, want) in chain_state_names(n).iter().zip(floats(&case["y_final_tight"])) {
            let got = value(sim, name);
            assert!((got - want).abs() < 1e-9, "{n}-link chain at t = 10: {name} = {got}, reference {want}");
        }
        let energy = sim.energy.as_ref().expect("the chain conserves energy");
        assert!(energy.max_rel_drift < 1e-12, "energy drift {}", energy.max_rel_drift);
    }
}

#[test]
fn five_link_chain_matches_the_reference_at_t_10() {
    check_chain_against_reference(5);
}

#[test]
fn simulate_json_follows_the_spec() {
    let (code, out, err) = mech_cli(&[
        "simulate",
        "examples/double_pendulum.mech",
        "--t-end",
        "10",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-12",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("one JSON document");
    assert_eq!(v["t"].as_f64(), Some(10.0));
    let state = v["state"].as_object().expect("state is an object");
    let names: HashSet<&str> = state.keys().map(String::as_str).collect();
    assert_eq!(names, HashSet::from(["theta1", "theta2", "theta1'", "theta2'"]));
    let case = reference_case(2, 10.0);
    let expected = floats(&case["y_final_tight"]);
    for (name, want) in ["theta1", "theta2", "theta1'", "theta2'"].iter().zip(expected) {
        let got = state[*name].as_f64().expect("a number");
        assert!((got - want).abs() < 1e-8, "{name} = {got}, reference {want}");
    }
    let steps = v["steps"].as_u64().expect("steps is an integer");
    let rhs_evals = v["rhs_evals"].as_u64().expect("rhs_evals is an integer");
    assert!(steps > 10 && rhs_evals > steps, "steps {steps}, rhs_evals {rhs_evals}");
    let energy = &v["energy"];
    let (initial, last, drift) = (
        energy["initial"].as_f64().expect("initial"),
        energy["final"].as_f64().expect("final"),
        energy["max_rel_drift"].as_f64().expect("max_rel_drift"),
    );
    assert_close(initial, case["energy0"].as_f64().expect("energy0"), 1e-13, "initial energy");
    assert!((last - initial).abs() / initial.abs() <= drift && drift < 1e-10, "drift {drift}");
    let timing = v["timing"].as_object().expect("timing is an object");
    let stages: HashSet<&str> = timing.keys().map(String::as_str).collect();
    assert_eq!(stages, HashSet::from(["parse", "derive", "compile", "integrate"]));
    assert!(timing.values().all(|s| s.as_f64().is_some_and(|s| s >= 0.0)), "{timing:?}");
    assert!(v.get("stopped").is_none());
}

#[test]
fn a_system_that_loses_energy_reports_no_energy_and_decays_as_it_should() {
    // x'' = -x - b x' with b = 0.2: x = e^(-t/10) (cos ωt + sin ωt /(10ω)), ω² = 0.99.
    let path = temp_path("damped.mech");
    std::fs::write(&path, "param b = 0.2\ncoord x\nT = 1/2*x'^2\nV = 1/2*x^2\ndissipation 1/2*b*x'^2\ninit x = 1\n")
        .expect("write");
    let (code, out, err) =
        mech_cli(&["simulate", &path, "--t-end", "10", "--rtol", "1e-12", "--atol", "1e-12", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    assert!(v.get("energy").is_none(), "energy is reported only when conserved: {v}");
    let w = 0.99f64.sqrt();
    let t: f64 = 10.0;
    let x = (-t / 10.0).exp() * ((w * t).cos() + (w * t).sin() / (10.0 * w));
    let xd = -(-t / 10.0).exp() * (w + 0.01 / w) * (w * t).sin();
    assert!((v["state"]["x"].as_f64().expect("x") - x).abs() < 1e-10, "{v}");
    assert!((v["state"]["x'"].as_f64().expect("x'") - xd).abs() < 1e-10, "{v}");
}

#[test]
fn csv_from_the_command_line_holds_every_step_then_the_dt_grid() {
    let csv = temp_path("pendulum.csv");
    let (code, out, err) = mech_cli(&["simulate", "examples/pendulum.mech", "--t-end", "2", "--csv", &csv, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["t", "theta", "theta'"]);
    assert_eq!(rows.len() as u64, v["steps"].as_u64().expect("steps") + 1, "one row per accepted step, plus t = 0");
    assert_eq!(rows[0], [0.0, 0.5, 0.0]);
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "times increase");
    let last = rows.last().expect("rows");
    assert_eq!(last[0], 2.0);
    assert_close(last[1], v["state"]["theta"].as_f64().expect("theta"), 1e-15, "last row = final state");
    assert_close(last[2], v["state"]["theta'"].as_f64().expect("theta'"), 1e-15, "last row = final state");

    // On the `dt` grid the samples come from dense output; they agree with
    // the reference trajectory (0.5 s grid) of the double pendulum.
    let csv = temp_path("double.csv");
    let (code, _, err) = mech_cli(&[
        "simulate",
        "examples/double_pendulum.mech",
        "--t-end",
        "10",
        "--dt",
        "0.5",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-12",
        "--csv",
        &csv,
    ]);
    assert_eq!(code, 0, "{err}");
    let (header, rows) = read_csv(&csv);
    // The example is written with units, so each column names its unit.
    assert_eq!(header, ["t [s]", "theta1 [rad]", "theta2 [rad]", "theta1' [rad/s]", "theta2' [rad/s]"]);
    assert_eq!(rows.len(), 21);
    let trajectory = &reference()["trajectories"]["2"];
    let ts = floats(&trajectory["t"]);
    let ys = trajectory["y"].as_array().expect("y");
    for (i, row) in rows.iter().enumerate() {
        assert!((row[0] - 0.5 * i as f64).abs() < 1e-12, "sample time {}", row[0]);
        assert_eq!(ts[i], 0.5 * i as f64);
        for (got, want) in row[1..].iter().zip(floats(&ys[i])) {
            assert!((got - want).abs() < 1e-7, "t = {}: {got} vs reference {want}", row[0]);
        }
    }
}

#[test]
fn export_writes_the_state_and_extra_expression_columns() {
    let csv = temp_path("export.csv");
    let src = format!(
        "param m = 1, l = 1.5, g = 9.81\ncoord theta: angle\nparticle bob mass m at l*(sin(theta), -cos(theta))\n\
         gravity (0, -g)\ninit theta = 1\nsimulate 2 dt 0.25\nexport \"{csv}\" l*sin(theta), theta''\n"
    );
    let reports = run(&src).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(reports.last(), Some(Report::Wrote { path, .. }) if *path == csv), "{reports:?}");
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["t", "theta", "theta'", "l*sin(theta)", "theta''"]);
    assert_eq!(rows.len(), 9);
    for row in &rows {
        let (theta, x, acc) = (row[1], row[3], row[4]);
        assert_close(x, 1.5 * theta.sin(), 1e-14, "l*sin(theta)");
        assert_close(acc, -9.81 / 1.5 * theta.sin(), 1e-13, "theta'' = -(g/l) sin(theta)");
    }
}

#[test]
fn export_before_any_simulation_is_a_located_error() {
    let (_, text) = errors("coord x\nL = 1/2*x'^2\nexport \"never.csv\"\n");
    assert!(text.contains("bad.mech:3:8") && text.contains("no trajectory"), "{text}");
}

/// t* = ∫₁^∞ dx / √(2(1 + x⁴)) = ∫₀¹ du / √(2(1 + u⁴)) (x = 1/u): the
/// blow-up time of x'' = 4x³ from x = 1, x' = 2 (energy x'²/2 − x⁴ = 1).
fn blow_up_time() -> f64 {
    let f = |u: f64| 1.0 / (2.0 * (1.0 + u.powi(4))).sqrt();
    let n = 1000;
    let h = 1.0 / n as f64;
    let inner: f64 = (1..n).map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h)).sum();
    (f(0.0) + inner + f(1.0)) * h / 3.0
}

const BLOW_UP: &str = "coord x\nT = 1/2*x'^2\nV = -x^4\ninit x = 1, x' = 2\n";

#[test]
fn a_run_that_blows_up_names_the_quantity_and_the_time_and_keeps_the_trajectory() {
    let model = temp_path("blow_up.mech");
    std::fs::write(&model, BLOW_UP).expect("write");
    let csv = temp_path("blow_up.csv");
    let (code, out, err) = mech_cli(&["simulate", &model, "--t-end", "10", "--json", "--csv", &csv]);
    assert_eq!(code, 1, "a failed run exits 1: {err}");
    let v: Value = serde_json::from_str(&out).expect("the JSON of a failed run is still one document");
    let mut all = Vec::new();
    numbers(&v, &mut all);
    assert!(all.iter().all(|x| x.is_finite()));
    let t = v["t"].as_f64().expect("t");
    assert!((t - blow_up_time()).abs() < 1e-6, "stopped at t = {t}, blow-up at {}", blow_up_time());
    assert!(v["stopped"]["message"].as_str().is_some_and(|s| s.contains("blows up")), "{v}");
    assert_eq!(v["stopped"]["code"], "step-size-too-small", "{v}");
    assert!(err.contains("blows up") && err.contains("`x") && err.contains(&format!("t = {t:.6}")), "{err}");
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, ["t", "x", "x'"]);
    let last = rows.last().expect("rows");
    assert_eq!(last[0], t, "the CSV ends where the run stopped");
    assert!(last[1] > 1e6, "the CSV holds the trajectory up to the blow-up: {last:?}");

    // In a script the failing `simulate` is a located error, and a later
    // `export` still writes the trajectory up to that point.
    let csv = temp_path("blow_up_script.csv");
    let script = temp_path("blow_up_script.mech");
    std::fs::write(&script, format!("{BLOW_UP}simulate 10\nexport \"{csv}\"\n")).expect("write");
    let (code, _, err) = mech_cli(&["run", &script]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains(&format!("{script}:5:1")) && err.contains("blows up"), "{err}");
    let (_, rows) = read_csv(&csv);
    assert!((rows.last().expect("rows")[0] - blow_up_time()).abs() < 1e-6);
}

#[test]
fn a_run_that_becomes_undefined_names_the_quantity_and_the_time() {
    // x'' = 1/√x: from x = 1 moving left at speed 3, x reaches 0 near
    // t = 0.36 and √x is undefined beyond.
    let src = "coord x\nT = 1/2*x'^2\nV = -2*sqrt(x)\ninit x = 1, x' = -3\nsimulate 3 method rk4\n";
    let (diagnostics, text) = errors(src);
    assert!(diagnostics.has_errors());
    assert!(text.contains("bad.mech:5:1") && text.contains("`x") && text.contains("t = 0.3"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
}

const PENDULUM: &str = "param m = 1, l = 1, g = 9.81\ncoord theta: angle\n\
                        particle bob mass m at l*(sin(theta), -cos(theta))\ngravity (0, -g)\ninit theta = 0.5\n";

#[test]
fn set_changes_results_without_recompiling() {
    let run_to = "simulate 3 rtol 1e-12 atol 1e-12\n";
    let src = format!("{PENDULUM}{run_to}set g = 1.62\n{run_to}set l = 2, theta = 0.2\n{run_to}");
    let sims = simulations(&src);
    assert_eq!(sims.len(), 3);
    assert!(sims[0].timing.compile > 0.0);
    assert_eq!(sims[1].timing.compile, 0.0, "`set g` reuses the compiled kernels");
    assert_eq!(sims[2].timing.compile, 0.0, "`set l, theta` reuses the compiled kernels");
    let fresh = |g: &str, l: &str, theta: &str| {
        let src = PENDULUM.replace("l = 1, g = 9.81", &format!("l = {l}, g = {g}")).replace("0.5", theta);
        simulations(&format!("{src}{run_to}")).remove(0)
    };
    // The same kernels with other parameter values compute exactly what
    // freshly compiled kernels compute.
    assert_eq!(sims[1].state, fresh("1.62", "1", "0.5").state);
    assert_eq!(sims[2].state, fresh("1.62", "2", "0.2").state);
    assert_ne!(sims[0].state, sims[1].state);

    let (code, out, err) =
        mech_cli(&["simulate", "examples/pendulum.mech", "--t-end", "3", "--set", "g=1.62", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    let expected = simulations(&format!("{}simulate 3\n", PENDULUM.replace("9.81", "1.62"))).remove(0);
    assert_close(v["state"]["theta"].as_f64().expect("theta"), value(&expected, "theta"), 1e-15, "--set g");
}

#[test]
fn defaults_are_dop853_at_1e_9_sampling_every_step() {
    let sim = simulations(&format!("{PENDULUM}simulate 1\n")).remove(0);
    assert_eq!((sim.method.name(), sim.rtol, sim.atol), ("dop853", 1e-9, 1e-9));
    assert_eq!(sim.samples, sim.steps + 1);
    let sim = simulations(&format!("{PENDULUM}simulate 1 dt 0.1\n")).remove(0);
    assert_eq!(sim.samples, 11);
}

/// Harmonic oscillator x'' = -4x from x = 1: the final error of each method
/// at two step sizes (fixed-step methods) or two tolerances (adaptive).
fn oscillator_error(settings: &str) -> f64 {
    let src = format!("param k = 4\ncoord x\nT = 1/2*x'^2\nV = 1/2*k*x^2\ninit x = 1\nsimulate 2 {settings}\n");
    let sim = simulations(&src).remove(0);
    assert_eq!(sim.t, 2.0);
    let (x, v) = (value(&sim, "x"), value(&sim, "x'"));
    (x - 4f64.cos()).abs().max((v + 2.0 * 4f64.sin()).abs())
}

#[test]
fn every_method_runs_from_a_script_with_its_order_of_accuracy() {
    for (method, order) in [("rk4", 4.0), ("gauss4", 4.0), ("verlet", 2.0)] {
        let coarse = oscillator_error(&format!("dt 0.02 method {method}"));
        let fine = oscillator_error(&format!("dt 0.01 method {method}"));
        let observed = (coarse / fine).log2();
        assert!((observed - order).abs() < 0.2, "{method}: errors {coarse:e}, {fine:e}, order {observed:.2}");
        assert!(fine < 10f64.powf(-1.5 * order), "{method}: error {fine:e} at dt 0.01");
    }
    for (method, rtol) in [("dop853", 1e-9), ("rk45", 1e-9), ("dop853", 1e-12), ("rk45", 1e-12)] {
        let error = oscillator_error(&format!("method {method} rtol {rtol} atol {rtol}"));
        assert!(error < 100.0 * rtol, "{method} at rtol {rtol}: error {error:e}");
    }
}

#[test]
fn verlet_on_a_non_separable_model_is_a_located_error() {
    let src = chain_source(2) + "simulate 1 method verlet\n";
    let line = src.lines().count();
    let (_, text) = errors(&src);
    assert!(text.contains(&format!("bad.mech:{line}:19")), "{text}");
    assert!(text.contains("separable") && text.contains("gauss4"), "{text}");
}

/// Runs `simulate` in a script session on its own thread; returns the
/// session's cancel token and the thread, which yields the run's report.
fn simulate_in_thread(t_end: f64) -> (mech::CancelToken, std::thread::JoinHandle<SimReport>) {
    let mut session = mech::Session::new(mech::Mode::Script);
    let cancel = session.cancel_token();
    let handle = std::thread::spawn(move || {
        let id = session.add_source("long.mech", format!("{PENDULUM}simulate {t_end}\n"));
        let mut reports = Vec::new();
        // A cancelled run fails its command; the report is still delivered.
        let _ = session.run_source(id, &mut |_, r| reports.push(r));
        match reports.pop() {
            Some(Report::Simulation(s)) => s,
            other => panic!("expected a simulation report, got {other:?}"),
        }
    });
    (cancel, handle)
}

#[test]
fn two_sessions_in_one_process_are_cancelled_independently() {
    // Session A integrates for a very long time and is cancelled from this
    // thread; session B, running beside it, is not touched and reaches its end.
    let (cancel_a, a) = simulate_in_thread(1e7);
    let (_cancel_b, b) = simulate_in_thread(200.0);
    std::thread::sleep(std::time::Duration::from_millis(100));
    cancel_a.cancel();
    let (a, b) = (a.join().expect("session A"), b.join().expect("session B"));
    assert!(matches!(a.stop, mech::StopReason::Interrupted { .. }), "A was cancelled: {:?}", a.stop);
    assert!(a.t > 0.0 && a.t < 1e7 && a.samples > 1, "A keeps what it computed: t = {}, {} samples", a.t, a.samples);
    assert!(b.stop.is_reached() && b.t == 200.0, "B ran to its end: {:?} at t = {}", b.stop, b.t);
    // The pendulum's energy is kept over B's run, so it is a real run to t = 200.
    let energy = b.energy.expect("h is conserved");
    assert!(energy.max_rel_drift < 1e-6, "{energy:?}");
}
