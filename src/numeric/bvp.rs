//! Two-point boundary-value problems z' = f(x, z) on [a, b] with separated
//! boundary conditions g_a(z(a)) = 0, g_b(z(b)) = 0, by collocation.
//!
//! The solution is a continuous piecewise polynomial of degree three on a
//! mesh a = x_0 < … < x_N = b whose derivative equals f at the three
//! Gauss–Legendre points of every interval: the three-stage Gauss
//! collocation of de Boor and Swartz, an implicit Runge–Kutta method of
//! order six at the mesh points (and of order four between them). The
//! right-hand side is never evaluated at a mesh point, so an integrand
//! that is singular at an end costs nothing there.
//!
//! The unknowns are the node values Z_i and the stage slopes K_ij. Newton's
//! method on the collocation equations eliminates the stage slopes of each
//! interval locally (one small LU per interval, of the block of the
//! components coupled there: a constant's stage slopes and those of a
//! component nothing depends on, such as a running integral, are solved
//! around it, `StageLayout`), leaving one banded system
//! in the node values (boundary rows first, then one block row per
//! interval, then the last boundary rows), factored with partial pivoting
//! in time linear in the number of intervals ([`super::banded`]). Steps are
//! damped by Deuflhard's natural monotonicity test: a trial point is taken
//! when the simplified Newton step there (the old factorisation, the new
//! residual) is shorter than the step that led to it.
//!
//! [`solve`] controls the error: each mesh is solved, then the mesh with
//! every interval halved; the difference at the common nodes, divided by
//! 2^p − 1 (p = 6, or 4 for equations with a singular point,
//! [`BvpOptions::order`]), estimates the error of the finer solution. Until it is within the
//! tolerance, a new mesh equidistributes |u⁽⁴⁾|^(1/4) (estimated from the
//! jumps of the collocation polynomials' third derivatives between
//! intervals), with as many intervals as the estimated order of convergence
//! asks for.

use super::banded::{BandedLu, dense_lu_factor, dense_lu_solve};
use super::ode::RhsError;

/// Number of collocation points per interval.
pub const STAGES: usize = 3;

/// The Gauss–Legendre points on [0, 1]: 1/2 ∓ √15/10 and 1/2.
const C: [f64; STAGES] = [0.5 - 0.387_298_334_620_741_7, 0.5, 0.5 + 0.387_298_334_620_741_7];

/// Runge–Kutta weights of the Gauss points.
const B: [f64; STAGES] = [5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0];

/// The order of the node values: 2 × [`STAGES`].
pub const ORDER: i32 = 2 * STAGES as i32;

/// The order of the collocation polynomials between the nodes, [`STAGES`]
/// + 1: also what the nodes keep where the equations have a regular
/// singular point (a stretched singular end, where the node values were
/// seen to converge at order four), for [`BvpOptions::order`].
pub const STAGE_ORDER: i32 = STAGES as i32 + 1;

/// The stage matrix A of three-stage Gauss collocation, A_jl = ∫_0^{c_j} ℓ_l.
fn stage_matrix() -> [[f64; STAGES]; STAGES] {
    let mut a = [[0.0; STAGES]; STAGES];
    for (j, row) in a.iter_mut().enumerate() {
        let w = integrated_basis(C[j]);
        row.copy_from_slice(&w);
    }
    a
}

/// ∫_0^θ ℓ_l(τ) dτ for each Lagrange basis polynomial ℓ_l on the Gauss points.
fn integrated_basis(theta: f64) -> [f64; STAGES] {
    let mut out = [0.0; STAGES];
    for (l, value) in out.iter_mut().enumerate() {
        // ℓ_l(τ) = Π_{m≠l} (τ − c_m)/(c_l − c_m) = α τ² + β τ + γ.
        let p = [C[(l + 1) % STAGES], C[(l + 2) % STAGES]];
        let q = (C[l] - p[0]) * (C[l] - p[1]);
        let (alpha, beta, gamma) = (1.0 / q, -(p[0] + p[1]) / q, p[0] * p[1] / q);
        *value = alpha * theta.powi(3) / 3.0 + beta * theta * theta / 2.0 + gamma * theta;
    }
    out
}

/// ℓ_l(θ) for each Lagrange basis polynomial on the Gauss points.
fn basis(theta: f64) -> [f64; STAGES] {
    let mut out = [1.0; STAGES];
    for (l, value) in out.iter_mut().enumerate() {
        for m in 0..STAGES {
            if m != l {
                *value *= (theta - C[m]) / (C[l] - C[m]);
            }
        }
    }
    out
}

/// The constant second derivative of each ℓ_l (degree two): 2 / Π (c_l − c_m).
fn basis_second_derivative() -> [f64; STAGES] {
    let mut out = [2.0; STAGES];
    for (l, value) in out.iter_mut().enumerate() {
        for m in 0..STAGES {
            if m != l {
                *value /= C[l] - C[m];
            }
        }
    }
    out
}

/// A boundary-value problem: the right-hand side and the separated
/// boundary conditions, each with its Jacobian.
pub trait BvpSystem {
    /// The number d of components of z.
    fn dim(&self) -> usize;

    /// How many of the d conditions hold at the first end (the rest hold at the last).
    fn n_start_conditions(&self) -> usize;

    /// f(x, z) into `f` and ∂f/∂z (d × d, row-major) into `jacobian`.
    ///
    /// # Errors
    ///
    /// When f is not defined at (x, z) (a singular mass matrix, a
    /// non-finite value).
    fn rhs(&mut self, x: f64, z: &[f64], f: &mut [f64], jacobian: &mut [f64]) -> Result<(), RhsError>;

    /// The residuals of the conditions at the first end (`residual`, as
    /// many as [`BvpSystem::n_start_conditions`]) and their Jacobian with
    /// respect to z (row-major).
    ///
    /// # Errors
    ///
    /// When a condition is not defined at z.
    fn start_conditions(&mut self, z: &[f64], residual: &mut [f64], jacobian: &mut [f64]) -> Result<(), RhsError>;

    /// As [`BvpSystem::start_conditions`], at the last end (d − n_start conditions).
    ///
    /// # Errors
    ///
    /// When a condition is not defined at z.
    fn end_conditions(&mut self, z: &[f64], residual: &mut [f64], jacobian: &mut [f64]) -> Result<(), RhsError>;
}

/// A collocation solution (or a guess of one): the mesh, the node values
/// and the stage slopes, which define a continuous piecewise cubic.
#[derive(Clone, Debug)]
pub struct Collocation {
    /// The components of z.
    pub dim: usize,
    /// The mesh, increasing: N + 1 nodes.
    pub x: Vec<f64>,
    /// The node values, d per node.
    pub z: Vec<f64>,
    /// The stage slopes, [`STAGES`] × d per interval.
    pub k: Vec<f64>,
}

impl Collocation {
    /// The collocation polynomial of a guess z(x) with derivative z'(x) on
    /// the mesh `x`: node values z(x_i) and stage slopes z'(stage points).
    pub fn from_function(dim: usize, x: Vec<f64>, guess: &mut dyn FnMut(f64, &mut [f64], &mut [f64])) -> Collocation {
        let n = x.len().saturating_sub(1);
        let mut z = vec![0.0; (n + 1) * dim];
        let mut k = vec![0.0; n * STAGES * dim];
        let mut slope = vec![0.0; dim];
        for (i, &xi) in x.iter().enumerate() {
            guess(xi, &mut z[i * dim..(i + 1) * dim], &mut slope);
        }
        let mut value = vec![0.0; dim];
        for i in 0..n {
            let h = x[i + 1] - x[i];
            for j in 0..STAGES {
                guess(x[i] + C[j] * h, &mut value, &mut k[(i * STAGES + j) * dim..(i * STAGES + j + 1) * dim]);
            }
        }
        Collocation { dim, x, z, k }
    }

    /// The number of intervals N.
    pub fn intervals(&self) -> usize {
        self.x.len().saturating_sub(1)
    }

    /// The value at node `i`.
    pub fn node(&self, i: usize) -> &[f64] {
        &self.z[i * self.dim..(i + 1) * self.dim]
    }

    /// The stage slopes of interval `i`.
    fn stages(&self, i: usize) -> &[f64] {
        &self.k[i * STAGES * self.dim..(i + 1) * STAGES * self.dim]
    }

    /// The value and the derivative of the collocation polynomial of
    /// interval `i` at x_i + θ h_i.
    pub fn eval_in(&self, i: usize, theta: f64, value: &mut [f64], slope: &mut [f64]) {
        let d = self.dim;
        let h = self.x[i + 1] - self.x[i];
        let (w, l) = (integrated_basis(theta), basis(theta));
        let k = self.stages(i);
        for c in 0..d {
            let mut v = self.z[i * d + c];
            let mut s = 0.0;
            for j in 0..STAGES {
                v += h * w[j] * k[j * d + c];
                s += l[j] * k[j * d + c];
            }
            value[c] = v;
            slope[c] = s;
        }
    }

    /// As [`Collocation::eval_in`], for a second-order system z = (y, y',
    /// …) with `n` coordinates whose accelerations y'' at the interval's
    /// ends are `acc`: y and y' from the quintic Hermite interpolant of y,
    /// y' and y'' at both ends, the other components from the collocation
    /// polynomial. The nodes are accurate to the method's order six while
    /// the polynomial between them is only a cubic (error O(h⁴)); the
    /// quintic keeps y to O(h⁶) and y' to O(h⁵) between the nodes.
    pub fn eval_second_order(
        &self,
        i: usize,
        theta: f64,
        n: usize,
        acc: [&[f64]; 2],
        value: &mut [f64],
        slope: &mut [f64],
    ) {
        self.eval_in(i, theta, value, slope);
        let d = self.dim;
        let h = self.x[i + 1] - self.x[i];
        let (za, zb) = (&self.z[i * d..(i + 1) * d], &self.z[(i + 1) * d..(i + 2) * d]);
        let (w, dw) = quintic_hermite(theta);
        for c in 0..n {
            let ends = [za[c], h * za[n + c], h * h * acc[0][c], zb[c], h * zb[n + c], h * h * acc[1][c]];
            value[c] = ends.iter().zip(&w).map(|(e, w)| e * w).sum();
            value[n + c] = ends.iter().zip(&dw).map(|(e, w)| e * w).sum::<f64>() / h;
        }
    }

    /// The value and derivative at any x of the mesh's span (clamped).
    pub fn eval(&self, x: f64, value: &mut [f64], slope: &mut [f64]) {
        let n = self.intervals();
        let i = match self.x.partition_point(|&xi| xi <= x) {
            0 => 0,
            p => (p - 1).min(n - 1),
        };
        let h = self.x[i + 1] - self.x[i];
        let theta = ((x - self.x[i]) / h).clamp(0.0, 1.0);
        self.eval_in(i, theta, value, slope);
    }

    /// The same piecewise cubic's interpolant on another mesh of the same span.
    pub fn on_mesh(&self, mesh: Vec<f64>) -> Collocation {
        Collocation::from_function(self.dim, mesh, &mut |x, value, slope| self.eval(x, value, slope))
    }

    /// Every interval halved.
    fn halved(&self) -> Collocation {
        let mut mesh = Vec::with_capacity(2 * self.x.len());
        for w in self.x.windows(2) {
            mesh.push(w[0]);
            mesh.push(0.5 * (w[0] + w[1]));
        }
        mesh.extend(self.x.last());
        self.on_mesh(mesh)
    }

    /// The points and weights of Gauss quadrature on the mesh, with the
    /// stage values there: ∫ g(x, z(x)) dx ≈ Σ weight · g(x, z).
    pub fn quadrature(&self) -> Vec<(f64, f64, Vec<f64>)> {
        let d = self.dim;
        let a = stage_matrix();
        let mut out = Vec::with_capacity(self.intervals() * STAGES);
        for i in 0..self.intervals() {
            let h = self.x[i + 1] - self.x[i];
            let k = self.stages(i);
            for j in 0..STAGES {
                let mut y = self.node(i).to_vec();
                for c in 0..d {
                    for l in 0..STAGES {
                        y[c] += h * a[j][l] * k[l * d + c];
                    }
                }
                out.push((self.x[i] + C[j] * h, h * B[j], y));
            }
        }
        out
    }

    /// The largest absolute value of each component over the nodes.
    fn magnitudes(&self) -> Vec<f64> {
        let d = self.dim;
        let mut m = vec![0.0f64; d];
        for node in self.z.chunks(d) {
            for (mc, v) in m.iter_mut().zip(node) {
                *mc = mc.max(v.abs());
            }
        }
        m
    }
}

/// Limits and tolerances of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct BvpOptions {
    /// The error allowed in each component of z at the nodes, relative to
    /// 1 + its largest magnitude.
    pub tol: f64,
    /// The most intervals a mesh may have.
    pub max_intervals: usize,
    /// The most Newton iterations on one mesh.
    pub max_iterations: usize,
    /// The order of convergence the error estimate assumes: [`ORDER`] for
    /// smooth equations, [`STAGE_ORDER`] where they have a singular point.
    pub order: i32,
    /// Where the meshes are graded (a singular point of the equations).
    pub grading: Grading,
}

/// How the meshes crowd toward the ends: node density ∝ d^(1/p − 1) at a
/// graded end, d the distance to it (the mesh x_i = (i/N)^p there, p =
/// [`GRADING_POWER`]). At a
/// regular singular point of the equations (a stretched singular end) a
/// quantity whose integrand divides by a vanishing coordinate (1/√(h − y)
/// at the brachistochrone's cusp) converges at order three on uniform
/// meshes, and near the full order on graded ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grading {
    /// Uniform meshes, refined where the solution varies.
    None,
    /// Graded toward the first end.
    Start,
    /// Graded toward the last end.
    End,
    /// Graded toward both ends (x_i from 1 − cos(π i/N)).
    Both,
}

/// The power of a graded end: x_i = (i/N)^GRADING_POWER there, which
/// restores the full order at a regular singular point of the equations
/// when the right-hand side is evaluated there without cancellation (its
/// terms may grow toward the point and cancel: the caller evaluates them
/// precisely enough).
pub const GRADING_POWER: f64 = 2.0;

impl Grading {
    /// The density weight at u ∈ [0, 1] of the span.
    fn weight(self, u: f64) -> f64 {
        let u = u.clamp(1e-300, 1.0);
        match self {
            Grading::None => 1.0,
            Grading::Start => u.powf(1.0 / GRADING_POWER - 1.0),
            Grading::End => (1.0 - u).max(1e-300).powf(1.0 / GRADING_POWER - 1.0),
            Grading::Both => (u * (1.0 - u)).max(1e-300).powf(1.0 / GRADING_POWER - 1.0),
        }
    }

    /// A mesh of `intervals` intervals over [a, b], graded as said.
    pub fn mesh(self, a: f64, b: f64, intervals: usize) -> Vec<f64> {
        (0..=intervals)
            .map(|i| {
                let t = i as f64 / intervals as f64;
                let u = match self {
                    Grading::None => t,
                    Grading::Start => t.powf(GRADING_POWER),
                    Grading::End => 1.0 - (1.0 - t).powf(GRADING_POWER),
                    Grading::Both => 0.5 * (1.0 - (std::f64::consts::PI * t).cos()),
                };
                if i == intervals { b } else { a + (b - a) * u }
            })
            .collect()
    }
}

impl Default for BvpOptions {
    fn default() -> BvpOptions {
        BvpOptions { tol: 1e-10, max_intervals: 50_000, max_iterations: 60, order: ORDER, grading: Grading::None }
    }
}

/// Why a boundary-value problem was not solved.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BvpFailure {
    /// Newton's method did not converge on a mesh.
    #[error("Newton's method did not converge ({iterations} iterations, last step {step:.1e})")]
    NoConvergence {
        /// The iterations done.
        iterations: usize,
        /// The scaled size of the last Newton step.
        step: f64,
    },
    /// The linearized collocation equations are singular.
    #[error("the linearized equations are singular")]
    Singular,
    /// The right-hand side or a boundary condition is not defined at a point reached.
    #[error("{message} at {x}")]
    Undefined {
        /// Where.
        x: f64,
        /// What the system said.
        message: String,
    },
    /// The error is not within the tolerance with the most intervals allowed.
    #[error("the error estimate {error:.1e} is above the tolerance with {intervals} intervals")]
    TooManyIntervals {
        /// The intervals of the last mesh.
        intervals: usize,
        /// Its error estimate.
        error: f64,
    },
}

/// A solution within the tolerance, and what it cost.
#[derive(Clone, Debug)]
pub struct BvpSolution {
    /// The collocation solution on the final mesh.
    pub collocation: Collocation,
    /// The estimated error at the nodes (relative to 1 + magnitude).
    pub error: f64,
    /// The largest scaled residual of the collocation equations at the end
    /// ([`solve`]; NaN from [`solve_on_mesh`], which does not measure it).
    pub residual: f64,
    /// Newton iterations over every mesh.
    pub iterations: usize,
    /// Evaluations of the right-hand side.
    pub rhs_evals: usize,
    /// Meshes solved.
    pub meshes: usize,
    /// The tolerance was not reached because rounding limits the error
    /// (the estimate stopped falling as the mesh was refined): `error` is
    /// the least estimate seen, and the solution the one it belongs to.
    pub limited: bool,
}

/// Below this scaled step, a Newton step that is not four times shorter
/// than the one before means rounding has been reached: the right-hand
/// side itself is that inexact (an integrand singular at an end, 1/(h − y)
/// with h − y ≈ 10⁻⁸ formed from y ≈ h, loses half its digits), and the
/// error control, not Newton's method, judges the result.
const STAGNATION: f64 = 1e-8;

/// Below this scaled step, a full step a quarter of the one before is
/// taken without the trial of the monotonicity test (see
/// [`Newton::solve_mesh`]).
const QUADRATIC: f64 = 1e-3;

/// Newton's method on the collocation equations, one mesh at a time.
struct Newton<'s> {
    system: &'s mut dyn BvpSystem,
    /// Components of z.
    d: usize,
    /// Conditions at the first end.
    da: usize,
    /// The stage matrix.
    a: [[f64; STAGES]; STAGES],
    /// Per interval: S = I − h A ⊗ J (3d × 3d), row-major.
    s_full: Vec<f64>,
    /// Per interval: the LU of S's block in the coupled components (see
    /// [`Kind`]), row-major in the first (3 × coupled)² entries of 9d².
    s_lu: Vec<f64>,
    /// Per interval: the pivots of `s_lu` (3d each, the first 3 × coupled used).
    s_pivots: Vec<usize>,
    /// Per interval: the stage slopes by [`Kind`].
    layouts: Vec<StageLayout>,
    /// Scratch space of [`stage_solve`].
    stage_scratch: Vec<f64>,
    /// Per interval: P = S⁻¹ J̃ (3d × d), where J̃ stacks the stages' ∂f/∂z.
    p: Vec<f64>,
    /// The banded matrix in the node values.
    global: BandedLu,
    /// Newton iterations done.
    iterations: usize,
    /// Right-hand sides evaluated.
    rhs_evals: usize,
    /// The scaled size of the last Newton step of the last converged mesh.
    last_step: f64,
}

/// The residuals of the collocation equations at one point.
struct Residual {
    /// K_ij − f(x_ij, Y_ij), per interval and stage.
    stages: Vec<f64>,
    /// Z_{i+1} − Z_i − h Σ b_j K_ij, per interval.
    continuity: Vec<f64>,
    /// g_a, then g_b.
    conditions: Vec<f64>,
}

impl Residual {
    /// The largest entry, each component relative to 1 + its magnitude.
    fn size(&self, d: usize, scale: &[f64]) -> f64 {
        let mut m = 0.0f64;
        for (i, r) in self.stages.iter().chain(&self.continuity).enumerate() {
            m = m.max(r.abs() / scale[i % d]);
        }
        self.conditions.iter().fold(m, |m, r| m.max(r.abs()))
    }
}

/// 1 + the largest magnitude of each component.
fn scales(sol: &Collocation) -> Vec<f64> {
    sol.magnitudes().into_iter().map(|m| 1.0 + m).collect()
}

impl<'s> Newton<'s> {
    fn new(system: &'s mut dyn BvpSystem) -> Newton<'s> {
        let (d, da) = (system.dim(), system.n_start_conditions());
        Newton {
            system,
            d,
            da,
            a: stage_matrix(),
            s_full: Vec::new(),
            s_lu: Vec::new(),
            s_pivots: Vec::new(),
            layouts: Vec::new(),
            stage_scratch: Vec::new(),
            p: Vec::new(),
            global: BandedLu::new(0, 0, 0),
            iterations: 0,
            rhs_evals: 0,
            last_step: f64::INFINITY,
        }
    }

    /// The stage value Y_ij of interval i.
    fn stage_value(&self, sol: &Collocation, i: usize, j: usize, out: &mut [f64]) {
        let d = self.d;
        let h = sol.x[i + 1] - sol.x[i];
        let k = sol.stages(i);
        out.copy_from_slice(sol.node(i));
        for c in 0..d {
            for l in 0..STAGES {
                out[c] += h * self.a[j][l] * k[l * d + c];
            }
        }
    }

    /// The residuals at `sol`; with `jacobians`, also every stage's ∂f/∂z
    /// (3 d² per interval) and the conditions' Jacobian (d × d).
    fn residual(
        &mut self,
        sol: &Collocation,
        mut jacobians: Option<(&mut Vec<f64>, &mut Vec<f64>)>,
    ) -> Result<Residual, BvpFailure> {
        let (d, da) = (self.d, self.da);
        let n = sol.intervals();
        let mut out =
            Residual { stages: vec![0.0; n * STAGES * d], continuity: vec![0.0; n * d], conditions: vec![0.0; d] };
        let mut y = vec![0.0; d];
        let mut f = vec![0.0; d];
        let mut jac = vec![0.0; d * d];
        if let Some((stage_jac, _)) = jacobians.as_mut() {
            stage_jac.resize(n * STAGES * d * d, 0.0);
        }
        for i in 0..n {
            let h = sol.x[i + 1] - sol.x[i];
            for j in 0..STAGES {
                self.stage_value(sol, i, j, &mut y);
                let x = sol.x[i] + C[j] * h;
                self.rhs_evals += 1;
                self.system
                    .rhs(x, &y, &mut f, &mut jac)
                    .map_err(|e| BvpFailure::Undefined { x, message: e.message })?;
                if f.iter().chain(&jac).any(|v| !v.is_finite()) {
                    return Err(BvpFailure::Undefined { x, message: "the equations are not finite".into() });
                }
                let k = sol.stages(i);
                for c in 0..d {
                    out.stages[(i * STAGES + j) * d + c] = k[j * d + c] - f[c];
                }
                if let Some((stage_jac, _)) = jacobians.as_mut() {
                    stage_jac[(i * STAGES + j) * d * d..(i * STAGES + j + 1) * d * d].copy_from_slice(&jac);
                }
            }
            let k = sol.stages(i);
            for c in 0..d {
                let mut r = sol.z[(i + 1) * d + c] - sol.z[i * d + c];
                for j in 0..STAGES {
                    r -= h * B[j] * k[j * d + c];
                }
                out.continuity[i * d + c] = r;
            }
        }
        let mut bc_jac = vec![0.0; d * d];
        let (first, last) = (sol.x[0], sol.x[n]);
        self.system
            .start_conditions(sol.node(0), &mut out.conditions[..da], &mut bc_jac[..da * d])
            .map_err(|e| BvpFailure::Undefined { x: first, message: e.message })?;
        self.system
            .end_conditions(sol.node(n), &mut out.conditions[da..], &mut bc_jac[da * d..])
            .map_err(|e| BvpFailure::Undefined { x: last, message: e.message })?;
        if out.conditions.iter().chain(&bc_jac).any(|v| !v.is_finite()) {
            return Err(BvpFailure::Undefined { x: first, message: "the boundary conditions are not finite".into() });
        }
        if let Some((_, conditions_jac)) = jacobians.as_mut() {
            **conditions_jac = bc_jac;
        }
        Ok(out)
    }

    /// Builds and factors the linearization at `sol` from the Jacobians of its residual.
    fn factor(&mut self, sol: &Collocation, stage_jac: &[f64], bc_jac: &[f64]) -> Result<(), BvpFailure> {
        let (d, da) = (self.d, self.da);
        let n = sol.intervals();
        let m = STAGES * d;
        self.s_full.resize(n * m * m, 0.0);
        self.s_lu.resize(n * m * m, 0.0);
        self.s_pivots.resize(n * m, 0);
        self.layouts.resize_with(n, StageLayout::default);
        self.p.resize(n * m * d, 0.0);
        let size = d * (n + 1);
        let kl = da + d - 1;
        let ku = (2 * d - 1 - da).max(d - 1);
        if self.global.n() == size {
            self.global.clear();
        } else {
            self.global = BandedLu::new(size, kl, ku);
        }
        for r in 0..da {
            for c in 0..d {
                self.global.set(r, c, bc_jac[r * d + c]);
            }
        }
        let mut column = vec![0.0; m];
        for i in 0..n {
            let h = sol.x[i + 1] - sol.x[i];
            let s = &mut self.s_full[i * m * m..(i + 1) * m * m];
            for j in 0..STAGES {
                let jj = &stage_jac[(i * STAGES + j) * d * d..(i * STAGES + j + 1) * d * d];
                for l in 0..STAGES {
                    for a in 0..d {
                        for c in 0..d {
                            let identity = if j == l && a == c { 1.0 } else { 0.0 };
                            s[(j * d + a) * m + l * d + c] = identity - h * self.a[j][l] * jj[a * d + c];
                        }
                    }
                }
            }
            let jacobians = &stage_jac[i * STAGES * d * d..(i + 1) * STAGES * d * d];
            let layout = &mut self.layouts[i];
            layout.classify(jacobians, d);
            let k = layout.coupled.len();
            let lu = &mut self.s_lu[i * m * m..i * m * m + k * k];
            for (r, &row) in layout.coupled.iter().enumerate() {
                for (c, &col) in layout.coupled.iter().enumerate() {
                    lu[r * k + c] = s[row * m + col];
                }
            }
            let pivots = &mut self.s_pivots[i * m..i * m + k];
            dense_lu_factor(lu, k, pivots).map_err(|_| BvpFailure::Singular)?;
            let s: &[f64] = s;
            let (lu, pivots, layout): (&[f64], &[usize], &StageLayout) = (lu, pivots, layout);
            for c in 0..d {
                for j in 0..STAGES {
                    for a in 0..d {
                        column[j * d + a] = stage_jac[(i * STAGES + j) * d * d + a * d + c];
                    }
                }
                // A component nothing depends on (a running integral) has
                // a zero column, and so does P.
                if column.iter().any(|v| *v != 0.0) {
                    layout.solve(s, lu, pivots, &mut column, &mut self.stage_scratch);
                }
                for r in 0..m {
                    self.p[i * m * d + r * d + c] = column[r];
                }
            }
            // Block row i: −Φ_i δZ_i + δZ_{i+1}, with Φ_i = I + h Σ_j b_j P_ij.
            let row0 = da + i * d;
            for a in 0..d {
                for c in 0..d {
                    let mut phi = if a == c { 1.0 } else { 0.0 };
                    for j in 0..STAGES {
                        phi += h * B[j] * self.p[i * m * d + (j * d + a) * d + c];
                    }
                    self.global.set(row0 + a, i * d + c, -phi);
                }
                self.global.set(row0 + a, (i + 1) * d + a, 1.0);
            }
        }
        let row0 = da + n * d;
        for r in 0..d - da {
            for c in 0..d {
                self.global.set(row0 + r, n * d + c, bc_jac[(da + r) * d + c]);
            }
        }
        self.global.factor().map_err(|_| BvpFailure::Singular)
    }

    /// The Newton step −J⁻¹ r with the factored linearization: (δZ, δK).
    fn step(&self, sol: &Collocation, r: &Residual) -> (Vec<f64>, Vec<f64>) {
        let (d, da) = (self.d, self.da);
        let mut scratch = Vec::new();
        let n = sol.intervals();
        let m = STAGES * d;
        let mut q = vec![0.0; n * m];
        let mut rhs = vec![0.0; d * (n + 1)];
        for (row, g) in rhs[..da].iter_mut().zip(&r.conditions[..da]) {
            *row = -g;
        }
        for i in 0..n {
            let h = sol.x[i + 1] - sol.x[i];
            let qi = &mut q[i * m..(i + 1) * m];
            for (v, r) in qi.iter_mut().zip(&r.stages[i * m..(i + 1) * m]) {
                *v = -r;
            }
            let layout = &self.layouts[i];
            let k = layout.coupled.len();
            layout.solve(
                &self.s_full[i * m * m..(i + 1) * m * m],
                &self.s_lu[i * m * m..i * m * m + k * k],
                &self.s_pivots[i * m..i * m + k],
                qi,
                &mut scratch,
            );
            for a in 0..d {
                let mut rho = -r.continuity[i * d + a];
                for j in 0..STAGES {
                    rho += h * B[j] * qi[j * d + a];
                }
                rhs[da + i * d + a] = rho;
            }
        }
        for (row, g) in rhs[da + n * d..].iter_mut().zip(&r.conditions[da..]) {
            *row = -g;
        }
        self.global.solve(&mut rhs);
        let mut dk = q;
        for i in 0..n {
            for row in 0..m {
                let mut v = dk[i * m + row];
                for c in 0..d {
                    v += self.p[i * m * d + row * d + c] * rhs[i * d + c];
                }
                dk[i * m + row] = v;
            }
        }
        (rhs, dk)
    }

    /// Solves the collocation equations on `sol`'s mesh, starting from `sol`.
    fn solve_mesh(&mut self, sol: &mut Collocation, options: &BvpOptions) -> Result<(), BvpFailure> {
        let d = self.d;
        let newton_tol = (1e-3 * options.tol).clamp(1e-14, 1e-6);
        let (mut stage_jac, mut bc_jac) = (Vec::new(), Vec::new());
        let (mut trial_stage_jac, mut trial_bc_jac) = (Vec::new(), Vec::new());
        // The residual at `sol` when the last trial taken computed it, its
        // Jacobians then in `stage_jac` and `bc_jac`.
        let mut known: Option<Residual> = None;
        let mut lambda: f64 = 1.0;
        let mut previous = f64::INFINITY;
        for _ in 0..options.max_iterations {
            self.iterations += 1;
            let r = match known.take() {
                Some(r) => r,
                None => self.residual(sol, Some((&mut stage_jac, &mut bc_jac)))?,
            };
            self.factor(sol, &stage_jac, &bc_jac)?;
            let (dz, dk) = self.step(sol, &r);
            let scale = scales(sol);
            let norm = scaled_norm(&dz, d, &scale);
            if !norm.is_finite() {
                return Err(BvpFailure::Singular);
            }
            // Converged, or down to rounding (the steps stop shrinking).
            if norm <= newton_tol || (norm < STAGNATION && norm > 0.25 * previous) {
                apply(sol, &dz, &dk, 1.0);
                self.last_step = norm;
                return Ok(());
            }
            // Full steps contracting fast near the solution: Newton's method
            // is in its quadratic phase, and the next iteration's residual
            // judges the step, so it is taken without a trial.
            let quadratic = lambda == 1.0 && norm <= 0.25 * previous && norm < QUADRATIC;
            previous = norm;
            if quadratic {
                apply(sol, &dz, &dk, 1.0);
                continue;
            }
            lambda = (4.0 * lambda).min(1.0);
            // Backtracking on the natural level function ‖J⁻¹ r‖ (the old
            // J): a few halvings, then the shortest finite trial is taken
            // anyway, as SciPy's solve_bvp does, so that a hard stretch is
            // crossed rather than refused; only undefined trials are refused.
            let mut fallback: Option<(Collocation, f64)> = None;
            let mut halvings = 0;
            loop {
                let mut trial = sol.clone();
                apply(&mut trial, &dz, &dk, lambda);
                // The trial's residual with its Jacobians: the next
                // iteration's, when the trial is taken.
                let level = match self.residual(&trial, Some((&mut trial_stage_jac, &mut trial_bc_jac))) {
                    Ok(rt) => {
                        let (simplified, _) = self.step(&trial, &rt);
                        let bar = scaled_norm(&simplified, d, &scale);
                        if bar.is_finite() { Some((bar, rt)) } else { None }
                    }
                    Err(_) => None,
                };
                match level {
                    Some((bar, rt)) if bar <= (1.0 - lambda / 4.0) * norm => {
                        *sol = trial;
                        known = Some(rt);
                        std::mem::swap(&mut stage_jac, &mut trial_stage_jac);
                        std::mem::swap(&mut bc_jac, &mut trial_bc_jac);
                        break;
                    }
                    Some(_) => {
                        fallback = Some((trial, lambda));
                        halvings += 1;
                        if halvings >= 5 {
                            let (trial, taken) = fallback.take().expect("a fallback was just set");
                            *sol = trial;
                            lambda = taken;
                            break;
                        }
                    }
                    None => {}
                }
                lambda /= 2.0;
                if lambda < 1e-6 {
                    match fallback.take() {
                        Some((trial, taken)) => {
                            *sol = trial;
                            lambda = taken;
                            break;
                        }
                        None => return Err(BvpFailure::NoConvergence { iterations: self.iterations, step: norm }),
                    }
                }
            }
        }
        Err(BvpFailure::NoConvergence { iterations: self.iterations, step: previous })
    }
}

/// The stage slopes of an interval by how their component enters the
/// stage equations there, from the stages' Jacobians: *constant* where its
/// row of ∂f/∂z is zero (z' = 0, or a slope that depends on nothing),
/// *passive* where its column is zero (nothing depends on it: a running
/// integral), *coupled* otherwise. Ordered so, the stage matrix S = I − h A
/// ⊗ J is block lower triangular with identity blocks for the constant and
/// the passive slopes, so only the coupled block is factored: a constant's
/// stage slopes are their right-hand sides, and a passive one's follow from
/// the others'. Each list holds the indices j d + c into the 3d slopes.
#[derive(Clone, Debug, Default)]
struct StageLayout {
    constant: Vec<usize>,
    coupled: Vec<usize>,
    passive: Vec<usize>,
}

impl StageLayout {
    /// The lists from the stages' Jacobians (`STAGES` × d²).
    fn classify(&mut self, jacobians: &[f64], d: usize) {
        self.constant.clear();
        self.coupled.clear();
        self.passive.clear();
        let mut kinds = Vec::with_capacity(d);
        for c in 0..d {
            let row = jacobians.chunks(d * d).any(|j| j[c * d..(c + 1) * d].iter().any(|v| *v != 0.0));
            let column = jacobians.chunks(d * d).any(|j| (0..d).any(|a| j[a * d + c] != 0.0));
            kinds.push((row, column));
        }
        for j in 0..STAGES {
            for (c, &kind) in kinds.iter().enumerate() {
                let list = match kind {
                    (false, _) => &mut self.constant,
                    (true, true) => &mut self.coupled,
                    (true, false) => &mut self.passive,
                };
                list.push(j * d + c);
            }
        }
    }

    /// Solves S x = b in place by the blocks: `s` is S (3d × 3d), `lu` and
    /// `pivots` the LU of its coupled block, `t` scratch space.
    fn solve(&self, s: &[f64], lu: &[f64], pivots: &[usize], b: &mut [f64], t: &mut Vec<f64>) {
        let m = b.len();
        // Constant: x = b. Coupled: S_cc x_c = b_c − S_ck x_k.
        t.clear();
        for &row in &self.coupled {
            let s_row = &s[row * m..(row + 1) * m];
            t.push(self.constant.iter().fold(b[row], |v, &k| v - s_row[k] * b[k]));
        }
        if !t.is_empty() {
            dense_lu_solve(lu, t.len(), pivots, t);
        }
        for (&row, &v) in self.coupled.iter().zip(t.iter()) {
            b[row] = v;
        }
        // Passive: x_p = b_p − S_pc x_c − S_pk x_k.
        for &row in &self.passive {
            let s_row = &s[row * m..(row + 1) * m];
            let v = self.coupled.iter().chain(&self.constant).fold(b[row], |v, &c| v - s_row[c] * b[c]);
            b[row] = v;
        }
    }
}

impl Newton<'_> {
    /// The largest scaled residual of the collocation equations at `sol`
    /// (the last Newton step's size where they are not defined).
    fn measured(&mut self, sol: &Collocation) -> f64 {
        match self.residual(sol, None) {
            Ok(r) => r.size(self.d, &scales(sol)),
            Err(_) => self.last_step,
        }
    }
}

/// The quintic Hermite basis on [0, 1] at θ and its derivative in θ, in the
/// order (y₀, h y₀', h² y₀'', y₁, h y₁', h² y₁'').
fn quintic_hermite(t: f64) -> ([f64; 6], [f64; 6]) {
    let (t2, t3) = (t * t, t * t * t);
    let (t4, t5) = (t3 * t, t3 * t2);
    (
        [
            1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
            t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5,
            10.0 * t3 - 15.0 * t4 + 6.0 * t5,
            -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            0.5 * t3 - t4 + 0.5 * t5,
        ],
        [
            -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
            1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
            t - 4.5 * t2 + 6.0 * t3 - 2.5 * t4,
            30.0 * t2 - 60.0 * t3 + 30.0 * t4,
            -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
            1.5 * t2 - 4.0 * t3 + 2.5 * t4,
        ],
    )
}

/// max over nodes and components of |δz_c| / scale_c.
fn scaled_norm(dz: &[f64], d: usize, scale: &[f64]) -> f64 {
    dz.iter().enumerate().fold(0.0f64, |m, (i, v)| if v.is_nan() { f64::NAN } else { m.max(v.abs() / scale[i % d]) })
}

/// sol += λ (δZ, δK).
fn apply(sol: &mut Collocation, dz: &[f64], dk: &[f64], lambda: f64) {
    for (z, d) in sol.z.iter_mut().zip(dz) {
        *z += lambda * d;
    }
    for (k, d) in sol.k.iter_mut().zip(dk) {
        *k += lambda * d;
    }
}

/// Solves the collocation equations on the guess's mesh only (no error
/// control): the first look at whether a start leads anywhere.
///
/// # Errors
///
/// As [`solve`], but never [`BvpFailure::TooManyIntervals`].
pub fn solve_on_mesh(
    system: &mut dyn BvpSystem,
    guess: Collocation,
    options: &BvpOptions,
) -> Result<BvpSolution, BvpFailure> {
    let mut sol = guess;
    let mut newton = Newton::new(system);
    newton.solve_mesh(&mut sol, options)?;
    Ok(BvpSolution {
        collocation: sol,
        error: f64::NAN,
        residual: f64::NAN,
        iterations: newton.iterations,
        rhs_evals: newton.rhs_evals,
        meshes: 1,
        limited: false,
    })
}

/// Solves the boundary-value problem from a guess, refining the mesh until
/// the estimated error at the nodes is within `options.tol` (see the
/// module documentation).
///
/// # Errors
///
/// [`BvpFailure`]: Newton's method failed on a mesh, the equations were
/// undefined or singular where it went, or the tolerance needs more
/// intervals than allowed.
pub fn solve(system: &mut dyn BvpSystem, guess: Collocation, options: &BvpOptions) -> Result<BvpSolution, BvpFailure> {
    let mut newton = Newton::new(system);
    let mut coarse = guess;
    newton.solve_mesh(&mut coarse, options)?;
    let mut meshes = 1;
    let mut best: Option<(Collocation, f64)> = None;
    loop {
        let mut fine = coarse.halved();
        newton.solve_mesh(&mut fine, options)?;
        meshes += 1;
        let error = difference(&coarse, &fine) / (2f64.powi(options.order) - 1.0);
        // Rounding reached: the estimate no longer falls as the mesh is refined.
        let floor = best.as_ref().is_some_and(|(_, e)| error > 0.5 * e);
        if error <= options.tol || floor {
            let (collocation, error) = match best {
                Some((c, e)) if floor && e < error => (c, e),
                _ => (fine, error),
            };
            let residual = newton.measured(&collocation);
            return Ok(BvpSolution {
                collocation,
                error,
                residual,
                iterations: newton.iterations,
                rhs_evals: newton.rhs_evals,
                meshes,
                limited: error > options.tol,
            });
        }
        if best.as_ref().is_none_or(|(_, e)| error < *e) {
            best = Some((fine.clone(), error));
        }
        let n = coarse.intervals();
        let ratio = (error / options.tol).powf(1.0 / f64::from(options.order));
        let wanted = ((n as f64) * ratio * 1.2).ceil() as usize;
        let intervals = wanted.max(n + n.div_ceil(4));
        if 2 * intervals > options.max_intervals {
            return Err(BvpFailure::TooManyIntervals { intervals: fine.intervals(), error });
        }
        coarse = fine.on_mesh(equidistributed(&fine, intervals, options.grading));
        newton.solve_mesh(&mut coarse, options)?;
        meshes += 1;
    }
}

/// max over the coarse nodes of |z_fine − z_coarse| relative to 1 + magnitude.
fn difference(coarse: &Collocation, fine: &Collocation) -> f64 {
    let d = coarse.dim;
    let scale = scales(fine);
    let mut m = 0.0f64;
    for i in 0..=coarse.intervals() {
        let (zc, zf) = (coarse.node(i), fine.node(2 * i));
        for c in 0..d {
            m = m.max((zf[c] - zc[c]).abs() / scale[c]);
        }
    }
    m
}

/// A mesh of `intervals` intervals over `sol`'s span on which
/// |u⁽⁴⁾|^(1/4) has equal integrals (a floor keeps every interval finite).
fn equidistributed(sol: &Collocation, intervals: usize, grading: Grading) -> Vec<f64> {
    let d = sol.dim;
    let n = sol.intervals();
    let (a, b) = (sol.x[0], sol.x[n]);
    let uniform = || grading.mesh(a, b, intervals);
    if n < 2 {
        return uniform();
    }
    let scale = scales(sol);
    let second = basis_second_derivative();
    let h: Vec<f64> = sol.x.windows(2).map(|w| w[1] - w[0]).collect();
    let third: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let k = sol.stages(i);
            (0..d).map(|c| (0..STAGES).map(|j| second[j] * k[j * d + c]).sum::<f64>() / (h[i] * h[i])).collect()
        })
        .collect();
    let mid: Vec<f64> = sol.x.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let mut density: Vec<f64> = (0..n)
        .map(|i| {
            let slope = |p: usize, q: usize| -> f64 {
                (0..d).map(|c| (third[q][c] - third[p][c]).abs() / (mid[q] - mid[p]) / scale[c]).fold(0.0, f64::max)
            };
            let fourth = match i {
                0 => slope(0, 1),
                i if i == n - 1 => slope(n - 2, n - 1),
                i => slope(i - 1, i).max(slope(i, i + 1)),
            };
            fourth.powf(0.25)
        })
        .collect();
    let total: f64 = density.iter().zip(&h).map(|(r, h)| r * h).sum();
    if !(total.is_finite() && total > 0.0) {
        return uniform();
    }
    // No interval above ten times, or below a twentieth of, the uniform
    // size: noise in the estimated derivatives (rounding near a singular
    // end) must not pile the mesh up.
    let mean = total / (b - a);
    for (r, &m) in density.iter_mut().zip(&mid) {
        *r = r.clamp(0.1 * mean, 20.0 * mean) * grading.weight((m - a) / (b - a));
    }
    let cumulative: Vec<f64> = std::iter::once(0.0)
        .chain(density.iter().zip(&h).scan(0.0, |acc, (r, h)| {
            *acc += r * h;
            Some(*acc)
        }))
        .collect();
    let total = cumulative[n];
    let mut mesh = Vec::with_capacity(intervals + 1);
    mesh.push(a);
    let mut i = 0;
    for m in 1..intervals {
        let target = total * m as f64 / intervals as f64;
        while i < n - 1 && cumulative[i + 1] < target {
            i += 1;
        }
        let x = sol.x[i] + (target - cumulative[i]) / density[i];
        mesh.push(x.clamp(sol.x[i], sol.x[i + 1]));
    }
    mesh.push(b);
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y on [0, π/2], y(0) = 0, y(π/2) = 1: y = sin x.
    struct Harmonic;

    impl BvpSystem for Harmonic {
        fn dim(&self) -> usize {
            2
        }
        fn n_start_conditions(&self) -> usize {
            1
        }
        fn rhs(&mut self, _: f64, z: &[f64], f: &mut [f64], j: &mut [f64]) -> Result<(), RhsError> {
            f[0] = z[1];
            f[1] = -z[0];
            j.copy_from_slice(&[0.0, 1.0, -1.0, 0.0]);
            Ok(())
        }
        fn start_conditions(&mut self, z: &[f64], r: &mut [f64], j: &mut [f64]) -> Result<(), RhsError> {
            r[0] = z[0];
            j.copy_from_slice(&[1.0, 0.0]);
            Ok(())
        }
        fn end_conditions(&mut self, z: &[f64], r: &mut [f64], j: &mut [f64]) -> Result<(), RhsError> {
            r[0] = z[0] - 1.0;
            j.copy_from_slice(&[1.0, 0.0]);
            Ok(())
        }
    }

    /// Bratu's problem y'' = −e^y, y(0) = y(1) = 0 (nonlinear, two solutions).
    struct Bratu;

    impl BvpSystem for Bratu {
        fn dim(&self) -> usize {
            2
        }
        fn n_start_conditions(&self) -> usize {
            1
        }
        fn rhs(&mut self, _: f64, z: &[f64], f: &mut [f64], j: &mut [f64]) -> Result<(), RhsError> {
            let e = z[0].exp();
            f[0] = z[1];
            f[1] = -e;
            j.copy_from_slice(&[0.0, 1.0, -e, 0.0]);
            Ok(())
        }
        fn start_conditions(&mut self, z: &[f64], r: &mut [f64], j: &mut [f64]) -> Result<(), RhsError> {
            r[0] = z[0];
            j.copy_from_slice(&[1.0, 0.0]);
            Ok(())
        }
        fn end_conditions(&mut self, z: &[f64], r: &mut [f64], j: &mut [f64]) -> Result<(), RhsError> {
            r[0] = z[0];
            j.copy_from_slice(&[1.0, 0.0]);
            Ok(())
        }
    }

    fn line(n: usize, a: f64, b: f64, ya: f64, yb: f64) -> Collocation {
        let mesh: Vec<f64> = (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect();
        let slope = (yb - ya) / (b - a);
        Collocation::from_function(2, mesh, &mut |x, z, dz| {
            z.copy_from_slice(&[ya + slope * (x - a), slope]);
            dz.copy_from_slice(&[slope, 0.0]);
        })
    }

    #[test]
    fn the_nodes_converge_at_order_six() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let options = BvpOptions { tol: 1e-12, ..BvpOptions::default() };
        let mut errors = Vec::new();
        for n in [4, 8] {
            let sol = solve_on_mesh(&mut Harmonic, line(n, 0.0, half_pi, 0.0, 1.0), &options).expect("solves");
            let c = &sol.collocation;
            let e = (0..=n).map(|i| (c.node(i)[0] - c.x[i].sin()).abs()).fold(0.0, f64::max);
            errors.push(e);
        }
        let order = (errors[0] / errors[1]).log2();
        assert!(order > 5.5, "observed order {order} from {errors:?}");
    }

    #[test]
    fn between_the_nodes_the_quintic_converges_at_order_six_and_the_cubic_at_four() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let options = BvpOptions { tol: 1e-12, ..BvpOptions::default() };
        // The largest errors of y on the cubic, and of y and y' on the quintic.
        let mut errors = Vec::new();
        for n in [4, 8] {
            let sol = solve_on_mesh(&mut Harmonic, line(n, 0.0, half_pi, 0.0, 1.0), &options).expect("solves");
            let c = &sol.collocation;
            let (mut value, mut slope) = ([0.0; 2], [0.0; 2]);
            let mut worst = [0.0f64; 3];
            for i in 0..n {
                // y'' = −y at the nodes.
                let acc = [[-c.node(i)[0]], [-c.node(i + 1)[0]]];
                for theta in [0.25, 0.5, 0.75] {
                    let x = c.x[i] + theta * (c.x[i + 1] - c.x[i]);
                    c.eval_in(i, theta, &mut value, &mut slope);
                    worst[0] = worst[0].max((value[0] - x.sin()).abs());
                    c.eval_second_order(i, theta, 1, [&acc[0], &acc[1]], &mut value, &mut slope);
                    worst[1] = worst[1].max((value[0] - x.sin()).abs());
                    worst[2] = worst[2].max((value[1] - x.cos()).abs());
                }
            }
            errors.push(worst);
        }
        let order = |k: usize| (errors[0][k] / errors[1][k]).log2();
        assert!((3.5..4.5).contains(&order(0)), "the cubic's order {} from {errors:?}", order(0));
        assert!(order(1) > 5.5, "the quintic's order {} from {errors:?}", order(1));
        assert!(order(2) > 4.5, "the quintic's slope's order {} from {errors:?}", order(2));
        assert!(errors[1][1] < 1e-2 * errors[1][0], "{errors:?}");
    }

    #[test]
    fn the_error_control_meets_the_tolerance() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let options = BvpOptions { tol: 1e-12, ..BvpOptions::default() };
        let sol = solve(&mut Harmonic, line(3, 0.0, half_pi, 0.0, 1.0), &options).expect("solves");
        let c = &sol.collocation;
        let e = (0..=c.intervals()).map(|i| (c.node(i)[0] - c.x[i].sin()).abs()).fold(0.0, f64::max);
        assert!(e < 1e-12, "error {e} with {} intervals", c.intervals());
        assert!(sol.error <= 1e-12);
        let mut value = [0.0; 2];
        let mut slope = [0.0; 2];
        c.eval(0.3, &mut value, &mut slope);
        assert!(
            (value[0] - 0.3f64.sin()).abs() < 1e-7 && (slope[0] - 0.3f64.cos()).abs() < 1e-6,
            "{value:?} {slope:?}"
        );
    }

    #[test]
    fn a_nonlinear_problem_converges_from_a_straight_line() {
        // The lower solution of Bratu's problem: y = −2 ln(cosh(θ(x − 1/2))/cosh(θ/4)),
        // θ = √2 cosh(θ/4)·… solved here by its maximum: y(1/2) ≈ 0.140539.
        let options = BvpOptions { tol: 1e-10, ..BvpOptions::default() };
        let sol = solve(&mut Bratu, line(4, 0.0, 1.0, 0.0, 0.0), &options).expect("solves");
        let mut value = [0.0; 2];
        let mut slope = [0.0; 2];
        sol.collocation.eval(0.5, &mut value, &mut slope);
        assert!((value[0] - 0.140_539_1).abs() < 1e-6, "y(1/2) = {}", value[0]);
    }
}
