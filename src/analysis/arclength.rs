//! Pseudo-arclength continuation of a branch of equilibria round a fold.
//!
//! In the scaled unknowns x = (q/scale, p/Δp) the branch F(q, p) = 0 is a
//! curve; it is followed by steps of length ds along its unit tangent τ
//! (the null vector of [∂F/∂q | ∂F/∂p], oriented like the last one),
//! each corrected by Newton's method on F = 0 together with
//! τ·(x − x₀) = ds (no farther than ds/2 from the predicted point, so that it
//! cannot jump to another branch), so that the steps go on where p turns back and
//! natural-parameter continuation has no solution. The step grows after an
//! easy correction and is halved when Newton fails or the tangent turns by
//! more than about 35°. A **fold** is where the tangent's p-component
//! changes sign; it is located by bisection on the arclength of the step
//! that crosses it, so p at the fold (an extremum of p along the curve) is
//! found to rounding. The path goes on past the fold until p is back at
//! its starting value, which gives the other half's equilibrium there.

use nalgebra::{DMatrix, DVector};

use super::continuation::{Family, correct, force_scale};
use super::system::{MechanicalSystem, coordinate_scale};

/// A branch followed round a fold.
#[derive(Clone, Debug, PartialEq)]
pub struct Turn {
    /// The parameter value at the fold.
    pub p: f64,
    /// The configuration there.
    pub q: Vec<f64>,
    /// The other half's configuration back at the starting value of p, when reached.
    pub back: Option<Vec<f64>>,
    /// The points of the path, (p, q), from the start to the fold and on.
    pub path: Vec<(f64, Vec<f64>)>,
}

/// Why a branch was not followed round a fold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoTurn {
    /// It reaches the far value without turning: no fold there (the search missed its point).
    Continues,
    /// It could not be followed (Newton fails, or the steps run out).
    Lost,
}

/// The largest number of steps of one continuation.
const MAX_STEPS: usize = 400;
/// The first step, in the scaled unknowns (Δp = the distance to `beyond`).
const FIRST_STEP: f64 = 0.1;
/// The largest step.
const MAX_STEP: f64 = 0.5;
/// The smallest step before giving up.
const MIN_STEP: f64 = 1e-9;
/// The least cosine between consecutive tangents of an accepted step.
const MIN_ALIGNMENT: f64 = 0.8;

/// Follows the branch from the equilibrium `start` = (p₀, q₀) towards
/// `beyond`; the fold where it turns back before reaching `beyond`, and
/// the other half back at p₀.
///
/// # Errors
///
/// [`NoTurn::Continues`] when the branch reaches `beyond` without turning,
/// [`NoTurn::Lost`] when it cannot be followed.
pub fn round_fold<F: Family>(family: &mut F, (p0, q0): (f64, &[f64]), beyond: f64) -> Result<Turn, NoTurn> {
    let n = q0.len();
    let dp = (beyond - p0).abs();
    if dp == 0.0 {
        return Err(NoTurn::Lost);
    }
    let direction = (beyond - p0).signum();
    let (scales, forces) = family.at(p0, |s| {
        let scales: Vec<f64> = (0..n).map(|a| coordinate_scale(s, a)).collect();
        let forces = force_scale(s, q0, &scales);
        (scales, forces)
    });
    let curve = Curve { scales, forces, dp };
    let mut x = curve.scaled(q0, p0);
    let mut previous = vec![0.0; n + 1];
    previous[n] = direction;
    let mut tau = curve.tangent(family, &x, &previous).ok_or(NoTurn::Lost)?;
    let mut ds = FIRST_STEP;
    let mut path = vec![(p0, q0.to_vec())];
    let mut fold: Option<(f64, Vec<f64>)> = None;
    for _ in 0..MAX_STEPS {
        let Some((next, tau_next)) = curve.step(family, &x, &tau, ds) else {
            ds *= 0.5;
            if ds < MIN_STEP {
                return Err(NoTurn::Lost);
            }
            continue;
        };
        let (q_next, p_next) = curve.unscaled(&next);
        if fold.is_none() && tau[n] * direction > 0.0 && tau_next[n] * direction <= 0.0 {
            let (q, p) = curve.locate_fold(family, &x, &tau, ds);
            fold = Some((p, q));
        }
        path.push((p_next, q_next.clone()));
        let tau_sign = tau_next[n] * direction;
        (x, tau) = (next, tau_next);
        match &fold {
            None if (p_next - beyond) * direction >= 0.0 => return Err(NoTurn::Continues),
            Some((p, q)) if (p_next - p0) * direction <= 0.0 && tau_sign < 0.0 => {
                let back = path.len().checked_sub(2).and_then(|i| {
                    let (pa, qa) = &path[i];
                    let w = (p0 - pa) / (p_next - pa);
                    let guess: Vec<f64> = qa.iter().zip(&q_next).map(|(a, b)| a + w * (b - a)).collect();
                    family.at(p0, |s| correct(s, &guess))
                });
                return Ok(Turn { p: *p, q: q.clone(), back, path });
            }
            _ => {}
        }
        ds = (ds * 1.5).min(MAX_STEP);
    }
    fold.map(|(p, q)| Turn { p, q, back: None, path }).ok_or(NoTurn::Lost)
}

/// The scaling of the unknowns and equations of one continuation.
struct Curve {
    /// The coordinate scales.
    scales: Vec<f64>,
    /// The force scale of each equation.
    forces: Vec<f64>,
    /// The parameter's scale.
    dp: f64,
}

impl Curve {
    /// x from (q, p).
    fn scaled(&self, q: &[f64], p: f64) -> Vec<f64> {
        let mut x: Vec<f64> = q.iter().zip(&self.scales).map(|(q, s)| q / s).collect();
        x.push(p / self.dp);
        x
    }

    /// (q, p) from x.
    fn unscaled(&self, x: &[f64]) -> (Vec<f64>, f64) {
        let n = self.scales.len();
        (x[..n].iter().zip(&self.scales).map(|(x, s)| x * s).collect(), x[n] * self.dp)
    }

    /// The scaled residual and its n × (n + 1) Jacobian at x.
    fn residual<F: Family>(&self, family: &mut F, x: &[f64]) -> Option<(Vec<f64>, DMatrix<f64>)> {
        let n = self.scales.len();
        let (q, p) = self.unscaled(x);
        let h = 1e-7 * p.abs().max(self.dp);
        let zero = vec![0.0; n];
        let (mut f, mut plus, mut minus) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut dfdq, mut dfdqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        family.at(p, |s: &mut dyn MechanicalSystem| {
            s.forcing(&q, &zero, &mut f);
            s.forcing_jacobians(&q, &zero, &mut dfdq, &mut dfdqd);
        });
        family.at(p + h, |s| s.forcing(&q, &zero, &mut plus));
        family.at(p - h, |s| s.forcing(&q, &zero, &mut minus));
        let mut jacobian = DMatrix::zeros(n, n + 1);
        for i in 0..n {
            for b in 0..n {
                jacobian[(i, b)] = dfdq[i * n + b] * self.scales[b] / self.forces[i];
            }
            jacobian[(i, n)] = (plus[i] - minus[i]) / (2.0 * h) * self.dp / self.forces[i];
            f[i] /= self.forces[i];
        }
        (f.iter().all(|v| v.is_finite()) && jacobian.iter().all(|v| v.is_finite())).then_some((f, jacobian))
    }

    /// The unit tangent at x, oriented like `previous`.
    fn tangent<F: Family>(&self, family: &mut F, x: &[f64], previous: &[f64]) -> Option<Vec<f64>> {
        let n = self.scales.len();
        let (_, jacobian) = self.residual(family, x)?;
        let mut bordered = jacobian.insert_row(n, 0.0);
        for b in 0..=n {
            bordered[(n, b)] = previous[b];
        }
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        let t = bordered.lu().solve(&rhs)?;
        let norm = t.norm();
        (norm.is_finite() && norm > 0.0).then(|| t.iter().map(|v| v / norm).collect())
    }

    /// One corrected step of arclength `ds` from x along τ, with the new
    /// tangent; `None` when Newton fails or the tangent turns too far.
    fn step<F: Family>(&self, family: &mut F, x: &[f64], tau: &[f64], ds: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.scales.len();
        let mut z: Vec<f64> = x.iter().zip(tau).map(|(x, t)| x + ds * t).collect();
        for iteration in 0..12 {
            let (f, jacobian) = self.residual(family, &z)?;
            let mut bordered = jacobian.insert_row(n, 0.0);
            let mut rhs = DVector::zeros(n + 1);
            for b in 0..=n {
                bordered[(n, b)] = tau[b];
            }
            for i in 0..n {
                rhs[i] = -f[i];
            }
            rhs[n] = ds - (0..=n).map(|b| tau[b] * (z[b] - x[b])).sum::<f64>();
            let delta = bordered.lu().solve(&rhs)?;
            for b in 0..=n {
                z[b] += delta[b];
            }
            let size = delta.iter().fold(0.0_f64, |acc, d| acc.max(d.abs()));
            if !size.is_finite() {
                return None;
            }
            if size <= 1e-13 && iteration > 0 {
                // A corrector that wanders off the predicted point has jumped to another branch.
                let wandered = (0..=n).map(|b| (z[b] - x[b] - ds * tau[b]).powi(2)).sum::<f64>().sqrt();
                if wandered > 0.5 * ds {
                    return None;
                }
                let t = self.tangent(family, &z, tau)?;
                let alignment: f64 = t.iter().zip(tau).map(|(a, b)| a * b).sum();
                return (alignment >= MIN_ALIGNMENT).then_some((z, t));
            }
        }
        None
    }

    /// The fold on the step of length `ds` from x along τ: the arclength
    /// where the tangent's p-component changes sign, by bisection; (q, p) there.
    fn locate_fold<F: Family>(&self, family: &mut F, x: &[f64], tau: &[f64], ds: f64) -> (Vec<f64>, f64) {
        let n = self.scales.len();
        let sign = tau[n].signum();
        let (mut before, mut after) = (0.0, ds);
        let mut best = x.to_vec();
        for _ in 0..60 {
            let mid = 0.5 * (before + after);
            match self.step(family, x, tau, mid) {
                Some((z, t)) if t[n] * sign > 0.0 => {
                    before = mid;
                    best = z;
                }
                Some((z, _)) => {
                    after = mid;
                    best = z;
                }
                None => after = mid,
            }
        }
        let (q, p) = self.unscaled(&best);
        (q, p)
    }
}
