//! `sweep`: rows per value in parameter order, the bead on a spinning
//! hoop's pitchfork and branches against the closed forms, a fold and a Hopf
//! point located, pendulum periods against the elliptic integral, and
//! slices of a sweep concatenating to the whole.

use mech::Engine;
use mech::analysis::{BifurcationKind, Stability};
use mech::engine::{RunSettings, SearchSettings, Shard, SweepOutcome, SweepSettings, SweepTask};
use mech::numeric::ode::NoMonitor;

use super::support::{assert_close, mech_cli, pendulum_period, temp_path};

/// The bead on a hoop of radius a spinning at w about its vertical diameter, θ from the bottom.
fn bead(a: f64, g: f64) -> Engine {
    let src = format!(
        "param m = 1, a = {a}, g = {g}, w = 1\ncoord theta: angle\n\
         L = 1/2*m*a^2*(theta'^2 + w^2*sin(theta)^2) + m*g*a*cos(theta)\n"
    );
    Engine::from_source("bead.mech", &src).expect("model loads")
}

fn sweep(parameter: &str, from: f64, to: f64, steps: usize, task: SweepTask) -> SweepSettings {
    SweepSettings { parameter: parameter.into(), from, to, steps, shard: None, task }
}

#[test]
fn the_bead_on_a_hoop_has_a_pitchfork_at_w_squared_g_over_a() {
    for (a, g) in [(1.0_f64, 9.81_f64), (0.5, 9.81), (2.0, 1.62)] {
        let w_c = (g / a).sqrt();
        let mut engine = bead(a, g);
        let settings = sweep("w", 0.5 * w_c, 1.6 * w_c, 45, SweepTask::Equilibria(SearchSettings::default()));
        let report = engine.sweep(&settings, &mut NoMonitor).expect("sweeps");
        assert_eq!(report.rows.len(), 45);
        assert!(report.rows.windows(2).all(|r| r[0].index + 1 == r[1].index && r[0].value < r[1].value));
        let continuation = report.continuation.as_ref().expect("continuation");
        let bifurcations = &continuation.bifurcations;
        assert_eq!(bifurcations.len(), 1, "{bifurcations:?}");
        let b = &bifurcations[0];
        assert_eq!(b.kind, BifurcationKind::Pitchfork);
        assert!((b.p - w_c).abs() < 1e-10, "pitchfork at {} vs {w_c}", b.p);
        assert!(b.q[0].abs() < 1e-12);
        assert_eq!((b.below, b.above), (Stability::Stable, Stability::Unstable));
        assert_eq!(b.others.len(), 2, "two branches are born");
        for row in &report.rows {
            let SweepOutcome::Equilibria(e) = &row.outcome else { panic!("equilibria") };
            let w = row.value;
            if (w - w_c).abs() < 1e-9 * w_c {
                // On the pitchfork itself the bottom is degenerate: K = 0.
                let bottom = e.points.iter().find(|p| p.point.q[0] == 0.0).expect("the bottom");
                assert_eq!(bottom.point.stability, Stability::Marginal);
                continue;
            }
            let bottom = e.points.iter().find(|p| p.point.q[0].abs() < 1e-12).expect("the bottom");
            let expected = if w < w_c { Stability::Stable } else { Stability::Unstable };
            assert_eq!(bottom.point.stability, expected, "bottom at w = {w}");
            let off: Vec<_> =
                e.points.iter().filter(|p| p.point.q[0].abs() > 1e-6 && p.point.q[0].abs() < 3.0).collect();
            if w < w_c {
                assert!(off.is_empty(), "no off-axis equilibrium at w = {w}");
            } else {
                assert_eq!(off.len(), 2, "two off-axis equilibria at w = {w}");
                let theta0 = (g / (a * w * w)).acos();
                for p in off {
                    assert_close(p.point.q[0].abs(), theta0, 1e-10, "θ(w) = acos(g/(a w²))");
                    assert_eq!(p.point.stability, Stability::Stable);
                }
            }
        }
        // The branches: the bottom, the top, and the two born at the pitchfork.
        assert_eq!(continuation.branches.len(), 4);
        for &c in &b.others {
            let branch = &continuation.branches[c];
            assert!(branch.points.iter().all(|p| p.p > w_c && p.stability == Stability::Stable));
            for p in &branch.points {
                assert_close(p.q[0].abs(), (g / (a * p.p * p.p)).acos(), 1e-10, "branch");
            }
        }
    }
}

#[test]
fn a_fold_a_transcritical_crossing_and_a_hopf_point_are_located() {
    // V = x³/3 − k x: equilibria x = ±√k, born together at k = 0.
    let mut fold = Engine::from_source("fold.mech", "param k = 1\ncoord x\nL = 1/2*x'^2 - (x^3/3 - k*x)\n").unwrap();
    let settings = sweep("k", -1.0, 1.0, 20, SweepTask::Equilibria(SearchSettings::default()));
    let report = fold.sweep(&settings, &mut NoMonitor).expect("sweeps");
    let bifurcations = &report.continuation.as_ref().expect("continuation").bifurcations;
    assert_eq!(bifurcations.len(), 1, "{bifurcations:?}");
    assert_eq!(bifurcations[0].kind, BifurcationKind::Fold);
    assert!(bifurcations[0].p.abs() < 1e-8, "fold at {}", bifurcations[0].p);
    // V = x³/3 − k x²/2: the equilibria x = 0 and x = k cross at k = 0 and exchange stability.
    let src = "param k = 1\ncoord x\nL = 1/2*x'^2 - (x^3/3 - k*x^2/2)\n";
    for steps in [20, 21] {
        let mut exchange = Engine::from_source("transcritical.mech", src).unwrap();
        let settings = sweep("k", -1.0, 1.0, steps, SweepTask::Equilibria(SearchSettings::default()));
        let report = exchange.sweep(&settings, &mut NoMonitor).expect("sweeps");
        let bifurcations = &report.continuation.as_ref().expect("continuation").bifurcations;
        assert_eq!(bifurcations.len(), 1, "{bifurcations:?}");
        assert_eq!(bifurcations[0].kind, BifurcationKind::Transcritical);
        assert!(bifurcations[0].p.abs() < 1e-10, "transcritical at {}", bifurcations[0].p);
    }
    // An oscillator with damping c: a complex pair crosses the imaginary axis at c = 0.
    let src = "param c = 1, k = 4\ncoord x\nL = 1/2*x'^2 - 1/2*k*x^2 + 1/3*x^3\nforce on x -c*x'\n";
    let mut hopf = Engine::from_source("hopf.mech", src).unwrap();
    let settings = sweep("c", -0.5, 0.7, 13, SweepTask::Equilibria(SearchSettings::default()));
    let report = hopf.sweep(&settings, &mut NoMonitor).expect("sweeps");
    let bifurcations = &report.continuation.as_ref().expect("continuation").bifurcations;
    let hopf: Vec<_> = bifurcations.iter().filter(|b| b.kind == BifurcationKind::Hopf).collect();
    assert_eq!(hopf.len(), 1, "{bifurcations:?}");
    assert!(hopf[0].p.abs() < 1e-10, "Hopf at c = {}", hopf[0].p);
    assert_eq!((hopf[0].below, hopf[0].above), (Stability::Unstable, Stability::Stable));
}

#[test]
fn pseudo_arclength_continuation_rounds_the_folds_of_a_cusp_potential() {
    // V = x⁴/4 − x²/2 − p x: equilibria x³ − x = p, three for |p| < 2/(3√3)
    // (the middle one unstable), one outside; the outer branches end in folds
    // at p = ±2/(3√3), x = ∓1/√3, where they meet the middle one.
    let src = "param p = 0\ncoord x\nL = 1/2*x'^2 - (x^4/4 - x^2/2 - p*x)\n";
    let p_fold = 2.0 / (3.0 * 3f64.sqrt());
    let search = SearchSettings { ranges: vec![("x".into(), -2.0, 2.0)], ..SearchSettings::default() };
    for steps in [20, 21, 33] {
        let mut engine = Engine::from_source("cusp.mech", src).unwrap();
        let settings = sweep("p", -1.0, 1.0, steps, SweepTask::Equilibria(search.clone()));
        let report = engine.sweep(&settings, &mut NoMonitor).expect("sweeps");
        let continuation = report.continuation.as_ref().expect("continuation");
        let folds = &continuation.bifurcations;
        assert_eq!(folds.len(), 2, "{folds:?}");
        for (fold, sign) in folds.iter().zip([-1.0, 1.0]) {
            assert_eq!(fold.kind, BifurcationKind::Fold);
            assert!((fold.p - sign * p_fold).abs() < 1e-8, "fold at p = {} vs {}", fold.p, sign * p_fold);
            assert!((fold.q[0] + sign / 3f64.sqrt()).abs() < 1e-4, "fold at x = {}", fold.q[0]);
            // The path round the fold reaches the middle, unstable branch.
            assert_eq!(fold.others.len(), 1, "{fold:?}");
            let middle = &continuation.branches[fold.others[0]];
            assert!(middle.points.iter().all(|q| q.stability == Stability::Unstable && q.q[0].abs() < 0.6));
            let stabilities = [fold.below, fold.above];
            assert!(stabilities.contains(&Stability::Stable) && stabilities.contains(&Stability::Unstable));
        }
    }
}

#[test]
fn a_sweep_of_simulate_period_matches_the_elliptic_integral() {
    let src = "param l = 1, g = 9.81, A = 0.1\ncoord theta: angle\n\
               L = 1/2*l^2*theta'^2 + g*l*cos(theta)\ninit theta = A\n";
    let mut engine = Engine::from_source("pendulum.mech", src).unwrap();
    let run = RunSettings::new(20.0).with_tolerances(1e-12, 1e-12);
    let settings = sweep("A", 0.1, 2.5, 9, SweepTask::Period { run, coordinate: None });
    let report = engine.sweep(&settings, &mut NoMonitor).expect("sweeps");
    assert_eq!(report.rows.len(), 9);
    let omega0 = 9.81f64.sqrt();
    for row in &report.rows {
        let SweepOutcome::Period(sim, period) = &row.outcome else { panic!("{:?}", row.outcome) };
        let expected = pendulum_period(omega0, row.value);
        assert_close(period.period, expected, 1e-8 * expected, "period at the amplitude");
        let energy = sim.energy.as_ref().expect("energy");
        assert!(energy.max_rel_drift < 1e-9, "drift {}", energy.max_rel_drift);
    }
    // The engine's own values are untouched.
    assert_eq!(engine.parameter_values(), vec![1.0, 9.81, 0.1]);
}

#[test]
fn slices_of_a_sweep_concatenate_to_the_whole() {
    let model = format!("{}/examples/bead_hoop_sweep.mech", env!("CARGO_MANIFEST_DIR"));
    let whole = temp_path("sweep_whole.csv");
    let (code, _, err) =
        mech_cli(&["sweep", &model, "w", "2", "5", "--steps", "37", "--command", "simulate 3", "--csv", &whole]);
    assert_eq!(code, 0, "{err}");
    let whole = std::fs::read_to_string(&whole).unwrap();
    let mut joined = String::new();
    for i in 1..=4 {
        let part = temp_path(&format!("sweep_part{i}.csv"));
        let shard = format!("{i}/4");
        let args = ["sweep", &model, "w", "2", "5", "--steps", "37", "--command", "simulate 3", "--shard", &shard];
        let (code, _, err) = mech_cli(&[&args[..], &["--csv", &part]].concat());
        assert_eq!(code, 0, "{err}");
        let text = std::fs::read_to_string(&part).unwrap();
        let (header, rows) = text.split_once('\n').unwrap();
        if i == 1 {
            joined.push_str(header);
            joined.push('\n');
        }
        joined.push_str(rows);
    }
    assert_eq!(joined, whole);
    assert_eq!(whole.lines().count(), 38);
    // The same through the engine: a slice is the matching rows of the whole.
    let mut engine = bead(1.0, 9.81);
    let mut settings = sweep("w", 2.0, 5.0, 10, SweepTask::Equilibria(SearchSettings::default()));
    settings.shard = Some(Shard { index: 2, count: 3 });
    let report = engine.sweep(&settings, &mut NoMonitor).unwrap();
    let indices: Vec<usize> = report.rows.iter().map(|r| r.index).collect();
    assert_eq!(indices, vec![3, 4, 5]);
}

#[test]
fn sweep_errors_are_located_and_typed() {
    let model = format!("{}/examples/bead_hoop_sweep.mech", env!("CARGO_MANIFEST_DIR"));
    let (code, _, err) = mech_cli(&["sweep", &model, "theta", "0", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains("not a parameter") && err.contains("<command line>:1:7"), "{err}");
    let (code, _, err) = mech_cli(&["sweep", &model, "w", "0", "1", "--command", "eom"]);
    assert_eq!(code, 1);
    assert!(err.contains("`eom` cannot be swept"), "{err}");
    let (code, _, err) = mech_cli(&["sweep", &model, "w", "0", "1", "--shard", "5/4"]);
    assert_eq!(code, 2, "{err}");
    let mut engine = bead(1.0, 9.81);
    let settings = sweep("m", 0.5, 1.0, 3, SweepTask::Modes { search: SearchSettings::default(), number: None });
    let report = engine.sweep(&settings, &mut NoMonitor).unwrap();
    assert_eq!(report.rows.len(), 3);
    assert!(report.rows.iter().all(|r| matches!(r.outcome, SweepOutcome::Modes(_))));
}

/// Stops the sweep once `after` values are done, as Ctrl-C does.
struct StopAfter {
    after: f64,
}

impl mech::Monitor for StopAfter {
    fn on_step(&mut self, done: f64) -> bool {
        done < self.after
    }
}

#[test]
fn rows_do_not_depend_on_the_threads_and_a_stopped_sweep_keeps_its_finished_rows() {
    let src = "param l = 1, g = 9.81, A = 0.1\ncoord theta: angle\n\
               L = 1/2*l^2*theta'^2 + g*l*cos(theta)\ninit theta = A\n";
    let run = RunSettings::new(30.0);
    let settings = sweep("A", 0.1, 3.0, 24, SweepTask::Simulate(run));
    let rows_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
        let mut engine = Engine::from_source("pendulum.mech", src).unwrap();
        let report = pool.install(|| engine.sweep(&settings, &mut NoMonitor)).expect("sweeps");
        assert_eq!(report.threads, threads);
        let rows: Vec<(usize, f64, Vec<(String, f64)>, usize)> = report
            .rows
            .iter()
            .map(|r| match &r.outcome {
                SweepOutcome::Simulation(s) => (r.index, r.value, s.state.clone(), s.steps),
                other => panic!("{other:?}"),
            })
            .collect();
        rows
    };
    let one = rows_with(1);
    assert_eq!(one.len(), 24);
    assert!(one.iter().enumerate().all(|(i, r)| r.0 == i));
    assert_eq!(rows_with(3), one, "the same rows, bit for bit, on 1 and 3 threads");
    // One worker and long runs, stopped once the first row is in.
    let long = sweep("A", 0.1, 3.0, 200, SweepTask::Simulate(RunSettings::new(3000.0)));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool");
    let mut engine = Engine::from_source("pendulum.mech", src).unwrap();
    let report = pool.install(|| engine.sweep(&long, &mut StopAfter { after: 1.0 })).expect("sweeps");
    assert!(report.interrupted);
    assert!(!report.rows.is_empty() && report.rows.len() < 200, "{} rows", report.rows.len());
    assert!(report.rows.windows(2).all(|r| r[0].index < r[1].index));
    for row in &report.rows {
        let SweepOutcome::Simulation(s) = &row.outcome else { panic!("finished rows only") };
        assert_eq!(s.stop, mech::StopReason::Reached);
    }
}

#[test]
fn the_bifurcation_diagram_and_the_rows_are_written() {
    let png = temp_path("bead_bifurcation.png");
    let csv = temp_path("bead_rows.csv");
    let src = format!(
        "param m = 1, a = 1, g = 9.81, w = 1\ncoord theta: angle\n\
         L = 1/2*m*a^2*(theta'^2 + w^2*sin(theta)^2) + m*g*a*cos(theta)\n\
         sweep w in 2..5 steps 31 equilibria to \"{csv}\" plot theta vs w to \"{png}\"\n"
    );
    let reports = super::support::run(&src).expect("runs");
    let Some(mech::Report::Swept { files, .. }) = reports.last() else { panic!("a sweep") };
    assert_eq!(files.len(), 2);
    let image = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(image.dimensions(), (800, 560));
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert!(rows.starts_with("w,equilibrium,theta,stability,omega_1,error\n"), "{rows}");
    // 2 equilibria at the 12 values below the pitchfork (2.0 … 3.1), 4 at the 19 above.
    assert_eq!(rows.lines().count(), 1 + 2 * 12 + 4 * 19);
    // A column that the rows do not have is a located error.
    let bad = "param k = 1\ncoord x\nL = 1/2*x'^2 - 1/2*k*x^2\nsweep k in 1..2 steps 3 simulate 1 plot energy, speed\n";
    let error = super::support::run(bad).expect_err("no such column");
    assert!(error.contains("`speed` is not a column of this sweep"), "{error}");
}

#[test]
fn mech_sweep_json_lists_columns_rows_and_bifurcations() {
    // Workers take clones of one engine: it must be `Send`, `Sync` and `Clone`.
    fn shareable<T: Send + Sync + Clone>() {}
    shareable::<Engine>();
    let model = format!("{}/examples/bead_hoop_sweep.mech", env!("CARGO_MANIFEST_DIR"));
    let (code, out, err) = mech_cli(&["sweep", &model, "w", "2", "5", "--steps", "16", "--json"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).expect("one JSON document");
    let sweep = &doc["sweep"];
    assert_eq!(sweep["columns"][0], "w");
    assert_eq!(sweep["parameter"], "w");
    assert!(sweep["rows"].as_array().is_some_and(|r| r.len() > 16));
    let bifurcations = sweep["bifurcations"].as_array().expect("bifurcations");
    assert_eq!(bifurcations.len(), 1);
    assert_eq!(bifurcations[0]["kind"], "pitchfork");
    let w = bifurcations[0]["value"].as_f64().unwrap();
    assert!((w - 9.81f64.sqrt()).abs() < 1e-10, "{w}");
}

#[test]
fn a_sweep_of_lyapunov_gives_the_saddle_s_exponents_plus_and_minus_root_k_over_m() {
    // x'' = (k/m) x about the top of an inverted potential: the flow
    // stretches by e^{√(k/m) t} along one direction and shrinks along the
    // other, so λ = ±√(k/m); a finite time T leaves the random start's
    // projection on the unstable direction, an error of order 1/T.
    let t_end = 200.0;
    let src = format!(
        "param m = 1.5, k = 1\ncoord x\nT = 1/2*m*x'^2\nV = -1/2*k*x^2\ninit x = 0.001\n\
         simulate 1 rtol 1e-12 atol 1e-12\nsweep k in 1..4 steps 4 lyapunov {t_end} spectrum"
    );
    let reports = super::support::run(&src).expect("runs");
    let Some(mech::Report::Swept { sweep, .. }) = reports.last() else { panic!("{reports:?}") };
    assert_eq!(sweep.names, ["lambda_1", "lambda_2"]);
    for row in &sweep.rows {
        let SweepOutcome::Lyapunov(l) = &row.outcome else { panic!("{:?}", row.outcome) };
        let rate = (row.value / 1.5_f64).sqrt();
        assert!((l.exponents[0] - rate).abs() < 2.0 / t_end, "k = {}: {:?} vs {rate}", row.value, l.exponents);
        assert!((l.exponents[0] + l.exponents[1]).abs() < 1e-9, "the flow keeps area: {:?}", l.exponents);
    }
    let table = mech::engine::sweep_table::table(sweep);
    assert_eq!(table.header, ["k", "lambda_1", "lambda_2", "steps", "stop", "error"]);
}
