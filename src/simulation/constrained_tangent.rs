//! The tangent equations of a system with constraints, for Lyapunov
//! exponents: the motion y = (q, q') on the constraint manifold with k
//! tangent vectors δ kept in the manifold's tangent space.
//!
//! The right-hand side of a constrained system solves the saddle-point
//! system of M, G, F and γ at every state, so its derivative is not one
//! symbolic kernel as in [`super::tangent`]: here J δ is the central
//! difference (f(y + hδ) − f(y − hδ)) / 2h, with h = ε^⅓ · max(1, |y|∞)/|δ|
//! (a relative error of about 10⁻¹⁰ in J δ, far below what Lyapunov
//! exponents resolve). The constraint functions Φ(y) — every holonomic
//! g_k, then every constraint's velocity form — vanish on the manifold, so
//! its tangent space is the null space of ∂Φ/∂y; after every step the state
//! is projected back onto the manifold (as in a run) and each tangent
//! vector onto that null space, so no exponent of the drift off the
//! constraints enters the spectrum.

use nalgebra::DMatrix;

use super::constrained::ConstrainedRhs;
use crate::numeric::ode::{OdeSystem, RhsError};

/// The cube root of the machine epsilon: the relative step of a central difference.
const STEP: f64 = 6.055_454_452_393_343e-6;
/// Singular values of ∂Φ/∂y below this times the largest count as zero.
const RANK_TOLERANCE: f64 = 1e-10;

/// y = (q, q') of a constrained system with k tangent vectors.
pub struct ConstrainedTangentFlow<'a> {
    rhs: ConstrainedRhs<'a>,
    /// The state's dimension 2n.
    d: usize,
    k: usize,
    probe: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
}

impl<'a> ConstrainedTangentFlow<'a> {
    /// The flow of `rhs` with `k` tangent vectors.
    pub fn new(rhs: ConstrainedRhs<'a>, k: usize) -> ConstrainedTangentFlow<'a> {
        let d = rhs.dim();
        ConstrainedTangentFlow { rhs, d, k, probe: vec![0.0; d], plus: vec![0.0; d], minus: vec![0.0; d] }
    }

    /// An orthonormal basis (rows of length 2n) of the directions across
    /// the manifold at (t, y): the row space of ∂Φ/∂y, by central
    /// differences of the constraint functions.
    fn normals(&mut self, t: f64, y: &[f64]) -> Vec<Vec<f64>> {
        let d = self.d;
        let mut columns: Vec<Vec<f64>> = Vec::with_capacity(d);
        let mut probe = y[..d].to_vec();
        for j in 0..d {
            let h = STEP * y[j].abs().max(1.0);
            probe[j] = y[j] + h;
            let plus = self.rhs.constraint_values(t, &probe);
            probe[j] = y[j] - h;
            let minus = self.rhs.constraint_values(t, &probe);
            probe[j] = y[j];
            columns.push(plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * h)).collect());
        }
        let rows = columns.first().map_or(0, Vec::len);
        if rows == 0 {
            return Vec::new();
        }
        let jacobian = DMatrix::from_fn(rows, d, |i, j| columns[j][i]);
        let svd = jacobian.svd(false, true);
        let Some(v_t) = svd.v_t else { return Vec::new() };
        let largest = svd.singular_values.iter().fold(0.0_f64, |a, &s| a.max(s));
        (0..svd.singular_values.len())
            .filter(|&i| svd.singular_values[i] > RANK_TOLERANCE * largest)
            .map(|i| v_t.row(i).iter().copied().collect())
            .collect()
    }

    /// The dimension of the manifold's tangent space at (t, y).
    pub fn manifold_dimension(&mut self, t: f64, y: &[f64]) -> usize {
        self.d - self.normals(t, y).len()
    }

    /// Takes each of the vectors (one after the other, each of length 2n)
    /// into the tangent space at (t, y); returns the largest change
    /// relative to its vector's length.
    pub fn project_tangents(&mut self, t: f64, y: &[f64], vectors: &mut [f64]) -> f64 {
        let normals = self.normals(t, y);
        let mut largest = 0.0_f64;
        for v in vectors.chunks_mut(self.d) {
            let length = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mut moved = 0.0;
            for u in &normals {
                let across: f64 = u.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(x, a)| *x -= across * a);
                moved += across * across;
            }
            if length > 0.0 {
                largest = largest.max(moved.sqrt() / length);
            }
        }
        largest
    }
}

impl OdeSystem for ConstrainedTangentFlow<'_> {
    fn dim(&self) -> usize {
        self.d * (1 + self.k)
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let d = self.d;
        let (state, tangents) = y.split_at(d);
        let (out, tangent_out) = dy.split_at_mut(d);
        self.rhs.rhs(t, state, out)?;
        let scale = state.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
        for (delta, slot) in tangents.chunks(d).zip(tangent_out.chunks_mut(d)) {
            let length = delta.iter().map(|x| x * x).sum::<f64>().sqrt();
            if length == 0.0 {
                slot.fill(0.0);
                continue;
            }
            let h = STEP * scale / length;
            for (p, (x, e)) in self.probe.iter_mut().zip(state.iter().zip(delta)) {
                *p = x + h * e;
            }
            self.rhs.rhs(t, &self.probe, &mut self.plus)?;
            for (p, (x, e)) in self.probe.iter_mut().zip(state.iter().zip(delta)) {
                *p = x - h * e;
            }
            self.rhs.rhs(t, &self.probe, &mut self.minus)?;
            for (s, (p, m)) in slot.iter_mut().zip(self.plus.iter().zip(&self.minus)) {
                *s = (p - m) / (2.0 * h);
            }
        }
        Ok(())
    }

    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, RhsError> {
        let d = self.d;
        let (state, tangents) = y.split_at_mut(d);
        let moved = self.rhs.project(t, state)?;
        let turned = self.project_tangents(t, state, tangents);
        Ok(moved || turned > 1e-12)
    }
}
