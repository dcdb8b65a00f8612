//! Equilibria and small oscillations on a constraint manifold.
//!
//! A constrained system M q'' = F + Gᵀλ, G q'' = γ is at rest at q when the
//! constraints hold there (g_k(q) = 0 for a holonomic one; c_k(q, 0) = 0 for
//! a velocity constraint) and F(q, 0) + Gᵀλ = 0 for some λ: the applied
//! forces are balanced by constraint forces. [`OnManifold`] presents such a
//! system to the ordinary analyses as a [`MechanicalSystem`] over the same
//! coordinates, whose static "forcing" is the smooth residual
//!
//! ```text
//! r(q) = F + Gᵀ ν,    ν = λ − κ μ,    λ = −A G F,    μ = A v,    A = (G Gᵀ)⁻¹
//! ```
//!
//! with v the constraint values. F + Gᵀλ = P F is the applied force
//! projected onto the directions the constraints allow (P = I − GᵀAG), and
//! −κ Gᵀ μ is κ times the Gauss–Newton step back to the manifold, so r = 0
//! exactly at the equilibria on the manifold. κ (a stiffness: typical force
//! per coordinate scale) only balances the two parts for the search's
//! tolerances. The starts of the search are first placed on the manifold
//! (Gauss–Newton steps on v = 0). The multi-start search, the deduplication and the detection
//! of families then work unchanged: a velocity constraint leaves a family of
//! equilibria along the directions it forbids at rest (the rolling cylinder
//! rests at the bottom at every angle of its own).
//!
//! The linearization is restricted to the allowed directions
//! ([`MechanicalSystem::allowed_directions`]: Z, an orthonormal basis of the
//! null space of G), where
//!
//! ```text
//! Zᵀ M Z a'' + Zᵀ C Z a' + Zᵀ (K − Σ_k λ_k ∂G_k/∂q) Z a = 0,      K = −∂F/∂q
//! ```
//!
//! and −Zᵀ ∂r/∂q Z is exactly that stiffness, because the other terms of ∂r/∂q
//! lie in the row space of G. The curvature of a holonomic constraint enters
//! through the multiplier (the pendulum's restoring force in Cartesian
//! coordinates comes entirely from λ H). For a velocity constraint the same
//! formula gives the linearized motion in the allowed directions.

use nalgebra::{DMatrix, DVector};

use super::AnalysisError;
use super::system::{MechanicalSystem, coordinate_scale};
use crate::numeric::linalg::{cholesky_factor, cholesky_substitute};

/// A mechanical system with constraints, evaluated at rest.
pub trait ConstrainedSystem: MechanicalSystem {
    /// The number of constraints m.
    fn n_constraints(&self) -> usize;
    /// Writes the constraints at rest at `q` into `out`, in the layout of
    /// [`ConstraintLayout`]: the values v (g_k(q), or c_k(q, 0) for a velocity
    /// constraint), their gradients ∂v_k/∂q_b, the rows G_ka, and the row
    /// derivatives ∂G_ka/∂q_b.
    fn constraints_at_rest(&mut self, q: &[f64], out: &mut [f64]);
}

/// Where each part of [`ConstrainedSystem::constraints_at_rest`]'s output lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConstraintLayout {
    /// The number of coordinates n.
    pub n: usize,
    /// The number of constraints m.
    pub m: usize,
}

impl ConstraintLayout {
    /// The total length: m + 2mn + mn².
    pub fn len(&self) -> usize {
        self.m * (1 + 2 * self.n + self.n * self.n)
    }

    /// Whether there are no constraints.
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }

    /// v_k at index k.
    pub fn value(&self, k: usize) -> usize {
        k
    }

    /// ∂v_k/∂q_b at this index.
    pub fn gradient(&self, k: usize, b: usize) -> usize {
        self.m + k * self.n + b
    }

    /// G_ka at this index.
    pub fn row(&self, k: usize, a: usize) -> usize {
        self.m * (1 + self.n) + k * self.n + a
    }

    /// ∂G_ka/∂q_b at this index.
    pub fn row_derivative(&self, k: usize, a: usize, b: usize) -> usize {
        self.m * (1 + 2 * self.n) + (k * self.n + a) * self.n + b
    }
}

/// The most Gauss–Newton steps taken to place a start on the manifold.
const PLACEMENT_ITERATIONS: usize = 60;
/// A start is on the manifold when max |v| is below this times |∂v/∂q| |q|.
const PLACEMENT_TOLERANCE: f64 = 1e-12;

/// A constrained system seen by the analyses: equilibria on the manifold,
/// linearization in the allowed directions (see the module documentation).
///
/// The residual and its Jacobian are evaluated without allocating: the
/// Gram matrix G Gᵀ is factored once per configuration (Cholesky) and
/// applied by substitution.
pub struct OnManifold<'s, S: ?Sized> {
    /// The constrained system.
    system: &'s mut S,
    /// The shape of the constraint output.
    layout: ConstraintLayout,
    /// The stiffness that weighs the distance to the manifold against the forces.
    kappa: f64,
    /// The largest force found about q = 0 (see [`OnManifold::new`]).
    force_scale: f64,
    /// Scratch for the constraint output.
    constraints: Vec<f64>,
    /// The Cholesky factor of G Gᵀ at the last configuration (m×m).
    gram: Vec<f64>,
    /// ν = λ − κ μ = −(G Gᵀ)⁻¹ (G F + κ v) at the last configuration.
    nu: Vec<f64>,
    /// Scratch of length m.
    work: Vec<f64>,
    /// Scratch for F, ∂F/∂q and ∂F/∂q'.
    forcing: Vec<f64>,
    /// Scratch for ∂F/∂q and ∂F/∂q' (n² each).
    jacobians: (Vec<f64>, Vec<f64>),
}

impl<'s, S: ConstrainedSystem + ?Sized> OnManifold<'s, S> {
    /// Wraps `system`; κ is set from the largest force found at q = 0 and one
    /// coordinate scale from it along each coordinate, per coordinate scale.
    pub fn new(system: &'s mut S) -> Self {
        let n = system.n_coords();
        let layout = ConstraintLayout { n, m: system.n_constraints() };
        let scales: Vec<f64> = (0..n).map(|a| coordinate_scale(&*system, a)).collect();
        let (mut force, mut probe, mut out) = (0.0_f64, vec![0.0; n], vec![0.0; n]);
        let zero = vec![0.0; n];
        for b in 0..=n {
            for sign in [-1.0, 1.0] {
                probe.fill(0.0);
                if b < n {
                    probe[b] = sign * scales[b];
                }
                system.forcing(&probe, &zero, &mut out);
                force = out.iter().filter(|f| f.is_finite()).fold(force, |acc, f| acc.max(f.abs()));
            }
        }
        let length = scales.iter().sum::<f64>() / n.max(1) as f64;
        let kappa = if force > 0.0 { force / length } else { 1.0 / length };
        let m = layout.m;
        OnManifold {
            system,
            layout,
            kappa,
            force_scale: force,
            constraints: vec![0.0; layout.len()],
            gram: vec![0.0; m * m],
            nu: vec![0.0; m],
            work: vec![0.0; m],
            forcing: vec![0.0; n],
            jacobians: (vec![0.0; n * n], vec![0.0; n * n]),
        }
    }

    /// G_ka at the last configuration.
    fn row(&self, k: usize, a: usize) -> f64 {
        self.constraints[self.layout.row(k, a)]
    }

    /// ∂G_ka/∂q_b at the last configuration.
    fn row_derivative(&self, k: usize, a: usize, b: usize) -> f64 {
        self.constraints[self.layout.row_derivative(k, a, b)]
    }

    /// Evaluates the constraints at `q`, factors G Gᵀ and solves for ν;
    /// false where the rows are dependent or something is not finite.
    fn balance(&mut self, q: &[f64], forcing: &[f64]) -> bool {
        let ConstraintLayout { n, m } = self.layout;
        self.system.constraints_at_rest(q, &mut self.constraints);
        if self.constraints.iter().any(|x| !x.is_finite()) {
            return false;
        }
        for k in 0..m {
            for l in 0..m {
                self.gram[k * m + l] = (0..n).map(|a| self.row(k, a) * self.row(l, a)).sum();
            }
        }
        if cholesky_factor(&mut self.gram, m, GRAM_TOLERANCE).is_err() {
            return false;
        }
        for k in 0..m {
            let pushed: f64 = (0..n).map(|a| self.row(k, a) * forcing[a]).sum();
            self.nu[k] = -(pushed + self.kappa * self.constraints[self.layout.value(k)]);
        }
        cholesky_substitute(&self.gram, &mut self.nu, m);
        self.nu.iter().all(|x| x.is_finite())
    }

    /// The Jacobian ∂r/∂q (row-major) from F and ∂F/∂q, after [`Self::balance`]:
    /// ∂r/∂q_b = ∂F/∂q_b + (∂G/∂q_b)ᵀ ν + Gᵀ ∂ν/∂q_b with
    /// ∂ν/∂q_b = −A (∂G/∂q_b F + G ∂F/∂q_b + κ ∂v/∂q_b + (∂G/∂q_b Gᵀ + G ∂G/∂q_bᵀ) ν).
    fn residual_jacobian(&mut self, forcing: &[f64], dfdq: &[f64], out: &mut [f64]) {
        let ConstraintLayout { n, m } = self.layout;
        let mut d_nu = std::mem::take(&mut self.work);
        for b in 0..n {
            for k in 0..m {
                let mut inner = self.kappa * self.constraints[self.layout.gradient(k, b)];
                for a in 0..n {
                    inner += self.row_derivative(k, a, b) * forcing[a] + self.row(k, a) * dfdq[a * n + b];
                }
                for l in 0..m {
                    let d_gram: f64 = (0..n)
                        .map(|a| {
                            self.row_derivative(k, a, b) * self.row(l, a)
                                + self.row(k, a) * self.row_derivative(l, a, b)
                        })
                        .sum();
                    inner += d_gram * self.nu[l];
                }
                d_nu[k] = -inner;
            }
            cholesky_substitute(&self.gram, &mut d_nu, m);
            for a in 0..n {
                let constraint: f64 =
                    (0..m).map(|k| self.row_derivative(k, a, b) * self.nu[k] + self.row(k, a) * d_nu[k]).sum();
                out[a * n + b] = dfdq[a * n + b] + constraint;
            }
        }
        self.work = d_nu;
    }

    /// The multipliers λ = −(G Gᵀ)⁻¹ G F(q, 0): at an equilibrium on the
    /// manifold, the constraint forces Gᵀλ that hold the system at rest (with
    /// the sign convention M q'' = F + Gᵀλ); `None` where the constraints are
    /// dependent or something is not finite. A constraint force below
    /// [`ROUND_OFF_FORCE`] of the typical force is round-off, reported as 0.
    pub fn constraint_forces(&mut self, q: &[f64]) -> Option<Vec<f64>> {
        let ConstraintLayout { n, m } = self.layout;
        let mut forcing = std::mem::take(&mut self.forcing);
        self.system.forcing(q, &vec![0.0; n], &mut forcing);
        let balanced = self.balance(q, &forcing);
        let mut lambda: Vec<f64> = (0..m).map(|k| -(0..n).map(|a| self.row(k, a) * forcing[a]).sum::<f64>()).collect();
        self.forcing = forcing;
        if !balanced {
            return None;
        }
        cholesky_substitute(&self.gram, &mut lambda, m);
        for (k, l) in lambda.iter_mut().enumerate() {
            let row_size = (0..n).map(|a| self.row(k, a).powi(2)).sum::<f64>().sqrt();
            if l.abs() * row_size <= ROUND_OFF_FORCE * self.force_scale {
                *l = 0.0;
            }
        }
        lambda.iter().all(|x| x.is_finite()).then_some(lambda)
    }

    /// P c for each column c of the n×n row-major `matrix`, in place (P = I − Gᵀ A G), after [`Self::balance`].
    fn project_columns(&mut self, matrix: &mut [f64]) {
        let ConstraintLayout { n, m } = self.layout;
        let mut w = std::mem::take(&mut self.work);
        for b in 0..n {
            for (k, w_k) in w.iter_mut().enumerate() {
                *w_k = (0..n).map(|a| self.row(k, a) * matrix[a * n + b]).sum();
            }
            cholesky_substitute(&self.gram, &mut w, m);
            for a in 0..n {
                matrix[a * n + b] -= (0..m).map(|k| self.row(k, a) * w[k]).sum::<f64>();
            }
        }
        self.work = w;
    }
}

/// A constraint force |λ_k G_k| below this times the typical force is round-off.
pub const ROUND_OFF_FORCE: f64 = 1e-12;

/// Rows whose Gram matrix has a squared pivot below this (relative to its
/// largest diagonal entry) are dependent.
const GRAM_TOLERANCE: f64 = 1e-20;

impl<S: ConstrainedSystem + ?Sized> MechanicalSystem for OnManifold<'_, S> {
    fn n_coords(&self) -> usize {
        self.layout.n
    }

    fn is_angle(&self, a: usize) -> bool {
        self.system.is_angle(a)
    }

    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
        self.system.mass_matrix(q, out);
    }

    /// The residual r: zero exactly at an equilibrium on the manifold (at a
    /// non-zero velocity, the same projection of F(q, q')).
    fn forcing(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.system.forcing(q, qd, out);
        let mut forcing = std::mem::take(&mut self.forcing);
        forcing.copy_from_slice(out);
        if self.balance(q, &forcing) {
            let (n, m) = (self.layout.n, self.layout.m);
            for a in 0..n {
                out[a] += (0..m).map(|k| self.row(k, a) * self.nu[k]).sum::<f64>();
            }
        } else {
            out.fill(f64::NAN);
        }
        self.forcing = forcing;
    }

    fn forcing_jacobians(&mut self, q: &[f64], qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        let (mut jf, mut cf) = std::mem::take(&mut self.jacobians);
        let mut forcing = std::mem::take(&mut self.forcing);
        self.system.forcing(q, qd, &mut forcing);
        self.system.forcing_jacobians(q, qd, &mut jf, &mut cf);
        if self.balance(q, &forcing) {
            self.residual_jacobian(&forcing, &jf, dfdq);
            // ∂r/∂q' = P ∂F/∂q'.
            dfdqd.copy_from_slice(&cf);
            self.project_columns(dfdqd);
        } else {
            dfdq.fill(f64::NAN);
            dfdqd.fill(f64::NAN);
        }
        self.forcing = forcing;
        self.jacobians = (jf, cf);
    }

    fn scale(&self, a: usize) -> f64 {
        self.system.scale(a)
    }

    /// The inputs act as on the system itself; the linearization projects
    /// their forces onto the allowed directions.
    fn n_inputs(&self) -> usize {
        self.system.n_inputs()
    }

    fn input_jacobian(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> bool {
        self.system.input_jacobian(q, qd, out)
    }

    /// Gauss–Newton steps q ← q − (∂v/∂q)⁺ v onto the manifold v(q) = 0 (a
    /// start far away lands near the closest point of the manifold); the
    /// start is left as it was if they do not converge.
    fn place_start(&mut self, q: &mut [f64]) {
        let ConstraintLayout { n, m } = self.layout;
        let mut x = DVector::from_column_slice(q);
        for _ in 0..PLACEMENT_ITERATIONS {
            self.system.constraints_at_rest(x.as_slice(), &mut self.constraints);
            if self.constraints.iter().any(|c| !c.is_finite()) {
                return;
            }
            let values = DVector::from_fn(m, |k, _| self.constraints[self.layout.value(k)]);
            let gradients = DMatrix::from_fn(m, n, |k, b| self.constraints[self.layout.gradient(k, b)]);
            let size = gradients.amax() * x.amax().max(1.0);
            if values.amax() <= PLACEMENT_TOLERANCE * size.max(f64::MIN_POSITIVE) {
                q.copy_from_slice(x.as_slice());
                return;
            }
            let Ok(step) = gradients.svd(true, true).solve(&values, 1e-12) else { return };
            x -= step;
        }
    }

    fn allowed_directions(&mut self, q: &[f64]) -> Result<Option<DMatrix<f64>>, AnalysisError> {
        let ConstraintLayout { n, m } = self.layout;
        self.system.constraints_at_rest(q, &mut self.constraints);
        if self.constraints.iter().any(|x| !x.is_finite()) {
            return Err(AnalysisError::NonFinite { kernel: "constraint rows", q: q.to_vec() });
        }
        let rows = DMatrix::from_fn(m, n, |k, a| self.constraints[self.layout.row(k, a)]);
        null_space(&rows).map(Some).ok_or_else(|| AnalysisError::DependentConstraints { q: q.to_vec() })
    }
}

/// An orthonormal basis of the null space of the m×n matrix `g`, from the
/// SVD of `g` padded with zero rows to n×n; `None` when `g` has rank below m.
fn null_space(g: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (m, n) = g.shape();
    if m == 0 {
        return Some(DMatrix::identity(n, n));
    }
    let mut padded = DMatrix::zeros(n.max(m), n);
    padded.view_mut((0, 0), (m, n)).copy_from(g);
    let svd = padded.svd(false, true);
    let v_t = svd.v_t?;
    let largest = svd.singular_values.iter().fold(0.0f64, |a, &x| a.max(x));
    let tolerance = 1e-10 * largest.max(f64::MIN_POSITIVE);
    let independent = (0..n).filter(|&i| svd.singular_values[i] > tolerance).count();
    if independent < m {
        return None;
    }
    let free: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= tolerance).collect();
    let mut basis = DMatrix::zeros(n, free.len());
    for (j, &i) in free.iter().enumerate() {
        basis.set_column(j, &v_t.row(i).transpose());
    }
    Some(basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{SearchOptions, Stability, find_equilibria, normal_modes};

    /// A hand-written constrained system: M diagonal, F constant or linear,
    /// constraints given by closures.
    struct Hand {
        /// Diagonal masses.
        mass: Vec<f64>,
        /// F(q) at rest.
        forcing: fn(&[f64]) -> Vec<f64>,
        /// ∂F/∂q at rest, row-major.
        stiffness: fn(&[f64]) -> Vec<f64>,
        /// Writes the constraint output.
        constraints: fn(&[f64], &mut [f64]),
        /// m.
        m: usize,
        /// Which coordinates are angles.
        angles: Vec<bool>,
    }

    impl MechanicalSystem for Hand {
        fn n_coords(&self) -> usize {
            self.mass.len()
        }
        fn is_angle(&self, a: usize) -> bool {
            self.angles[a]
        }
        fn mass_matrix(&mut self, _q: &[f64], out: &mut [f64]) {
            let n = self.mass.len();
            out.fill(0.0);
            for a in 0..n {
                out[a * n + a] = self.mass[a];
            }
        }
        fn forcing(&mut self, q: &[f64], _qd: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&(self.forcing)(q));
        }
        fn forcing_jacobians(&mut self, q: &[f64], _qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
            dfdq.copy_from_slice(&(self.stiffness)(q));
            dfdqd.fill(0.0);
        }
        fn scale(&self, _a: usize) -> f64 {
            2.0
        }
    }

    impl ConstrainedSystem for Hand {
        fn n_constraints(&self) -> usize {
            self.m
        }
        fn constraints_at_rest(&mut self, q: &[f64], out: &mut [f64]) {
            (self.constraints)(q, out);
        }
    }

    const G: f64 = 9.81;
    const L: f64 = 0.8;

    /// A pendulum of mass 1.5 in Cartesian coordinates: x² + y² = L².
    fn cartesian_pendulum() -> Hand {
        Hand {
            mass: vec![1.5, 1.5],
            forcing: |_| vec![0.0, -1.5 * G],
            stiffness: |_| vec![0.0; 4],
            constraints: |q, out| {
                let layout = ConstraintLayout { n: 2, m: 1 };
                out[layout.value(0)] = q[0] * q[0] + q[1] * q[1] - L * L;
                for a in 0..2 {
                    out[layout.gradient(0, a)] = 2.0 * q[a];
                    out[layout.row(0, a)] = 2.0 * q[a];
                    for b in 0..2 {
                        out[layout.row_derivative(0, a, b)] = if a == b { 2.0 } else { 0.0 };
                    }
                }
            },
            m: 1,
            angles: vec![false, false],
        }
    }

    #[test]
    fn a_cartesian_pendulum_rests_at_the_bottom_and_swings_with_g_over_l() {
        let mut pendulum = cartesian_pendulum();
        let mut system = OnManifold::new(&mut pendulum);
        let set = find_equilibria(&mut system, &SearchOptions::default()).expect("search");
        assert!(set.continuum.is_none() && set.singular.is_empty(), "{set:?}");
        assert_eq!(set.points.len(), 2, "{:?}", set.points);
        let (bottom, top) = (&set.points[0], &set.points[1]);
        assert_eq!(bottom.stability, Stability::Stable);
        assert!(bottom.q[0].abs() < 1e-12 && (bottom.q[1] + L).abs() < 1e-12, "{:?}", bottom.q);
        assert_eq!(bottom.frequencies.len(), 1);
        assert!((bottom.frequencies[0] - (G / L).sqrt()).abs() < 1e-10, "{:?}", bottom.frequencies);
        assert_eq!(bottom.eigenvalues.len(), 2);
        assert_eq!(top.stability, Stability::Unstable);
        assert!(top.q[0].abs() < 1e-12 && (top.q[1] - L).abs() < 1e-12, "{:?}", top.q);
        let modes = normal_modes(&mut system, &bottom.q).expect("modes");
        assert_eq!(modes.modes.len(), 1);
        assert!((modes.modes[0].omega - (G / L).sqrt()).abs() < 1e-10);
        // The swing is along x; its modal mass is the bob's.
        assert_eq!(modes.modes[0].shape, vec![1.0, 0.0]);
        assert!((modes.modes[0].mass_normalized[0] - 1.0 / 1.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn the_rod_holds_the_weight_at_the_bottom_and_pushes_it_up_at_the_top() {
        let mut pendulum = cartesian_pendulum();
        let mut system = OnManifold::new(&mut pendulum);
        // The force on the bob is λ (2x, 2y): at (0, ∓L) it balances (0, −m g).
        let bottom = system.constraint_forces(&[0.0, -L]).expect("regular");
        assert!((bottom[0] + 1.5 * G / (2.0 * L)).abs() < 1e-12, "{bottom:?}");
        let top = system.constraint_forces(&[0.0, L]).expect("regular");
        assert!((top[0] - 1.5 * G / (2.0 * L)).abs() < 1e-12, "{top:?}");
        assert_eq!(system.constraint_forces(&[0.0, 0.0]), None);
    }

    #[test]
    fn off_the_vertical_the_residual_is_the_tangential_weight() {
        let mut pendulum = cartesian_pendulum();
        let mut system = OnManifold::new(&mut pendulum);
        let angle: f64 = 0.3;
        let q = [L * angle.sin(), -L * angle.cos()];
        let mut r = [0.0; 2];
        system.forcing(&q, &[0.0; 2], &mut r);
        let tangential = (r[0] * r[0] + r[1] * r[1]).sqrt();
        assert!((tangential - 1.5 * G * angle.sin()).abs() < 1e-12, "{r:?}");
        // The analytic Jacobian agrees with central differences off the manifold too.
        let q = [0.3, -0.5];
        let (mut jacobian, mut damping) = ([0.0; 4], [0.0; 4]);
        system.forcing_jacobians(&q, &[0.0; 2], &mut jacobian, &mut damping);
        for b in 0..2 {
            let h = 1e-6;
            let (mut plus, mut minus) = ([0.0; 2], [0.0; 2]);
            let mut shifted = q;
            shifted[b] += h;
            system.forcing(&shifted, &[0.0; 2], &mut plus);
            shifted[b] -= 2.0 * h;
            system.forcing(&shifted, &[0.0; 2], &mut minus);
            for a in 0..2 {
                let difference = (plus[a] - minus[a]) / (2.0 * h);
                assert!((jacobian[a * 2 + b] - difference).abs() < 1e-6 * (1.0 + difference.abs()), "{a}{b}");
            }
        }
    }

    /// A cylinder of mass 1 and radius 0.2 rolling inside one of radius 1:
    /// coordinates (θ, φ), T = ½(R − r)²θ'² + ¼r²φ'², velocity constraint
    /// (R − r)θ' + rφ' = 0.
    fn rolling_cylinder() -> Hand {
        Hand {
            mass: vec![0.64, 0.02],
            forcing: |q| vec![-G * 0.8 * q[0].sin(), 0.0],
            stiffness: |q| vec![-G * 0.8 * q[0].cos(), 0.0, 0.0, 0.0],
            constraints: |_, out| {
                let layout = ConstraintLayout { n: 2, m: 1 };
                out.fill(0.0);
                out[layout.row(0, 0)] = 0.8;
                out[layout.row(0, 1)] = 0.2;
            },
            m: 1,
            angles: vec![true, true],
        }
    }

    #[test]
    fn a_velocity_constraint_leaves_a_family_with_the_rolling_frequency() {
        let mut cylinder = rolling_cylinder();
        let mut system = OnManifold::new(&mut cylinder);
        let set = find_equilibria(&mut system, &SearchOptions::default()).expect("search");
        let continuum = set.continuum.expect("a family along phi");
        let stable: Vec<_> =
            continuum.branches.iter().filter(|b| b.representative.stability == Stability::Stable).collect();
        assert_eq!(stable.len(), 1, "{:?}", continuum.branches);
        let bottom = &stable[0].representative;
        assert!(bottom.q[0].abs() < 1e-12, "{:?}", bottom.q);
        assert_eq!(stable[0].free_coords, vec![1]);
        let omega_squared = 2.0 * G / (3.0 * 0.8);
        assert!((bottom.frequencies[0] - omega_squared.sqrt()).abs() < 1e-10, "{:?}", bottom.frequencies);
    }

    #[test]
    fn dependent_rows_are_an_error() {
        let mut pendulum = cartesian_pendulum();
        let mut system = OnManifold::new(&mut pendulum);
        assert_eq!(
            system.allowed_directions(&[0.0, 0.0]),
            Err(AnalysisError::DependentConstraints { q: vec![0.0, 0.0] })
        );
        let mut r = [0.0; 2];
        system.forcing(&[0.0, 0.0], &[0.0; 2], &mut r);
        assert!(r.iter().all(|x| x.is_nan()));
    }

    #[test]
    fn the_null_space_of_no_rows_is_everything() {
        let basis = null_space(&DMatrix::zeros(0, 3)).expect("basis");
        assert_eq!(basis, DMatrix::identity(3, 3));
        let g = DMatrix::from_row_slice(1, 2, &[3.0, 4.0]);
        let z = null_space(&g).expect("basis");
        assert!((g * &z).amax() < 1e-15 && (z.norm() - 1.0).abs() < 1e-15);
    }
}

/// The multipliers at rest (see [`OnManifold::constraint_forces`]) at each
/// point of `set`, then at each family's representative: empty vectors for
/// a system without constraints, or where they are not determined.
pub fn multipliers_at_rest(
    mechanics: &mut super::CompiledMechanics,
    set: &super::EquilibriumSet,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let representatives: Vec<&[f64]> =
        set.continuum.iter().flat_map(|c| c.branches.iter().map(|b| b.representative.q.as_slice())).collect();
    if mechanics.n_constraints() == 0 {
        return (vec![Vec::new(); set.points.len()], vec![Vec::new(); representatives.len()]);
    }
    let mut system = OnManifold::new(mechanics);
    let mut at = |q: &[f64]| system.constraint_forces(q).unwrap_or_default();
    let points = set.points.iter().map(|p| at(&p.q)).collect();
    let families = representatives.into_iter().map(&mut at).collect();
    (points, families)
}
