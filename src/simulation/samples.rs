//! The samples of a run, with accelerations, for plots, animations and
//! trajectory queries: the stored samples, thinned when there are very many,
//! and refined with cubic Hermite interpolants between them when there are
//! few (so that curves are smooth even when the integrator took long
//! steps). The Hermite interpolant in q uses the slopes q', and in q' the
//! slopes q'' (linear where q'' is not finite).

use super::compiled::CompiledSystem;
use super::rhs::MechanicalRhs;
use super::run::Simulation;

/// Trajectory samples with accelerations: the stored ones, plus cubic
/// Hermite interpolants between them when there are too few.
pub struct Samples {
    /// Number of coordinates.
    pub n: usize,
    /// Sample times, increasing.
    pub t: Vec<f64>,
    /// States (q, q'), 2n per sample.
    pub y: Vec<f64>,
    /// Accelerations q'', n per sample (NaN where M is singular).
    pub acc: Vec<f64>,
}

impl Samples {
    /// The samples of a run, refined to at least `min_points` points, or
    /// thinned to every k-th (the last kept) when there are more than
    /// `max_points`.
    pub fn from_run(sim: &Simulation, compiled: &CompiledSystem, min_points: usize, max_points: usize) -> Samples {
        let stored = Samples::stored(sim, compiled);
        let len = stored.len();
        if len > max_points {
            return stored.thinned(len.div_ceil(max_points));
        }
        if len < 2 || len >= min_points {
            return stored;
        }
        let per_interval = min_points.div_ceil(len - 1).max(1);
        let n = stored.n;
        let mut out = Samples { n, t: Vec::new(), y: Vec::new(), acc: Vec::new() };
        let mut rhs = MechanicalRhs::new(compiled);
        let mut y = vec![0.0; 2 * n];
        let mut a = vec![0.0; n];
        for k in 0..len - 1 {
            let (t0, t1) = (stored.t[k], stored.t[k + 1]);
            for m in 0..per_interval {
                let t = t0 + (t1 - t0) * m as f64 / per_interval as f64;
                if m == 0 {
                    out.push(t, stored.state(k), stored.acc(k));
                    continue;
                }
                stored.interpolate(k, t, &mut y);
                if rhs.accelerations(t, &y, &mut a).is_err() {
                    a.fill(f64::NAN);
                }
                out.push(t, &y, &a);
            }
        }
        out.push(stored.t[len - 1], stored.state(len - 1), stored.acc(len - 1));
        out
    }

    /// The stored samples of a run with their accelerations.
    pub fn stored(sim: &Simulation, compiled: &CompiledSystem) -> Samples {
        let n = compiled.n;
        let traj = &sim.outcome.trajectory;
        let mut out = Samples { n, t: Vec::with_capacity(traj.len()), y: Vec::new(), acc: Vec::new() };
        let mut rhs = MechanicalRhs::new(compiled);
        let mut a = vec![0.0; n];
        for (t, y) in traj.iter() {
            if rhs.accelerations(t, y, &mut a).is_err() {
                a.fill(f64::NAN);
            }
            out.push(t, y, &a);
        }
        out
    }

    /// Every `stride`-th sample, and the last.
    fn thinned(&self, stride: usize) -> Samples {
        let mut out = Samples { n: self.n, t: Vec::new(), y: Vec::new(), acc: Vec::new() };
        let last = self.len() - 1;
        for k in (0..self.len()).filter(|&k| k % stride == 0 || k == last) {
            out.push(self.t[k], self.state(k), self.acc(k));
        }
        out
    }

    fn push(&mut self, t: f64, y: &[f64], acc: &[f64]) {
        self.t.push(t);
        self.y.extend_from_slice(y);
        self.acc.extend_from_slice(acc);
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The state of sample `k`.
    pub fn state(&self, k: usize) -> &[f64] {
        &self.y[2 * self.n * k..2 * self.n * (k + 1)]
    }

    /// The accelerations at sample `k`.
    pub fn acc(&self, k: usize) -> &[f64] {
        &self.acc[self.n * k..self.n * (k + 1)]
    }

    /// The state at time `t` in [t_k, t_{k+1}]: cubic Hermite in q (slopes q')
    /// and in q' (slopes q''; linear where q'' is not finite).
    pub fn interpolate(&self, k: usize, t: f64, out: &mut [f64]) {
        let n = self.n;
        let (t0, t1) = (self.t[k], self.t[k + 1]);
        let h = t1 - t0;
        let s = if h > 0.0 { (t - t0) / h } else { 0.0 };
        let (y0, y1) = (self.state(k), self.state(k + 1));
        let (a0, a1) = (self.acc(k), self.acc(k + 1));
        let h00 = (2.0 * s - 3.0) * s * s + 1.0;
        let h10 = ((s - 2.0) * s + 1.0) * s;
        let h01 = (3.0 - 2.0 * s) * s * s;
        let h11 = (s - 1.0) * s * s;
        for i in 0..n {
            out[i] = h00 * y0[i] + h10 * h * y0[n + i] + h01 * y1[i] + h11 * h * y1[n + i];
            out[n + i] = if a0[i].is_finite() && a1[i].is_finite() {
                h00 * y0[n + i] + h10 * h * a0[i] + h01 * y1[n + i] + h11 * h * a1[i]
            } else {
                (1.0 - s) * y0[n + i] + s * y1[n + i]
            };
        }
    }

    /// The state at any time within the samples (clamped to their span).
    pub fn state_at(&self, t: f64, out: &mut [f64]) {
        let len = self.len();
        if len == 1 || t <= self.t[0] {
            out.copy_from_slice(self.state(0));
            return;
        }
        if t >= self.t[len - 1] {
            out.copy_from_slice(self.state(len - 1));
            return;
        }
        let k = self.t.partition_point(|&s| s <= t).saturating_sub(1).min(len - 2);
        self.interpolate(k, t, out);
    }
}
