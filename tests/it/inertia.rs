//! Inertia tensors and matrices (issue 16): every stdlib shape about its
//! centre, a corner and an edge against the textbook tables, rotations,
//! principal moments and axes of composite bodies with equal moments
//! grouped, a body with products of inertia (conservation and equivalence
//! with its principal form), and every bad input a located error.

use mech::analysis::principal::Symmetry;
use mech::session::Report;
use mech::session::report::{InertiaReport, PrincipalReport, PrintReport};

use super::support::{assert_close, errors, printed, run};

/// The script's constants: `inertia` and `principal` need no coordinates.
const MODEL: &str = "param M = 1.7, R = 0.3, h = 1.1, l = 0.9, a = 0.4, b = 0.7, c = 1.3, m = 0.6
";

/// The tensor of `inertia …` written after [`MODEL`].
fn inertia(expr: &str) -> InertiaReport {
    let reports = run(&format!("{MODEL}{expr}\n")).unwrap_or_else(|e| panic!("{expr}: {e}"));
    match reports.into_iter().last() {
        Some(Report::Inertia(r)) => r,
        other => panic!("{expr}: expected an inertia report, got {other:?}"),
    }
}

/// `principal EXPR` after [`MODEL`] and `lets`.
fn principal(lets: &str, expr: &str) -> PrincipalReport {
    let reports = run(&format!("{MODEL}{lets}\nprincipal {expr}\n")).unwrap_or_else(|e| panic!("{expr}: {e}"));
    match reports.into_iter().last() {
        Some(Report::Principal(r)) => r,
        other => panic!("{expr}: expected a principal report, got {other:?}"),
    }
}

fn assert_tensor(got: &[[f64; 3]; 3], expected: [[f64; 3]; 3], what: &str) {
    for i in 0..3 {
        for j in 0..3 {
            assert_close(got[i][j], expected[i][j], 1e-12, &format!("{what}: entry ({}, {})", i + 1, j + 1));
        }
    }
}

fn diag(x: f64, y: f64, z: f64) -> [[f64; 3]; 3] {
    [[x, 0.0, 0.0], [0.0, y, 0.0], [0.0, 0.0, z]]
}

const M: f64 = 1.7;
const R: f64 = 0.3;
const H: f64 = 1.1;
const L: f64 = 0.9;
const A: f64 = 0.4;
const B: f64 = 0.7;
const C: f64 = 1.3;

#[test]
fn every_stdlib_shape_about_its_centre_matches_the_textbook_table() {
    let cases = [
        ("rod mass M length l", diag(M * L * L / 12.0, M * L * L / 12.0, 0.0)),
        ("hoop mass M radius R", diag(M * R * R / 2.0, M * R * R / 2.0, M * R * R)),
        ("disk mass M radius R", diag(M * R * R / 4.0, M * R * R / 4.0, M * R * R / 2.0)),
        ("sphere mass M radius R", diag(0.4 * M * R * R, 0.4 * M * R * R, 0.4 * M * R * R)),
        ("shell mass M radius R", diag(2.0 / 3.0 * M * R * R, 2.0 / 3.0 * M * R * R, 2.0 / 3.0 * M * R * R)),
        ("cylinder mass M radius R height h", {
            let side = M * (3.0 * R * R + H * H) / 12.0;
            diag(side, side, M * R * R / 2.0)
        }),
        ("cone mass M radius R height h", {
            let side = 3.0 / 20.0 * M * R * R + 3.0 / 80.0 * M * H * H;
            diag(side, side, 0.3 * M * R * R)
        }),
        ("hemisphere mass M radius R", diag(83.0 / 320.0 * M * R * R, 83.0 / 320.0 * M * R * R, 0.4 * M * R * R)),
        (
            "cuboid mass M sides (a, b, c)",
            diag(M * (B * B + C * C) / 12.0, M * (A * A + C * C) / 12.0, M * (A * A + B * B) / 12.0),
        ),
        ("cube mass M size a", diag(M * A * A / 6.0, M * A * A / 6.0, M * A * A / 6.0)),
        ("plate mass M sides (a, b)", diag(M * B * B / 12.0, M * A * A / 12.0, M * (A * A + B * B) / 12.0)),
    ];
    for (shape, expected) in cases {
        let r = inertia(&format!("inertia {shape}"));
        assert_tensor(&r.tensor, expected, shape);
        assert_close(r.mass, M, 1e-15, shape);
        assert!(r.shift.iter().flatten().all(|&x| x == 0.0), "{shape}: no shift about the centre");
    }
}

#[test]
fn shapes_about_a_corner_an_end_and_an_edge_match_the_textbook_values() {
    let third = |x: f64| M * x / 3.0;
    let cases = [
        // A cube about a corner: 2Ma²/3 on the diagonal, −Ma²/4 off it.
        ("cube mass M size a about (a/2, a/2, a/2)", {
            let (d, o) = (2.0 * M * A * A / 3.0, -M * A * A / 4.0);
            [[d, o, o], [o, d, o], [o, o, d]]
        }),
        // A box about a corner: M(b² + c²)/3 …, products −Mab/4 ….
        ("cuboid mass M sides (a, b, c) about (a/2, b/2, c/2)", {
            let (xy, xz, yz) = (-M * A * B / 4.0, -M * A * C / 4.0, -M * B * C / 4.0);
            [[third(B * B + C * C), xy, xz], [xy, third(A * A + C * C), yz], [xz, yz, third(A * A + B * B)]]
        }),
        // A box about the midpoint of an edge along z: M(a² + b²)/3 about that edge.
        ("cuboid mass M sides (a, b, c) about (a/2, b/2, 0)", {
            let xy = -M * A * B / 4.0;
            [
                [M * B * B / 3.0 + M * C * C / 12.0, xy, 0.0],
                [xy, M * A * A / 3.0 + M * C * C / 12.0, 0.0],
                [0.0, 0.0, third(A * A + B * B)],
            ]
        }),
        // A rod about one end: Ml²/3.
        ("rod mass M length l about (0, 0, -l/2)", diag(M * L * L / 3.0, M * L * L / 3.0, 0.0)),
        // A plate about a corner: Mb²/3, Ma²/3, M(a² + b²)/3, product −Mab/4.
        ("plate mass M sides (a, b) about (a/2, b/2, 0)", {
            let xy = -M * A * B / 4.0;
            [[M * B * B / 3.0, xy, 0.0], [xy, M * A * A / 3.0, 0.0], [0.0, 0.0, third(A * A + B * B)]]
        }),
        // A disk about a point of its rim: MR²/4 along the tangent, 5MR²/4, 3MR²/2.
        ("disk mass M radius R about (R, 0, 0)", diag(M * R * R / 4.0, 1.25 * M * R * R, 1.5 * M * R * R)),
        // A hoop about a point of its rim: MR²/2, 3MR²/2, 2MR².
        ("hoop mass M radius R about (R, 0, 0)", diag(M * R * R / 2.0, 1.5 * M * R * R, 2.0 * M * R * R)),
        // A sphere and a shell about a point of their surface: 7MR²/5 and 5MR²/3.
        ("sphere mass M radius R about (0, 0, R)", diag(1.4 * M * R * R, 1.4 * M * R * R, 0.4 * M * R * R)),
        (
            "shell mass M radius R about (0, 0, R)",
            diag(5.0 / 3.0 * M * R * R, 5.0 / 3.0 * M * R * R, 2.0 / 3.0 * M * R * R),
        ),
        // A cylinder about the centre of an end face: M(R²/4 + h²/3).
        ("cylinder mass M radius R height h about (0, 0, -h/2)", {
            let side = M * (R * R / 4.0 + H * H / 3.0);
            diag(side, side, M * R * R / 2.0)
        }),
        // A cone about its apex: 3M(R²/4 + h²)/5; about its base: M(3R² + 2h²)/20.
        ("cone mass M radius R height h about (0, 0, 3*h/4)", {
            let side = 0.6 * M * (R * R / 4.0 + H * H);
            diag(side, side, 0.3 * M * R * R)
        }),
        ("cone mass M radius R height h about (0, 0, -h/4)", {
            let side = M * (3.0 * R * R + 2.0 * H * H) / 20.0;
            diag(side, side, 0.3 * M * R * R)
        }),
        // A hemisphere about the centre of its flat face: 2MR²/5 about every axis.
        ("hemisphere mass M radius R about (0, 0, -3*R/8)", diag(0.4 * M * R * R, 0.4 * M * R * R, 0.4 * M * R * R)),
    ];
    for (shape, expected) in cases {
        let r = inertia(&format!("inertia {shape}"));
        assert_tensor(&r.tensor, expected, shape);
        // The report's parts add up: the tensor about the point is the
        // tensor about the centre plus the shift.
        for i in 0..3 {
            for j in 0..3 {
                assert_close(r.about_centre[i][j] + r.shift[i][j], r.tensor[i][j], 1e-14, shape);
            }
        }
    }
}

#[test]
fn the_cube_about_a_corner_has_principal_moments_ma2_over_6_and_11ma2_over_12() {
    let r = inertia("inertia cube mass M size a about (a/2, a/2, a/2)");
    let p = &r.principal;
    for (got, k) in p.moments.iter().zip([1.0 / 6.0, 11.0 / 12.0, 11.0 / 12.0]) {
        assert_close(*got, k * M * A * A, 1e-12, "cube corner moment");
    }
    assert_eq!(p.symmetry, Symmetry::Axial { axis: 0 }, "the two large moments are grouped");
    let diagonal = 1.0 / 3.0_f64.sqrt();
    for k in 0..3 {
        assert_close(p.axes[0][k], diagonal, 1e-12, "the symmetry axis is the body diagonal");
    }
}

#[test]
fn tensors_need_no_model_and_motion_needs_coordinates() {
    // A first line, before any statement: the cube about a corner,
    // M a² (2/3 on the diagonal, −1/4 off it), with a = 2 and M = 3.
    let reports = run("inertia cube mass 3 size 2 about (1, 1, 1)\nprint 2^10\n").unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Inertia(cube)) = reports.first() else { panic!("an inertia report: {reports:?}") };
    let (diagonal, off) = (2.0 / 3.0 * 12.0, -0.25 * 12.0);
    assert_tensor(&cube.tensor, [[diagonal, off, off], [off, diagonal, off], [off, off, diagonal]], "cube at a corner");
    assert_eq!(printed(&reports[1..]), vec![1024.0]);
    // Constants and `let`s alone are a model; a command about motion on them is a located error.
    for command in ["simulate 1", "eom", "equilibria", "modes", "conserved", "plot x vs t"] {
        let src = format!("{MODEL}let I = inertia disk mass M radius R\nprincipal I\n{command}\n");
        let (d, text) = errors(&src);
        let first = &d.0[0];
        assert_eq!(first.code.map(|c| c.0), Some("no-coordinates"), "{text}");
        assert!(text.contains("bad.mech:4:1") && text.contains("needs coordinates"), "{command}:\n{text}");
    }
}

#[test]
fn rotating_a_shape_turns_its_tensor() {
    // A rod turned by 90° about y lies along x: no moment about x.
    let r = inertia("inertia rod mass M length l rotated [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]");
    assert_tensor(&r.tensor, diag(0.0, M * L * L / 12.0, M * L * L / 12.0), "rod along x");
    // A plate turned by an angle q about z: R D Rᵀ, with its product of
    // inertia (Iyy − Ixx) sin q cos q off the diagonal.
    let q = 0.37_f64;
    let r = inertia(
        "inertia plate mass M sides (a, b) rotated [[cos(0.37), -sin(0.37), 0], [sin(0.37), cos(0.37), 0], [0, 0, 1]]",
    );
    let (ix, iy) = (M * B * B / 12.0, M * A * A / 12.0);
    let (s, c) = q.sin_cos();
    let xy = (ix - iy) * s * c;
    assert_tensor(
        &r.tensor,
        [[ix * c * c + iy * s * s, xy, 0.0], [xy, ix * s * s + iy * c * c, 0.0], [0.0, 0.0, ix + iy]],
        "turned plate",
    );
}

#[test]
fn point_masses_and_the_parallel_axis_theorem() {
    // One point mass m at (1, 1, 0): m(|r|² E − r rᵀ).
    let r = inertia("inertia of particles [(m, (1, 1, 0))] about (0, 0, 0)");
    assert_tensor(&r.tensor, [[0.6, -0.6, 0.0], [-0.6, 0.6, 0.0], [0.0, 0.0, 1.2]], "point mass");
    // A tensor about its centre plus a point mass there is the parallel-axis
    // shift: I_p = I_o + m(|d|² E − d dᵀ), d = (−a, −b, 0) (SymPy's
    // RigidBody.parallel_axis case: Ixy = −m a b).
    let p = principal(
        "let Io = [[1, 0, 0], [0, 2, 0], [0, 0, 3]]\nlet Ip = Io + inertia of particles [(m, (0, 0, 0))] about (a, b, 0)",
        "Ip",
    );
    let mm = 0.6;
    assert_tensor(
        &p.tensor,
        [
            [1.0 + mm * B * B, -mm * A * B, 0.0],
            [-mm * A * B, 2.0 + mm * A * A, 0.0],
            [0.0, 0.0, 3.0 + mm * (A * A + B * B)],
        ],
        "parallel axis",
    );
}

#[test]
fn a_rod_with_a_ball_on_its_end_is_axially_symmetric_about_the_rod() {
    // A rod of mass m, length l hanging from a pivot at its top end, a ball
    // of mass M, radius R below it: about the pivot the tensor is
    // diag(ml²/3 + 2MR²/5 + M(l + R)², same, 2MR²/5).
    let lets = "let Irod = inertia rod mass m length l about (0, 0, l/2)
let Iball = inertia sphere mass M radius R about (0, 0, l + R)
let I = Irod + Iball";
    let p = principal(lets, "I");
    let (mr, side) = (0.4 * M * R * R, 0.6 * L * L / 3.0 + 0.4 * M * R * R + M * (L + R) * (L + R));
    for (got, expected) in p.principal.moments.iter().zip([mr, side, side]) {
        assert_close(*got, expected, 1e-12, "rod + ball moment");
    }
    assert_eq!(p.principal.symmetry, Symmetry::Axial { axis: 0 });
    assert_close(p.principal.axes[0][2], 1.0, 1e-12, "the symmetry axis is the rod");
}

#[test]
fn an_l_shaped_set_of_point_masses_has_its_axes_along_the_diagonals() {
    // Five masses m in an L: (0,0), (a,0), (2a,0), (0,a), (0,2a); about the
    // centre of mass (3a/5, 3a/5) the plane block is symmetric under x ↔ y,
    // so the in-plane axes are (1, ±1)/√2 with moments (Ixx + Iyy)/2 ± |Ixy|,
    // and Izz = Ixx + Iyy (perpendicular axes).
    let r = inertia(
        "inertia of particles [(m, (0, 0)), (m, (a, 0)), (m, (2*a, 0)), (m, (0, a)), (m, (0, 2*a))] about (3*a/5, 3*a/5, 0)",
    );
    let mm = 0.6;
    let points = [(0.0, 0.0), (A, 0.0), (2.0 * A, 0.0), (0.0, A), (0.0, 2.0 * A)];
    let c = 0.6 * A;
    let ixx: f64 = points.iter().map(|&(_, y)| mm * (y - c) * (y - c)).sum();
    let ixy: f64 = points.iter().map(|&(x, y)| -mm * (x - c) * (y - c)).sum();
    assert_tensor(&r.tensor, [[ixx, ixy, 0.0], [ixy, ixx, 0.0], [0.0, 0.0, 2.0 * ixx]], "L tensor");
    assert!(r.shift.iter().flatten().all(|x| x.abs() < 1e-15), "about its centre of mass");
    let p = &r.principal;
    let (low, high) = (ixx - ixy.abs(), ixx + ixy.abs());
    for (got, expected) in p.moments.iter().zip([low, high, 2.0 * ixx]) {
        assert_close(*got, expected, 1e-12, "L moment");
    }
    assert_eq!(p.symmetry, Symmetry::Asymmetric);
    // Ixy > 0 here, so the smaller moment is about (1, −1)/√2, the larger
    // about (1, 1)/√2, the largest about z.
    assert!(ixy > 0.0);
    let s = 1.0 / 2.0_f64.sqrt();
    for (axis, expected) in p.axes.iter().zip([[s, -s, 0.0], [s, s, 0.0], [0.0, 0.0, 1.0]]) {
        for k in 0..3 {
            assert_close(axis[k], expected[k], 1e-12, "L axis");
        }
    }
}

#[test]
fn matrix_algebra_in_expressions() {
    let src = format!(
        "{MODEL}let K = [[2, -1, 0], [-1, 3, 1], [0, 1, 4]]
print K * (1, 2, 3)
print det(K)
print trace(K)
print inverse(K) * K
print transpose([[1, 2, 3], [4, 5, 6]])
print K[2][3] + K[3][2]
print [[1, 2], [3, 4]] * [[0, 1], [1, 0]] - 2*[[1, 0], [0, 1]]
"
    );
    let reports = run(&src).expect("runs");
    let values: Vec<(Vec<f64>, Option<usize>)> = reports
        .iter()
        .map(|r| match r {
            Report::Print(PrintReport { value: Some(v), columns, .. }) => (v.clone(), *columns),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(values[0], (vec![0.0, 8.0, 14.0], None));
    // det = 2(12 − 1) + 1(−4 − 0) = 18.
    assert_close(values[1].0[0], 18.0, 1e-15, "det");
    assert_close(values[2].0[0], 9.0, 1e-15, "trace");
    let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    for (got, e) in values[3].0.iter().zip(identity) {
        assert_close(*got, e, 1e-14, "inverse(K) * K");
    }
    assert_eq!(values[3].1, Some(3));
    assert_eq!(values[4], (vec![1.0, 4.0, 2.0, 5.0, 3.0, 6.0], Some(2)));
    assert_eq!(values[5].0, vec![2.0]);
    assert_eq!(values[6], (vec![0.0, 1.0, 4.0, 1.0], Some(2)));
}

/// A free body with products of inertia in body axes (z principal), in
/// z-x-z Euler angles, after `init`.
fn free_body(tensor: &str, init: &str) -> String {
    format!(
        "param A = 1, B = 2, C = 2.5, F = 0.4
coord phi: angle, theta: angle, psi: angle
body b mass 1 at (0, 0, 0) inertia {tensor} euler (phi, theta, psi)
let w = (phi'*sin(theta)*sin(psi) + theta'*cos(psi), phi'*sin(theta)*cos(psi) - theta'*sin(psi), phi'*cos(theta) + psi')
let J = {tensor}
init {init}
"
    )
}

#[test]
fn a_free_body_with_products_of_inertia_keeps_its_energy_and_angular_momentum() {
    let tensor = "[[A, -F, 0], [-F, B, 0], [0, 0, C]]";
    let src = free_body(tensor, "phi = 0.2, theta = 1.1, psi = 0.4, phi' = 0.3, theta' = 0.5, psi' = 1.2");
    let script = format!(
        "{src}print T at start
print |J*w| at start
simulate 20 rtol 1e-12 atol 1e-12
print T
print |J*w|
"
    );
    let values = printed(&run(&script).expect("runs"));
    // T = ½ ωᵀ J ω and |L| = |J ω| (the body-frame components of L have its length).
    assert!(values[0] > 0.1, "the body turns");
    assert_close(values[2], values[0], 1e-9, "energy");
    assert_close(values[3], values[1], 1e-9, "|L|");
}

#[test]
fn a_full_tensor_turned_about_z_moves_like_its_principal_form_with_psi_shifted() {
    // J = Rz(α) D Rz(α)ᵀ in body axes is the principal body D turned by α
    // about its axis 3, so its motion is the principal body's with ψ + α.
    let alpha = 0.3_f64;
    let (s, c) = alpha.sin_cos();
    let (i1, i2, i3) = (1.0, 2.0, 2.5);
    let (xx, yy, xy) = (i1 * c * c + i2 * s * s, i1 * s * s + i2 * c * c, (i1 - i2) * s * c);
    let tensor = format!("[[{xx:e}, {xy:e}, 0], [{xy:e}, {yy:e}, 0], [0, 0, {i3}]]");
    let start = "phi = 0.2, theta = 1.1, phi' = 0.3, theta' = 0.5, psi' = 1.2";
    let run_end = |inertia: &str, psi0: f64| {
        let script = format!(
            "{}simulate 5 rtol 1e-12 atol 1e-12
print phi
print theta
print psi
",
            free_body(inertia, &format!("{start}, psi = {psi0}"))
        );
        printed(&run(&script).expect("runs"))
    };
    let full = run_end(&tensor, 0.4);
    let principal = run_end(&format!("({i1}, {i2}, {i3})"), 0.4 + alpha);
    assert_close(full[0], principal[0], 1e-8, "phi");
    assert_close(full[1], principal[1], 1e-8, "theta");
    assert_close(full[2], principal[2] - alpha, 1e-8, "psi");
}

#[test]
fn spin_about_a_principal_axis_of_a_full_tensor_is_steady() {
    // Axis 3 is principal (no products with z): spinning about it with the
    // axis horizontal (theta = π/2), nothing changes.
    let src = free_body("[[A, -F, 0], [-F, B, 0], [0, 0, C]]", "theta = pi/2, psi = 0.3, psi' = 2");
    let script = format!(
        "{src}print theta'' at start
print phi'' at start
simulate 10 rtol 1e-12 atol 1e-12
print theta
print psi'
"
    );
    let v = printed(&run(&script).expect("runs"));
    assert_close(v[0], 0.0, 1e-14, "theta''");
    assert_close(v[1], 0.0, 1e-14, "phi''");
    assert_close(v[2], std::f64::consts::FRAC_PI_2, 1e-9, "theta stays");
    assert_close(v[3], 2.0, 1e-9, "the spin stays");
}

/// The primary span's text of the first error of a script, and its message.
fn first_error(src: &str) -> (String, String) {
    let (diagnostics, rendered) = errors(src);
    let d = &diagnostics.0[0];
    let span = d.span.unwrap_or_else(|| panic!("located: {rendered}"));
    (src[span.start as usize..span.end as usize].to_string(), d.message.clone())
}

#[test]
fn bad_tensors_and_matrices_are_located_errors() {
    let body = |inertia: &str| {
        format!(
            "coord phi: angle, theta: angle, psi: angle\nbody b mass 1 at (0, 0, 0) inertia {inertia} euler (phi, theta, psi)\n"
        )
    };
    let cases: Vec<(String, &str, &str)> = vec![
        (body("[[1, 0.5, 0], [0, 2, 0], [0, 0, 2]]"), "[[1, 0.5, 0], [0, 2, 0], [0, 0, 2]]", "not symmetric"),
        (body("[[-1, 0, 0], [0, 2, 0], [0, 0, 2]]"), "[[-1, 0, 0], [0, 2, 0], [0, 0, 2]]", "negative"),
        (body("(1, 1, 3)"), "(1, 1, 3)", "triangle inequality"),
        (body("[[1, 0], [0, 1]]"), "[[1, 0], [0, 1]]", "a 2×2 matrix"),
        (format!("{MODEL}let s = sin([[1, 0], [0, 1]])\nprint s\n"), "[[1, 0], [0, 1]]", "expected a scalar"),
        (
            format!("{MODEL}print [[1, 2], [3, 4]] * (1, 2, 3)\n"),
            "(1, 2, 3)",
            "cannot multiply a 2×2 matrix and a 3-vector",
        ),
        (format!("{MODEL}print [[1, 2], [3, 4]] + [[1, 2, 3], [4, 5, 6]]\n"), "[[1, 2, 3], [4, 5, 6]]", "cannot add"),
        (format!("{MODEL}let K = [[1, 2], [3, 4]]\nprint K[3][1]\n"), "3", "index 3 is out of range"),
        (format!("{MODEL}print (1, 2)[0]\n"), "0", "index 0 is out of range"),
        (format!("{MODEL}print det([[1, 2, 3], [4, 5, 6]])\n"), "[[1, 2, 3], [4, 5, 6]]", "a square matrix"),
        (format!("{MODEL}inertia cub mass M size a\n"), "cub", "unknown shape `cub`"),
        (format!("{MODEL}inertia cylinder mass M radius R\n"), "cylinder", "a cylinder needs its `height`"),
        (format!("{MODEL}inertia cube mass M radius R\n"), "radius", "a cube has no `radius`"),
        (
            format!("{MODEL}principal [[1, 2, 0], [0, 1, 0], [0, 0, 1]]\n"),
            "[[1, 2, 0], [0, 1, 0], [0, 0, 1]]",
            "not symmetric",
        ),
        (format!("{MODEL}principal (1, 2, 3)\n"), "(1, 2, 3)", "expected a 3×3 tensor"),
        (format!("{MODEL}particle p mass [[1, 0], [0, 1]] at (x, 0)\n"), "[[1, 0], [0, 1]]", "expected a scalar"),
    ];
    for (src, at, message) in cases {
        let (span, got) = first_error(&src);
        assert_eq!(span, at, "the error is at the part at fault in:\n{src}");
        assert!(got.contains(message), "{got:?} should say {message:?}");
    }
}

#[test]
fn a_point_mass_as_in_sympy_inertia_of_point_mass() {
    // Ported from SymPy's physics/mechanics test_functions.py
    // (test_inertia_of_point_mass): m at r x + s y + t z has
    // m(s² + t²) xx − m r s xy − m r t xz + m(r² + t²) yy − m s t yz + m(r² + s²) zz.
    let (mm, r, s, t) = (0.6, 0.4, 0.7, 1.3);
    let got = inertia("inertia of particles [(m, (a, b, c))]");
    assert_tensor(
        &got.tensor,
        [
            [mm * (s * s + t * t), -mm * r * s, -mm * r * t],
            [-mm * r * s, mm * (r * r + t * t), -mm * s * t],
            [-mm * r * t, -mm * s * t, mm * (r * r + s * s)],
        ],
        "point mass",
    );
    // On an axis it has no moment about that axis (SymPy's first three cases).
    let on_x = inertia("inertia of particles [(m, (a, 0, 0))]");
    assert_tensor(&on_x.tensor, diag(0.0, mm * r * r, mm * r * r), "on x");
}

#[test]
fn the_reports_as_text_and_json() {
    let reports = run(&format!(
        "{MODEL}inertia cube mass 1 size 1 about (0.5, 0.5, 0.5)\nprincipal [[2, 0, 0], [0, 2, 0], [0, 0, 2]]\nprint [[1, 2], [3, 4]]\n"
    ))
    .expect("runs");
    let text: Vec<String> = reports.iter().map(mech::session::output::text::render).collect();
    assert!(text[0].contains("  [ 0.666667     -0.25     -0.25 ]"), "{}", text[0]);
    assert!(text[0].contains("parallel-axis shift"), "{}", text[0]);
    assert!(text[0].contains("axially symmetric (I2 = I3)"), "{}", text[0]);
    assert!(text[1].contains("spherical top (I1 = I2 = I3)"), "{}", text[1]);
    assert_eq!(text[2].trim(), "[[1, 2], [3, 4]] = [[1, 2], [3, 4]]");
    let json = mech::session::output::json::render(&reports[0]).expect("finite");
    let moments: Vec<f64> =
        json["principal"]["moments"].as_array().expect("moments").iter().filter_map(|m| m.as_f64()).collect();
    for (m, e) in moments.iter().zip([1.0 / 6.0, 11.0 / 12.0, 11.0 / 12.0]) {
        assert_close(*m, e, 1e-14, "JSON moment");
    }
    assert_eq!(json["principal"]["symmetry"]["kind"], "axially symmetric");
    assert_eq!(json["principal"]["symmetry"]["axis"], 1);
    assert_close(json["tensor"][0][1].as_f64().expect("entry"), -0.25, 1e-15, "JSON tensor");
    let print = mech::session::output::json::render(&reports[2]).expect("finite");
    assert_eq!(print["columns"], 2);
}

#[test]
fn the_stdlib_rotation_matrices_turn_vectors_as_rot_x_y_z_do() {
    let src = format!(
        "use \"stdlib/rotations\"
{MODEL}let v = (0.3, -1.2, 0.8)
print rotation_x(0.4) * v - rot_x(v, 0.4)
print rotation_y(0.4) * v - rot_y(v, 0.4)
print rotation_z(0.4) * v - rot_z(v, 0.4)
print det(rotation_z(0.2) * rotation_x(0.7) * rotation_y(-1.1))
inertia plate mass M sides (a, b) rotated rotation_z(0.37)
"
    );
    let reports = run(&src).expect("runs");
    for r in &reports[..3] {
        let Report::Print(PrintReport { value: Some(v), .. }) = r else { panic!("{r:?}") };
        assert!(v.iter().all(|x| x.abs() < 1e-15), "{v:?}");
    }
    let Report::Print(PrintReport { value: Some(d), .. }) = &reports[3] else { panic!("det") };
    assert_close(d[0], 1.0, 1e-15, "a rotation has determinant 1");
    // The turned plate's product of inertia, (Ixx − Iyy) sin q cos q.
    let Report::Inertia(plate) = &reports[4] else { panic!("inertia") };
    let (s, c) = 0.37_f64.sin_cos();
    assert_close(plate.tensor[0][1], (M * B * B / 12.0 - M * A * A / 12.0) * s * c, 1e-15, "Ixy");
}
