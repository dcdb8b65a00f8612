//! Plots and animations: each kind is written for an example model and the
//! file is checked — header, dimensions, and that the drawn pixels are
//! where the data says (decoded PNG and GIF frames) — plus the errors a
//! user can cause.

use std::path::PathBuf;

use mech::engine::PhaseAxis;
use mech::session::Report;

use crate::support::{errors, run};

/// A fresh folder for one test's files, removed when the test passes (kept
/// for a look when it fails).
struct TempDir(PathBuf);

impl TempDir {
    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

fn temp_dir(test: &str) -> TempDir {
    let dir = std::env::temp_dir().join(format!("mech-plot-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    TempDir(dir)
}

const PENDULUM: &str = "param m = 1, l = 1, g = 9.81
coord theta: angle
particle bob mass m at l*(sin(theta), -cos(theta))
gravity (0, -g)
init theta = 0.5, theta' = 0
";

const DOUBLE_PENDULUM: &str = "param m1 = 1, m2 = 1, l1 = 1, l2 = 1, g = 9.81
coord theta1: angle, theta2: angle
let r1 = l1*(sin(theta1), -cos(theta1))
let r2 = r1 + l2*(sin(theta2), -cos(theta2))
particle bob1 mass m1 at r1
particle bob2 mass m2 at r2
gravity (0, -g)
init theta1 = 0.5, theta2 = 0.5
";

/// The `what` of every file a script wrote, by path.
fn written(reports: &[Report]) -> Vec<(String, String)> {
    reports
        .iter()
        .filter_map(|r| match r {
            Report::Wrote { path, content } => Some((path.clone(), mech::session::output::text::written(content))),
            _ => None,
        })
        .collect()
}

fn decode_png(path: &PathBuf) -> image::RgbImage {
    let bytes = std::fs::read(path).expect("the PNG exists");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png).expect("decodes").to_rgb8()
}

/// Whether a pixel is (anti-aliased) `colour` over white at half strength or
/// more, off that blend by less than `tolerance` (grey text and grid lines are
/// further off than 4 from the tinted level-set colour).
fn is_colour(p: [u8; 3], colour: [u8; 3], tolerance: f64) -> bool {
    let w = [255.0 - p[0] as f64, 255.0 - p[1] as f64, 255.0 - p[2] as f64];
    let c = [255.0 - colour[0] as f64, 255.0 - colour[1] as f64, 255.0 - colour[2] as f64];
    let cc: f64 = c.iter().map(|x| x * x).sum();
    let a = (w[0] * c[0] + w[1] * c[1] + w[2] * c[2]) / cc;
    let off: f64 = (0..3).map(|i| (w[i] - a * c[i]).powi(2)).sum::<f64>().sqrt();
    a > 0.5 && off < tolerance
}

/// The pixels of one colour, as (column, row).
fn pixels_of(img: &image::RgbImage, colour: [u8; 3]) -> Vec<(u32, u32)> {
    let tolerance = if colour == LEVEL_SET { 4.0 } else { 25.0 };
    img.enumerate_pixels().filter(|(_, _, p)| is_colour(p.0, colour, tolerance)).map(|(x, y, _)| (x, y)).collect()
}

/// The mean row of the pixels in each column that has any.
fn column_means(pixels: &[(u32, u32)]) -> Vec<(f64, f64)> {
    let mut by_column: std::collections::BTreeMap<u32, (f64, f64)> = Default::default();
    for &(x, y) in pixels {
        let e = by_column.entry(x).or_default();
        e.0 += y as f64;
        e.1 += 1.0;
    }
    by_column.into_iter().map(|(x, (sum, count))| (x as f64, sum / count)).collect()
}

const FIRST_SERIES: [u8; 3] = [31, 119, 180];
const SEPARATRIX: [u8; 3] = [178, 24, 43];
const LEVEL_SET: [u8; 3] = [170, 178, 190];

#[test]
fn a_straight_line_is_drawn_straight_and_rising() {
    let dir = temp_dir("line");
    let file = dir.join("line.png");
    let reports = run(&format!("{PENDULUM}simulate 2\nplot 2*t to \"{}\"\n", file.display())).expect("runs");
    assert_eq!(written(&reports)[0].0, file.display().to_string());
    let img = decode_png(&file);
    assert_eq!(img.dimensions(), (800, 560));
    let means = column_means(&pixels_of(&img, FIRST_SERIES));
    let (c0, c1) = (means[0].0, means[means.len() - 1].0);
    assert!(c1 - c0 > 600.0, "the line spans most of the width: columns {c0}..{c1}");
    // Least squares row = a + b·column: every column's mean row within 1.5 px of the fit.
    let n = means.len() as f64;
    let (sx, sy) = means.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sxy: f64 = means.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = means.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let b = sxy / sxx;
    let worst = means.iter().map(|p| (p.1 - (my + b * (p.0 - mx))).abs()).fold(0.0, f64::max);
    assert!(worst < 1.5, "largest deviation from a straight line: {worst} px");
    assert!(b < -0.3, "the line rises to the right (slope {b} rows per column)");
}

#[test]
fn a_cosine_is_drawn_where_the_data_says() {
    // x(t) = cos(t) for a unit oscillator started at x = 1 at rest; two periods.
    let src = "param k = 1\ncoord x\nT = 1/2*x'^2\nV = 1/2*k*x^2\ninit x = 1\nsimulate 4*pi\n";
    let dir = temp_dir("cosine");
    let file = dir.join("x.png");
    run(&format!("{src}plot x to \"{}\"\n", file.display())).expect("runs");
    let img = decode_png(&file);
    let means = column_means(&pixels_of(&img, FIRST_SERIES));
    let (c0, c1) = (means[0].0, means[means.len() - 1].0);
    let (top, bottom) = means.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    // Calibrate the axes from the curve's own extent: column c0 is t = 0, c1 is t = 4π;
    // the top row is x = 1, the bottom row x = -1.
    let t_end = 4.0 * std::f64::consts::PI;
    let mut checked = 0;
    for &(c, row) in &means {
        let t = (c - c0) / (c1 - c0) * t_end;
        let x = 1.0 - 2.0 * (row - top) / (bottom - top);
        // Allow 1.5 px of error in either direction: 1.5 px of height, plus the
        // change of the curve over 1.5 columns where it is steep.
        let per_column = t_end / (c1 - c0);
        let tol = 1.5 * 2.0 / (bottom - top) + 1.5 * per_column * t.sin().abs();
        assert!((x - t.cos()).abs() < tol, "t = {t:.3}: drawn at x = {x:.4}, data cos(t) = {:.4}", t.cos());
        checked += 1;
    }
    assert!(checked > 600, "{checked} columns checked");
}

#[test]
fn svg_plots_are_vector_files_with_a_legend() {
    let dir = temp_dir("svg");
    let file = dir.join("both.svg");
    let reports = run(&format!("{PENDULUM}simulate 3\nplot theta, theta' to \"{}\"\n", file.display())).expect("runs");
    assert!(written(&reports)[0].1.contains("theta, theta'"), "{:?}", written(&reports));
    let text = std::fs::read_to_string(&file).expect("the SVG exists");
    assert!(text.starts_with("<svg"), "{}", &text[..60.min(text.len())]);
    assert!(text.contains("width=\"800\" height=\"560\""));
    // Two data curves (and their two legend samples) in the first two palette colours.
    assert!(text.matches("stroke=\"#1F77B4\"").count() >= 2, "first series and its legend sample");
    assert!(text.matches("stroke=\"#FF7F0E\"").count() >= 2, "second series and its legend sample");
    assert!(text.contains("<polyline"));
    // Text is kept as text: the legend names both series.
    assert!(text.contains(">\ntheta&apos;\n<"), "legend entry (SVG escapes the prime)");
    assert!(text.matches("<text").count() > 10, "caption, axis labels, ticks and legend");
}

#[test]
fn paths_of_points_and_energies_are_plotted_from_lets_and_accelerations() {
    let dir = temp_dir("lets");
    let path = dir.join("path.png");
    let energy = dir.join("energy.png");
    let accel = dir.join("acc.png");
    let reports = run(&format!(
        "{DOUBLE_PENDULUM}simulate 3\nplot r2.y vs r2.x to \"{}\"\nplot T + V, T, V to \"{}\"\nplot theta1'' to \"{}\"\n",
        path.display(),
        energy.display(),
        accel.display()
    ))
    .expect("runs");
    assert_eq!(written(&reports).len(), 3);
    for file in [&path, &energy, &accel] {
        let img = decode_png(file);
        assert_eq!(img.dimensions(), (800, 560));
        assert!(pixels_of(&img, FIRST_SERIES).len() > 1000, "{} has a drawn curve", file.display());
    }
    // T + V is conserved: its curve (the first series) is one horizontal line,
    // apart from the legend sample in the top right corner.
    let img = decode_png(&energy);
    let rows: Vec<u32> = pixels_of(&img, FIRST_SERIES).into_iter().filter(|&(x, _)| x < 600).map(|(_, y)| y).collect();
    let (lo, hi) = (rows.iter().min().copied().unwrap_or(0), rows.iter().max().copied().unwrap_or(0));
    assert!(hi - lo <= 2, "the energy is drawn flat: rows {lo}..{hi}");
}

#[test]
fn phase_portraits_of_the_pendulum() {
    let dir = temp_dir("phase");
    let plain = dir.join("phase.png");
    let grid = dir.join("grid.png");
    let reports = run(&format!(
        "{PENDULUM}simulate 3\nplot phase theta to \"{}\"\nplot phase theta grid to \"{}\"\n",
        plain.display(),
        grid.display()
    ))
    .expect("runs");
    let wrote = written(&reports);
    // h(θ, 0) = −mgl cos θ over (−1.15π, 1.15π): a minimum at 0, maxima at ±π, one separatrix level.
    assert_eq!(wrote[1].1, "level sets of h, 1 separatrix level, 3 equilibria");
    // The small-amplitude orbit is a closed curve: most columns it covers are crossed twice.
    let img = decode_png(&plain);
    let pixels = pixels_of(&img, FIRST_SERIES);
    let mut columns: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for (x, y) in pixels {
        columns.entry(x).or_default().push(y);
    }
    let crossed_twice =
        columns.values().filter(|rows| rows.iter().max().unwrap_or(&0) - rows.iter().min().unwrap_or(&0) > 20).count();
    assert!(crossed_twice as f64 > 0.9 * columns.len() as f64, "{crossed_twice} of {} columns", columns.len());
    // The separatrix reaches θ' = ±2√(g/l) and the window ±1.25 times that, so the
    // separatrix spans 1/1.25 of the height the level sets fill (left of the legend).
    let img = decode_png(&grid);
    let extent = |colour| {
        let rows: Vec<u32> = pixels_of(&img, colour).into_iter().filter(|&(x, _)| x < 600).map(|(_, y)| y).collect();
        let (lo, hi) = (rows.iter().min().copied().unwrap_or(0), rows.iter().max().copied().unwrap_or(0));
        f64::from(hi - lo)
    };
    let ratio = extent(SEPARATRIX) / extent(LEVEL_SET);
    assert!((ratio - 0.8).abs() < 0.02, "separatrix height / window height = {ratio}");
}

#[test]
fn a_phase_window_shows_what_lies_in_it() {
    let dir = temp_dir("phase_window");
    let wide = dir.join("wide.png");
    let right = dir.join("right.png");
    let reports = run(&format!(
        "{PENDULUM}simulate 3\nplot phase theta from -7 to 7 grid to \"{}\"\nplot phase theta from 1 to 4 grid to \"{}\"\n",
        wide.display(),
        right.display()
    ))
    .expect("runs");
    let wrote = written(&reports);
    // Over −7 < θ < 7 the maxima at ±π and the minima at 0 and ±2π: 5 equilibria.
    assert_eq!(wrote[0].1, "level sets of h, 1 separatrix level, 5 equilibria");
    // Over 1 < θ < 4 only the top at π.
    assert_eq!(wrote[1].1, "level sets of h, 1 separatrix level, 1 equilibrium");
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nplot phase theta from 2 to 1\n"));
    assert!(text.contains("from 2 to 1") || text.contains("empty"), "{text}");
}

#[test]
fn phase_grid_of_a_damped_oscillator_is_a_family_of_trajectories() {
    let dir = temp_dir("damped");
    let file = dir.join("damped.png");
    let src = "coord x\nT = 1/2*x'^2\nV = 2*x^2\ndissipation 1/5*x'^2\ninit x = 1\nsimulate 10\n";
    let reports = run(&format!("{src}plot phase x grid to \"{}\"\n", file.display())).expect("runs");
    assert_eq!(written(&reports)[0].1, "phase portrait of x with 8 nearby trajectories");
    let img = decode_png(&file);
    assert!(pixels_of(&img, LEVEL_SET).len() > 2000, "the family is drawn");
}

#[test]
fn potentials_mark_their_stationary_points() {
    let dir = temp_dir("potential");
    let pendulum = dir.join("v.png");
    let well = dir.join("well.svg");
    let reports = run(&format!("{PENDULUM}plot potential theta to \"{}\"\n", pendulum.display())).expect("runs");
    assert_eq!(written(&reports)[0].1, "V along theta; stable at theta = 0; unstable at theta = -3.142, 3.142");
    assert_eq!(decode_png(&pendulum).dimensions(), (800, 560));
    // A double well V = (x² − 1)², other coordinates held: minima at ±1, a maximum at 0.
    let src = "coord x, y\nT = 1/2*(x'^2 + y'^2)\nV = (x^2 - 1)^2 + y^2\ninit y = 0.5\n";
    let reports = run(&format!("{src}plot potential x from -2 to 2 to \"{}\"\n", well.display())).expect("runs");
    assert_eq!(written(&reports)[0].1, "V along x; stable at x = -1, 1; unstable at x = 0");
    let text = std::fs::read_to_string(&well).expect("the SVG exists");
    assert!(text.contains("unstable (x = 0)") && text.contains("stable (x = -1)"), "labels are drawn");
    assert!(text.contains("V along x (y = 0.5 held)"), "the title says what is held");
}

/// A particle of mass m = 2 in V = −k/r, k = 3, started at r = 1 with
/// φ' = 1.2: p_φ = m r² φ' = 2.4, and the circular orbit is at r₀ = p²/(m k).
const KEPLER: &str = "use \"stdlib/coords\"
param m = 2, k = 3
coord r, phi: angle
particle planet mass m at polar(r, phi)
V = -k/r
init r = 1, phi' = 1.2
equilibria
";

/// The steady motions an `equilibria` command reported: (q, stable).
fn steady_motions(reports: &[Report]) -> Vec<(Vec<f64>, bool)> {
    let Some(Report::Equilibria(report)) = reports.iter().find(|r| matches!(r, Report::Equilibria(_))) else {
        panic!("the script runs `equilibria`");
    };
    report
        .points
        .iter()
        .map(|row| (row.point.q.clone(), row.point.stability == mech::analysis::Stability::Stable))
        .collect()
}

#[test]
fn effective_potentials_have_their_minimum_at_the_circular_orbit() {
    use mech::analysis::StationaryKind;
    let (m, k) = (2.0, 3.0);
    let (mut session, reports) = crate::support::session_after(KEPLER);
    let curve = potential(&mut session, "r", Some((0.0, 3.0)), &[]).expect("V_eff along r");
    assert!(curve.effective() && curve.kind.symbol() == "V_eff", "{curve:?}");
    assert_eq!(curve.momenta.len(), 1);
    let (name, p) = (&curve.momenta[0].0, curve.momenta[0].1);
    assert_eq!(name, "phi");
    assert!((p - 2.4).abs() < 1e-12, "p_phi held at its initial value, got {p}");
    // One stationary point: the stable minimum at r₀ = p²/(m k), V_eff = −m k²/(2 p²).
    let r0 = p * p / (m * k);
    assert_eq!(curve.stationary.len(), 1, "{:?}", curve.stationary);
    let s = curve.stationary[0];
    assert_eq!(s.kind, StationaryKind::Minimum);
    assert!((s.q - r0).abs() < 1e-9 * r0, "minimum at r = {}, closed form {r0}", s.q);
    assert!((s.value + m * k * k / (2.0 * p * p)).abs() < 1e-9, "V_eff(r0) = {}", s.value);
    // It is the circular orbit `equilibria` found.
    let steady = steady_motions(&reports);
    assert_eq!(steady.len(), 1);
    assert!((steady[0].0[0] - s.q).abs() < 1e-6 && steady[0].1, "{steady:?} vs {}", s.q);
    // The curve is V − the centrifugal barrier p²/(2 m r²); r = 0 (M_φφ = 0) is left out, never NaN.
    let points: Vec<(f64, f64)> = curve.pieces.iter().flatten().copied().collect();
    assert_eq!(points.len(), 800, "every sample but r = 0");
    for &(r, v) in &points {
        let expected = -k / r + p * p / (2.0 * m * r * r);
        assert!(
            r > 0.0 && (v - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "V_eff({r}) = {v}, expected {expected}"
        );
    }
    // A momentum given moves the orbit; with p = 0 V_eff is V, which has no stationary point.
    let held = potential(&mut session, "r", Some((0.2, 5.0)), &[("phi".into(), 3.0)]).expect("p_phi = 3");
    assert_eq!(held.stationary.len(), 1);
    assert!((held.stationary[0].q - 9.0 / (m * k)).abs() < 1e-9, "{:?}", held.stationary);
    let free = potential(&mut session, "r", Some((0.2, 5.0)), &[("phi".into(), 0.0)]).expect("p_phi = 0");
    assert!(free.stationary.is_empty(), "{:?}", free.stationary);
    assert!(free.pieces.iter().flatten().all(|&(r, v)| (v + k / r).abs() < 1e-12 * (k / r)), "V_eff = V at p = 0");
    // The plot draws and labels it.
    let dir = temp_dir("effective");
    let (svg, png) = (dir.join("veff.svg"), dir.join("veff.png"));
    let script = format!(
        "{KEPLER}plot potential r from 0 to 3 to \"{}\"\nplot potential r from 0.2 to 5, p_phi = 3 to \"{}\"\n",
        svg.display(),
        png.display()
    );
    let files = written(&run(&script).expect("runs"));
    assert_eq!(files[0].1, "V_eff along r with p_phi = 2.4; stable at r = 0.96");
    assert_eq!(files[1].1, "V_eff along r with p_phi = 3; stable at r = 1.5");
    let text = std::fs::read_to_string(&svg).expect("the SVG exists");
    assert!(text.contains("effective potential V_eff along r (p_phi = 2.4 held)"), "the title names p_phi");
    assert!(text.contains("stable (r = 0.96)") && !text.contains("NaN"), "the minimum is labelled");
    assert_eq!(decode_png(&png).dimensions(), (800, 560));
}

#[test]
fn effective_potentials_find_the_conical_pendulum_and_skip_the_poles() {
    use mech::analysis::StationaryKind;
    // Started on the cone θ₀ = 60° with φ'² = g/(l cos θ₀); sin θ vanishes at 0 and ±π inside the range.
    let src = "param m = 1, l = 1, g = 9.81
coord theta: angle, phi: angle
particle bob mass m at l*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
gravity (0, 0, -g)
init theta = pi/3, phi' = sqrt(2*g/l)
equilibria
";
    let (mut session, reports) = crate::support::session_after(src);
    let curve = potential(&mut session, "theta", None, &[]).expect("V_eff along theta");
    let theta0 = std::f64::consts::FRAC_PI_3;
    let found: Vec<(f64, StationaryKind)> = curve.stationary.iter().map(|s| (s.q, s.kind)).collect();
    assert_eq!(found.len(), 2, "the cone at ±60°, no point at the poles: {found:?}");
    for (&(q, kind), expected) in found.iter().zip([-theta0, theta0]) {
        assert!((q - expected).abs() < 1e-9 && kind == StationaryKind::Minimum, "{found:?}");
    }
    for (q, stable) in steady_motions(&reports) {
        assert!(stable && found.iter().any(|f| (f.0 - q[0]).abs() < 1e-6), "steady motion at {q:?} not in {found:?}");
    }
    assert!(curve.pieces.iter().flatten().all(|p| p.1.is_finite()));
    // With p_φ = 0 the reduced system is the plane pendulum.
    let plane = potential(&mut session, "theta", None, &[("phi".into(), 0.0)]).expect("p_phi = 0");
    let kinds: Vec<(f64, StationaryKind)> = plane.stationary.iter().map(|s| (s.q, s.kind)).collect();
    let pi = std::f64::consts::PI;
    let expected = [(-pi, StationaryKind::Maximum), (0.0, StationaryKind::Minimum), (pi, StationaryKind::Maximum)];
    assert_eq!(kinds.len(), 3, "{kinds:?}");
    for ((q, kind), (q_e, kind_e)) in kinds.iter().zip(expected) {
        assert!((q - q_e).abs() < 1e-9 && *kind == kind_e, "{kinds:?}");
    }
}

#[test]
fn effective_potentials_hold_the_other_coordinates_and_need_no_t_and_v() {
    // In 3-D with θ held at 1 the barrier is p²/(2 m r² sin²θ): r₀ = p²/(m k sin²θ).
    let src = "param m = 1.5, k = 2
coord r, theta: angle, phi: angle
particle p mass m at r*(sin(theta)*cos(phi), sin(theta)*sin(phi), cos(theta))
V = -k/r
init r = 1, theta = 1, phi' = 1
";
    let (mut session, _) = crate::support::session_after(src);
    let curve = potential(&mut session, "r", Some((0.1, 3.0)), &[]).expect("V_eff along r");
    let (m, k, s2) = (1.5, 2.0, 1f64.sin().powi(2));
    let p = m * s2;
    assert_eq!(curve.held, vec![("theta".to_string(), 1.0)]);
    assert!((curve.momenta[0].1 - p).abs() < 1e-12);
    let r0 = p * p / (m * k * s2);
    assert!(
        curve.stationary.len() == 1 && (curve.stationary[0].q - r0).abs() < 1e-9,
        "{:?}, r0 = {r0}",
        curve.stationary
    );
    let (_, text) = errors(&format!("{src}plot potential theta, p_phi = 1, p_r = 2\n"));
    assert!(text.contains("`p_r` is not the momentum of a cyclic coordinate") && text.contains("`p_phi`"), "{text}");
    let (_, text) = errors(&format!("{src}plot potential phi\n"));
    assert!(text.contains("`phi` is cyclic") && text.contains("bad.mech:6:16"), "{text}");
    // A Lagrangian given directly goes through the same reduction.
    let src = "param m = 2, k = 3\ncoord r, phi: angle\nL = 1/2*m*(r'^2 + r^2*phi'^2) + k/r\ninit r = 1, phi' = 1.2\n";
    let (mut session, _) = crate::support::session_after(src);
    let curve = potential(&mut session, "r", None, &[]).expect("V_eff from L");
    assert!(curve.stationary.len() == 1 && (curve.stationary[0].q - 0.96).abs() < 1e-9, "{:?}", curve.stationary);
}

#[test]
fn mode_panels_are_drawn_one_per_mode() {
    use mech::analysis::{MechanicalSystem, normal_modes};
    use mech::plot::{ModePanel, write_modes};
    // The double pendulum linearized at rest: M = [[2, 1], [1, 1]], K = diag(2g, g).
    struct Linear;
    impl MechanicalSystem for Linear {
        fn n_coords(&self) -> usize {
            2
        }
        fn is_angle(&self, _: usize) -> bool {
            true
        }
        fn mass_matrix(&mut self, _: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[2.0, 1.0, 1.0, 1.0]);
        }
        fn forcing(&mut self, q: &[f64], _: &[f64], out: &mut [f64]) {
            out[0] = -2.0 * 9.81 * q[0];
            out[1] = -9.81 * q[1];
        }
        fn forcing_jacobians(&mut self, _: &[f64], _: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
            dfdq.copy_from_slice(&[-2.0 * 9.81, 0.0, 0.0, -9.81]);
            dfdqd.fill(0.0);
        }
        fn scale(&self, _: usize) -> f64 {
            1.0
        }
    }
    let modes = normal_modes(&mut Linear, &[0.0, 0.0]).expect("modes");
    let panels: Vec<ModePanel> =
        modes.modes.iter().map(|m| ModePanel { omega: m.omega, shape: m.shape.clone() }).collect();
    let omega = |s: f64| (9.81 * (2.0 + s * 2f64.sqrt())).sqrt();
    assert!((panels[0].omega - omega(-1.0)).abs() < 1e-9 && (panels[1].omega - omega(1.0)).abs() < 1e-9);
    let dir = temp_dir("modes");
    let file = dir.join("modes.png");
    let names = vec!["theta1".to_string(), "theta2".to_string()];
    write_modes("normal modes", &names, &panels, &file).expect("written");
    let img = decode_png(&file);
    assert_eq!(img.dimensions(), (840, 390), "two panels side by side under a title");
    // Mode 1 swings both bobs the same way (two bars up); mode 2 in opposition (one bar down, red).
    let down = pixels_of(&img, SEPARATRIX);
    assert!(down.len() > 500 && down.iter().all(|&(x, _)| x >= 420), "the only negative bar is in panel 2");
    let up = pixels_of(&img, FIRST_SERIES);
    assert!(up.iter().any(|&(x, _)| x < 420) && up.iter().any(|&(x, _)| x >= 420), "positive bars in both panels");
    // Through the session: the SVG names the equilibrium and titles each panel with its frequency.
    let svg = dir.join("modes.svg");
    let session = mech::session::Session::new(mech::session::Mode::Script);
    let report = session.write_mode_shapes(&modes, &names, &svg.display().to_string()).expect("written");
    assert_eq!(mech::session::output::text::render(&report), format!("wrote {} (2 mode shapes)\n", svg.display()));
    let text = std::fs::read_to_string(&svg).expect("the SVG exists");
    assert!(text.contains("normal modes about theta1 = 0, theta2 = 0"), "title");
    assert!(text.contains("mode 1: ω = 2.397 rad/s") && text.contains("mode 2: ω = 5.787 rad/s"), "panel titles");
}

/// The frames of a GIF composed onto a white canvas, with their delays.
fn gif_frames(path: &PathBuf) -> ((usize, usize), Vec<(Vec<u8>, u16)>) {
    let bytes = std::fs::read(path).expect("the GIF exists");
    assert_eq!(&bytes[..6], b"GIF89a", "GIF signature");
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(&bytes[..]).expect("decodes");
    let (w, h) = (decoder.width() as usize, decoder.height() as usize);
    let mut canvas = vec![255u8; w * h * 4];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().expect("a frame") {
        let (fw, left, top) = (frame.width as usize, frame.left as usize, frame.top as usize);
        for y in 0..frame.height as usize {
            for x in 0..fw {
                let s = (y * fw + x) * 4;
                let t = ((y + top) * w + x + left) * 4;
                canvas[t..t + 4].copy_from_slice(&frame.buffer[s..s + 4]);
            }
        }
        frames.push((canvas.clone(), frame.delay));
    }
    ((w, h), frames)
}

/// The centroid (column, row) of the pixels of exactly one colour in an RGBA frame.
fn centroid(rgba: &[u8], w: usize, colour: [u8; 3]) -> (f64, f64) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (i, p) in rgba.chunks_exact(4).enumerate() {
        if p[..3] == colour {
            sx += (i % w) as f64;
            sy += (i / w) as f64;
            n += 1.0;
        }
    }
    assert!(n > 100.0, "a disc of colour {colour:?} is drawn ({n} pixels)");
    (sx / n, sy / n)
}

#[test]
fn animations_draw_the_chain_at_the_simulated_angles() {
    let dir = temp_dir("animate");
    let file = dir.join("dp.gif");
    let reports = run(&format!("{DOUBLE_PENDULUM}simulate 1\nanimate \"{}\" fps 10\n", file.display())).expect("runs");
    let Some(Report::Simulation(sim)) = reports.first() else { panic!("a simulation report first") };
    let theta2_end = sim.state.iter().find(|(n, _)| n == "theta2").map(|s| s.1).expect("theta2");
    assert_eq!(written(&reports)[0].1, "animation, 11 frames at 10 fps, t = 0 to 1 s");
    let ((w, h), frames) = gif_frames(&file);
    assert_eq!(w, 600);
    assert!((300..=800).contains(&h), "height {h}");
    assert_eq!(frames.len(), 11);
    assert!(frames.iter().all(|f| f.1 == 10), "10 hundredths of a second per frame");
    // Bob 1 is blue, bob 2 orange; the axes have equal scales, so the rod between
    // them makes the angle θ2 with the downward vertical, and keeps its length.
    let (blue, orange) = ([0, 102, 204], [255, 102, 0]);
    let rod = |frame: &[u8]| {
        let (a, b) = (centroid(frame, w, blue), centroid(frame, w, orange));
        let (dx, down) = (b.0 - a.0, b.1 - a.1);
        (dx.atan2(down), dx.hypot(down))
    };
    let (angle0, length0) = rod(&frames[0].0);
    let (angle1, length1) = rod(&frames[10].0);
    assert!((angle0 - 0.5).abs() < 0.03, "θ2(0) drawn as {angle0}");
    assert!((angle1 - theta2_end).abs() < 0.03, "θ2(1) drawn as {angle1}, simulated {theta2_end}");
    assert!((length0 - length1).abs() < 1.5 && length0 > 60.0, "the rod is {length0} px, then {length1} px");
}

#[test]
fn undefined_expressions_and_missing_trajectories_are_located_errors() {
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nplot log(-1 - theta^2)\n"));
    assert!(text.contains("this expression is undefined on the trajectory at t = 0"), "{text}");
    assert!(text.contains("bad.mech:7:6"), "points at the expression: {text}");
    let (_, text) = errors(&format!("{PENDULUM}plot theta\n"));
    assert!(text.contains("there is no trajectory to plot yet") && text.contains("simulate"), "{text}");
    let (_, text) = errors(&format!("{DOUBLE_PENDULUM}simulate 1\nplot r2\n"));
    assert!(text.contains("must be a scalar") && text.contains("r.y vs r.x"), "{text}");
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nplot theta to \"out.jpg\"\n"));
    assert!(text.contains("`.png` or `.svg`") && text.contains("bad.mech:7:15"), "{text}");
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nplot phase phi\n"));
    assert!(text.contains("`phi` is not a coordinate") && text.contains("`theta`"), "{text}");
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nanimate \"a.gif\" duration 5\n"));
    assert!(text.contains("the last run covers only 1 s"), "{text}");
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nanimate \"a.png\"\n"));
    assert!(text.contains("GIF"), "{text}");
    let missing = std::env::temp_dir().join("mech-no-such-folder").join("x.png");
    let (_, text) = errors(&format!("{PENDULUM}simulate 1\nplot theta to \"{}\"\n", missing.display()));
    assert!(text.contains("does not exist"), "{text}");
}

#[test]
fn default_file_names_are_numbered_and_printed() {
    let dir = temp_dir("defaults");
    let script = dir.join("p.mech");
    std::fs::write(
        &script,
        format!("{PENDULUM}simulate 1\nplot theta\nplot theta'\nplot phase theta\nplot potential theta\n"),
    )
    .expect("script");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech"))
        .arg("run")
        .arg(&script)
        .current_dir(&dir.0)
        .env("NO_COLOR", "1")
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    for name in ["plot1.png", "plot2.png", "phase_theta.png", "potential_theta.png"] {
        assert!(stdout.contains(&format!("wrote {name} (")), "{name} is reported: {stdout}");
        assert!(dir.join(name).is_file(), "{name} is written in the working folder");
    }
}

#[test]
fn the_scripts_in_docs_plot_md_run_and_print_what_they_claim() {
    let text = std::fs::read_to_string("docs/plot.md").expect("docs/plot.md");
    let mut blocks: Vec<String> = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```text") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.extend(current.take()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            (None, _) => {}
        }
    }
    assert!(blocks.len() >= 5, "{} scripts found", blocks.len());
    let dir = temp_dir("docs");
    for (k, block) in blocks.iter().enumerate() {
        let script = dir.join(&format!("doc{k}.mech"));
        std::fs::write(&script, block).expect("script");
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech"))
            .arg("run")
            .arg(&script)
            .current_dir(&dir.0)
            .env("NO_COLOR", "1")
            .output()
            .expect("runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{block}\n{stdout}{}", String::from_utf8_lossy(&out.stderr));
        // A comment `# wrote …` is what the command prints.
        for claim in block.lines().filter_map(|l| l.split_once("# wrote ").map(|(_, c)| c.trim())) {
            assert!(
                stdout.contains(&format!("wrote {claim}")),
                "the docs claim `wrote {claim}`, mech printed:\n{stdout}"
            );
        }
        assert!(stdout.contains("wrote "), "block {k} writes a file:\n{stdout}");
    }
}

#[test]
fn plot_modes_draws_the_normal_modes_of_the_model() {
    let dir = std::env::temp_dir().join(format!("mech-plot-modes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("modes.png");
    let reports = super::support::run(&format!(
        "param m = 1, l = 1, g = 9.81
         coord theta1: angle, theta2: angle
         let r1 = l*(sin(theta1), -cos(theta1))
         particle a mass m at r1
         particle b mass m at r1 + l*(sin(theta2), -cos(theta2))
         gravity (0, -g)
         plot modes to \"{}\"",
        file.display()
    ))
    .expect("plot modes runs");
    assert!(matches!(reports.last(), Some(mech::session::Report::Wrote { .. })));
    let bytes = std::fs::read(&file).expect("written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let img = image::load_from_memory(&bytes).expect("decodes");
    assert!(img.width() >= 400 && img.height() >= 200);
}

#[test]
fn the_potential_of_a_bead_on_a_spinning_hoop_includes_the_centrifugal_part_and_has_its_equilibria() {
    use mech::analysis::StationaryKind;
    let (a, w, g) = (1.0_f64, 4.0_f64, 9.81_f64);
    let src = "param m = 1, a = 1, w = 4, g = 9.81
coord theta: angle
let phi = w*t
particle bead mass m at a*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
gravity (0, 0, -g)
init theta = 0.1
";
    let (mut session, _) = crate::support::session_after(src);
    let curve = potential(&mut session, "theta", Some((-3.0, 3.0)), &[]).expect("V - T0 along theta");
    assert_eq!(curve.kind.symbol(), "V − T₀", "{curve:?}");
    // V − T₀ = −m g a cos θ − ½ m a² w² sin² θ.
    for &(theta, v) in curve.pieces.iter().flatten() {
        let expected = -g * a * theta.cos() - 0.5 * a * a * w * w * theta.sin().powi(2);
        assert!((v - expected).abs() < 1e-12, "at {theta}: {v} vs {expected}");
    }
    // Above w² = g/a the bottom is a maximum and the bead rides at cos θ0 = g/(a w²).
    let theta0 = (g / (a * w * w)).acos();
    let found: Vec<(f64, StationaryKind)> = curve.stationary.iter().map(|s| (s.q, s.kind)).collect();
    let expected =
        [(-theta0, StationaryKind::Minimum), (0.0, StationaryKind::Maximum), (theta0, StationaryKind::Minimum)];
    assert_eq!(found.len(), 3, "{found:?}");
    for ((q, kind), (eq, ekind)) in found.iter().zip(expected) {
        assert!((q - eq).abs() < 1e-9 && *kind == ekind, "{found:?}");
    }
}

/// The potential along `coordinate` as `plot potential` draws it, with
/// held momenta by cyclic coordinate name.
fn potential(
    session: &mut mech::session::Session,
    coordinate: &str,
    range: Option<(f64, f64)>,
    momenta: &[(String, f64)],
) -> Result<mech::engine::PotentialCurve, mech::Error> {
    let settings = mech::engine::PotentialSettings { coordinate: coordinate.into(), range, momenta: momenta.to_vec() };
    session.engine_mut().potential(&settings)
}

/// A planet (r, φ, with p_φ conserved) beside an independent oscillator z.
const PLANET_AND_SPRING: &str = "param mu = 1\ncoord r in 0..inf, phi: angle, z\n\
     L = 1/2*(r'^2 + r^2*phi'^2 + z'^2) + mu/r - 1/2*z^2\ninit r = 1, phi' = 1.2, z = 0.3\nsimulate 20\n";

#[test]
fn phase_portraits_with_a_cyclic_coordinate_hold_its_momentum_at_its_init_value() {
    // Only r and φ: the portrait of r is the level sets of the reduced energy
    // E = r'²/2 + p²/2r² − μ/r at p = 1.2, with its one well at r = p²/μ.
    let src = "param mu = 1\ncoord r in 0..inf, phi: angle\nL = 1/2*(r'^2 + r^2*phi'^2) + mu/r\n\
               init r = 1, phi' = 1.2\nsimulate 20\n";
    let (mut session, _) = super::support::session_after(src);
    let engine = session.engine_mut();
    let samples = engine.samples(200, 2000).expect("samples");
    let path: Vec<(f64, f64)> = (0..samples.len()).map(|k| (samples.state(k)[0], samples.state(k)[2])).collect();
    let portrait = engine
        .energy_portrait(0, &path, None, PhaseAxis::Velocity)
        .expect("draws")
        .expect("a reduced one-coordinate system");
    assert_eq!(portrait.momenta, vec![("phi".to_string(), 1.2)]);
    assert_eq!(portrait.equilibria.len(), 1, "{:?}", portrait.equilibria);
    let (r0, _, unstable) = portrait.equilibria[0];
    assert!(!unstable && (r0 - 1.44).abs() < 1e-6, "the circular orbit at r = 1.44: {r0}");
    let energy = |(r, v): (f64, f64)| 0.5 * v * v + 1.44 / (2.0 * r * r) - 1.0 / r;
    // Every level set drawn is a level of that energy.
    for curve in portrait.levels.iter().take(5) {
        let (lo, hi) =
            curve.iter().map(|&p| energy(p)).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| (a.min(e), b.max(e)));
        assert!(hi - lo < 2e-3 * (1.0 + lo.abs()), "one level per curve: {lo}..{hi}");
    }
    // With a second, non-cyclic coordinate the nearby trajectories run in the
    // reduced system too: each keeps the run's p_φ, so E is conserved along it.
    let (mut session, _) = super::support::session_after(PLANET_AND_SPRING);
    let engine = session.engine_mut();
    let samples = engine.samples(200, 2000).expect("samples");
    let family = engine.nearby_trajectories(0, &samples, 8, PhaseAxis::Velocity, &mut mech::NoMonitor).expect("runs");
    assert_eq!(family.len(), 8);
    for path in &family {
        let (lo, hi) =
            path.iter().map(|&p| energy(p)).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| (a.min(e), b.max(e)));
        assert!(hi - lo < 1e-6, "E is conserved along a nearby trajectory: {lo}..{hi}");
    }
}

#[test]
fn a_path_in_space_is_drawn_to_scale() {
    // A circle x² + y² = 1 (a free particle on a spring of natural length 0
    // would do; here the circular orbit of a unit harmonic well): equal
    // units make it as wide as it is tall, in pixels.
    let dir = temp_dir("aspect");
    let circle = dir.join("circle.png");
    let stretched = dir.join("stretched.png");
    let src = "coord x, y\nparticle p mass 1 at (x, y)\nV = 1/2*(x^2 + y^2)\ninit x = 1, y' = 1\nsimulate 6.3\n";
    let explicit = dir.join("explicit.png");
    run(&format!(
        "{src}plot y vs x to \"{}\"\nplot 3*y vs x to \"{}\"\nplot 3*y vs 3*x aspect equal to \"{}\"\n",
        circle.display(),
        stretched.display(),
        explicit.display()
    ))
    .expect("runs");
    let extent = |file: &PathBuf| {
        let pixels = pixels_of(&decode_png(file), FIRST_SERIES);
        let (x0, x1) = pixels.iter().fold((u32::MAX, 0), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = pixels.iter().fold((u32::MAX, 0), |(a, b), p| (a.min(p.1), b.max(p.1)));
        ((x1 - x0) as f64, (y1 - y0) as f64)
    };
    let (w, h) = extent(&circle);
    assert!((w / h - 1.0).abs() < 0.03, "the circle is round: {w} × {h} px");
    // 3*y is not a position as written: the axes are fitted separately.
    let (w, h) = extent(&stretched);
    assert!(w / h > 1.2, "fitted to the figure: {w} × {h} px");
    let (w, h) = extent(&explicit);
    assert!((w / h - 1.0).abs() < 0.03, "`aspect equal` asked for: {w} × {h} px");
}

#[test]
fn png_curves_are_anti_aliased() {
    let dir = temp_dir("antialias");
    let file = dir.join("cos.png");
    let src = "coord x\nT = 1/2*x'^2\nV = 1/2*x^2\ninit x = 1\nsimulate 6.3\n";
    run(&format!("{src}plot x to \"{}\"\n", file.display())).expect("runs");
    let img = decode_png(&file);
    // Pixels part-covered by the curve are blends of its colour and white.
    let blends = img
        .pixels()
        .filter(|p| {
            let w = 255.0 - f64::from(p.0[2]);
            let c = 255.0 - f64::from(FIRST_SERIES[2]);
            let a = w / c;
            a > 0.1 && a < 0.9 && is_colour(p.0, FIRST_SERIES, 25.0 * 2.0)
        })
        .count();
    assert!(blends > 300, "{blends} partly covered pixels");
}

#[test]
fn phase_portraits_against_the_momentum_map_every_curve_through_p() {
    // A pendulum of moment of inertia m l² = 2: p = 2 θ'.
    let src = "param m = 2, l = 1, g = 9.81\ncoord theta: angle\nL = 1/2*m*l^2*theta'^2 + m*g*l*cos(theta)\n\
               init theta = 1\nsimulate 5\n";
    let (mut session, _) = super::support::session_after(src);
    let engine = session.engine_mut();
    let samples = engine.samples(200, 2000).expect("samples");
    let path: Vec<(f64, f64)> = (0..samples.len()).map(|k| (samples.state(k)[0], samples.state(k)[1])).collect();
    let by_velocity = engine.energy_portrait(0, &path, None, PhaseAxis::Velocity).expect("draws").expect("1-D");
    let by_momentum = engine.energy_portrait(0, &path, None, PhaseAxis::Momentum).expect("draws").expect("1-D");
    for (a, b) in by_velocity.separatrices.iter().flatten().zip(by_momentum.separatrices.iter().flatten()) {
        assert_eq!(a.0, b.0);
        assert!((b.1 - 2.0 * a.1).abs() < 1e-12, "p = 2θ' on the separatrix: {a:?} {b:?}");
    }
    assert!((by_momentum.y_range.1 - 2.0 * by_velocity.y_range.1).abs() < 0.2 * by_momentum.y_range.1);
    let along = engine.momentum_along(0, &samples).expect("finite");
    for (k, p) in along.iter().enumerate() {
        assert!((p - 2.0 * samples.state(k)[1]).abs() < 1e-12);
    }
    let (_, text) = errors(&format!("{src}plot phase theta vs q"));
    assert!(text.contains("`p`") && text.contains(":6:21"), "the axis is located: {text}");
}
