//! Lyapunov exponents by Benettin's method: a state y of dimension d and k
//! tangent vectors δ_1..δ_k integrated together (the system's state is
//! `[y, δ_1, …, δ_k]`, of dimension d(1 + k), its right-hand side the flow
//! and its linearization), the tangent vectors re-orthonormalised by
//! modified Gram–Schmidt after every interval τ, and the logarithms of the
//! lengths they grew to summed: λ_i ≈ Σ ln r_ii / t.
//!
//! The tangent vectors start as the orthonormalised columns of a fixed
//! pseudo-random matrix (no special direction, the same every run). With
//! k = d the exponents are the whole spectrum, in the order of the
//! Gram–Schmidt process, which is decreasing once the estimates have
//! converged.

use super::ode::{self, Method, Monitor, OdeSystem, Options, SetupError, StopReason};

/// What a Lyapunov run found.
#[derive(Clone, Debug, PartialEq)]
pub struct Exponents {
    /// The estimates λ_1..λ_k at the time reached (decreasing once converged).
    pub exponents: Vec<f64>,
    /// The estimates after every interval: (t, λ_1..λ_k).
    pub history: Vec<(f64, Vec<f64>)>,
    /// The time reached (a whole number of intervals, or where the run stopped).
    pub t: f64,
    /// The state y there.
    pub y: Vec<f64>,
    /// Why it ended: [`StopReason::Reached`], or the early stop of an interval's run.
    pub stop: StopReason,
    /// Accepted steps over all intervals.
    pub steps: usize,
    /// Right-hand-side evaluations over all intervals.
    pub rhs_evals: usize,
}

/// Integrates `system` (state `[y, δ_1..δ_k]`, `y` of dimension `d`) from
/// `y0` over `[options.t0, options.t_end]` with `method`, re-orthonormalising
/// the k tangent vectors every `interval` (the last interval is shortened to
/// end at `t_end`). The monitor sees the whole run once (`begin`, every
/// step, `end`) and can stop it: the estimates up to the last whole interval
/// are kept.
///
/// # Errors
///
/// [`SetupError::InvalidOption`] for k = 0, k > d, a system whose
/// dimension is not d(1 + k), or an interval that is not positive; and as
/// [`ode::integrate`].
pub fn benettin(
    system: &mut dyn OdeSystem,
    (d, k): (usize, usize),
    method: Method,
    y0: &[f64],
    options: &Options,
    interval: f64,
    monitor: &mut dyn Monitor,
) -> Result<Exponents, SetupError> {
    benettin_from(system, (d, k), method, (y0, &initial_tangents(d, k)), options, interval, monitor)
}

/// As [`benettin`], from the given orthonormal tangent vectors (k of length
/// d, one after the other) rather than [`initial_tangents`]: for a flow on
/// a manifold, vectors in its tangent space.
///
/// # Errors
///
/// As [`benettin`], and [`SetupError::InvalidOption`] for tangents that are not k × d.
pub fn benettin_from(
    system: &mut dyn OdeSystem,
    (d, k): (usize, usize),
    method: Method,
    (y0, tangents): (&[f64], &[f64]),
    options: &Options,
    interval: f64,
    monitor: &mut dyn Monitor,
) -> Result<Exponents, SetupError> {
    let invalid = |name, value: usize, expected| SetupError::InvalidOption { name, value: value as f64, expected };
    if k == 0 || k > d {
        return Err(invalid("tangent vectors", k, "between 1 and the dimension of the state"));
    }
    if system.dim() != d * (1 + k) || y0.len() != d {
        return Err(invalid("dimension", system.dim(), "the state's dimension times 1 + the tangent vectors"));
    }
    if !(interval.is_finite() && interval > 0.0) {
        return Err(SetupError::InvalidOption { name: "interval", value: interval, expected: "a positive interval" });
    }
    if tangents.len() != d * k {
        return Err(invalid("tangents", tangents.len(), "the tangent vectors times the dimension of the state"));
    }
    let mut z = y0.to_vec();
    z.extend_from_slice(tangents);
    let mut sums = vec![0.0; k];
    let mut out = Exponents {
        exponents: vec![0.0; k],
        history: Vec::new(),
        t: options.t0,
        y: y0.to_vec(),
        stop: StopReason::Reached,
        steps: 0,
        rhs_evals: 0,
    };
    monitor.begin(options.t0, options.t_end);
    let mut inner = Steps(monitor);
    while out.t < options.t_end {
        let t_next = (out.t + interval).min(options.t_end);
        let t_next = if options.t_end - t_next < 1e-9 * interval { options.t_end } else { t_next };
        let run = Options { t0: out.t, t_end: t_next, dt: None, ..options.clone() };
        let outcome = ode::integrate(system, method, &z, &run, &mut inner)?;
        out.steps += outcome.steps;
        out.rhs_evals += outcome.rhs_evals;
        if !outcome.stop.is_reached() {
            out.stop = outcome.stop;
            break;
        }
        let Some((_, end)) = outcome.trajectory.last() else { break };
        z.copy_from_slice(end);
        let (_, tangents) = z.split_at_mut(d);
        let growth = orthonormalise(tangents, d, k);
        if growth.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
            out.stop = StopReason::NonFinite { t: t_next, component: d };
            break;
        }
        for (sum, r) in sums.iter_mut().zip(&growth) {
            *sum += r.ln();
        }
        out.t = t_next;
        out.y.copy_from_slice(&z[..d]);
        let elapsed = out.t - options.t0;
        out.exponents = sums.iter().map(|s| s / elapsed).collect();
        out.history.push((out.t, out.exponents.clone()));
    }
    monitor.end();
    Ok(out)
}

/// Forwards the steps of each interval's run to the whole run's monitor
/// (whose `begin` and `end` are called once, around all of them).
struct Steps<'a>(&'a mut dyn Monitor);

impl Monitor for Steps<'_> {
    fn on_step(&mut self, t: f64) -> bool {
        self.0.on_step(t)
    }
}

/// Modified Gram–Schmidt on the k vectors of length d stored one after the
/// other in `vectors`, in place: returns the diagonal of R (the length of
/// each vector after the earlier ones' directions are taken out).
pub fn orthonormalise(vectors: &mut [f64], d: usize, k: usize) -> Vec<f64> {
    let mut r = vec![0.0; k];
    for j in 0..k {
        let (done, rest) = vectors.split_at_mut(j * d);
        let v = &mut rest[..d];
        for i in 0..j {
            let u = &done[i * d..(i + 1) * d];
            let dot: f64 = u.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(u).for_each(|(x, a)| *x -= dot * a);
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        r[j] = norm;
        if norm > 0.0 {
            v.iter_mut().for_each(|x| *x /= norm);
        }
    }
    r
}

/// k orthonormal vectors of length d: the columns of a fixed pseudo-random
/// matrix, orthonormalised.
pub fn initial_tangents(d: usize, k: usize) -> Vec<f64> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut vectors: Vec<f64> = (0..d * k)
        .map(|_| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
        .collect();
    orthonormalise(&mut vectors, d, k);
    vectors
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::ode::{NoMonitor, RhsError};

    /// y' = A y with A = diag(a_1..a_d) and its linearization (the same A).
    struct Diagonal {
        rates: Vec<f64>,
        k: usize,
    }

    impl OdeSystem for Diagonal {
        fn dim(&self) -> usize {
            self.rates.len() * (1 + self.k)
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
            let d = self.rates.len();
            for (i, (dy, y)) in dy.iter_mut().zip(y).enumerate() {
                *dy = self.rates[i % d] * y;
            }
            Ok(())
        }
    }

    #[test]
    fn the_spectrum_of_a_linear_flow_is_its_rates_in_decreasing_order() {
        let rates = vec![-0.5, 0.3, 0.1];
        let mut system = Diagonal { rates: rates.clone(), k: 3 };
        let options = Options::new(0.0, 20.0).with_tolerances(1e-12, 1e-12);
        let found =
            benettin(&mut system, (3, 3), Method::Dop853, &[1.0, 1.0, 1.0], &options, 0.5, &mut NoMonitor).unwrap();
        assert_eq!(found.stop, StopReason::Reached);
        assert_eq!(found.history.len(), 40);
        // The orthonormalised vectors align with the rates' directions
        // exponentially fast; the estimates carry a transient of size 1/t.
        for (got, want) in found.exponents.iter().zip([0.3, 0.1, -0.5]) {
            assert!((got - want).abs() < 0.1, "{:?}", found.exponents);
        }
        // The sum is the trace exactly: volume grows as e^{tr A t}.
        let sum: f64 = found.exponents.iter().sum();
        assert!((sum - (-0.1)).abs() < 1e-9, "sum {sum}");
    }

    #[test]
    fn gram_schmidt_leaves_orthonormal_vectors_and_the_lengths() {
        let mut v = vec![3.0, 0.0, 1.0, 2.0];
        let r = orthonormalise(&mut v, 2, 2);
        assert_eq!(r, vec![3.0, 2.0]);
        assert_eq!(v, vec![1.0, 0.0, 0.0, 1.0]);
    }
}
