//! Tests of the analyses on hand-written systems with closed-form answers.
//!
//! Each system implements [`MechanicalSystem`] with its mass matrix, forcing
//! and analytic Jacobians written out; the n-link pendulum's Jacobians are
//! checked against central differences. Tolerances are stated in each test.

use std::f64::consts::PI;
use std::time::Instant;

use nalgebra::DMatrix;

use super::*;

// ---------------------------------------------------------------------------
// Hand-written systems.
// ---------------------------------------------------------------------------

/// A planar chain of n equal links (mass m at the end of each link of length l) under gravity g.
struct NLinkPendulum {
    n: usize,
    m: f64,
    l: f64,
    g: f64,
}

impl NLinkPendulum {
    fn new(n: usize) -> Self {
        NLinkPendulum { n, m: 1.0, l: 1.0, g: 9.81 }
    }

    /// The number of bobs at or below link max(j, k).
    fn weight(&self, j: usize, k: usize) -> f64 {
        (self.n - j.max(k)) as f64
    }
}

impl MechanicalSystem for NLinkPendulum {
    fn n_coords(&self) -> usize {
        self.n
    }
    fn is_angle(&self, _a: usize) -> bool {
        true
    }
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
        let n = self.n;
        for j in 0..n {
            for k in 0..n {
                out[j * n + k] = self.m * self.weight(j, k) * self.l * self.l * (q[j] - q[k]).cos();
            }
        }
    }
    fn forcing(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let n = self.n;
        let ml2 = self.m * self.l * self.l;
        for j in 0..n {
            let mut f = -self.m * self.g * self.l * (n - j) as f64 * q[j].sin();
            for k in 0..n {
                f -= ml2 * self.weight(j, k) * (q[j] - q[k]).sin() * qd[k] * qd[k];
            }
            out[j] = f;
        }
    }
    fn forcing_jacobians(&mut self, q: &[f64], qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        let n = self.n;
        let ml2 = self.m * self.l * self.l;
        for j in 0..n {
            for i in 0..n {
                let (d_q, d_qd) = if i == j {
                    let mut d = -self.m * self.g * self.l * (n - j) as f64 * q[j].cos();
                    for k in (0..n).filter(|&k| k != j) {
                        d -= ml2 * self.weight(j, k) * (q[j] - q[k]).cos() * qd[k] * qd[k];
                    }
                    (d, 0.0)
                } else {
                    let w = self.weight(j, i);
                    (ml2 * w * (q[j] - q[i]).cos() * qd[i] * qd[i], -2.0 * ml2 * w * (q[j] - q[i]).sin() * qd[i])
                };
                dfdq[j * n + i] = d_q;
                dfdqd[j * n + i] = d_qd;
            }
        }
    }
    fn scale(&self, _a: usize) -> f64 {
        self.l
    }
}

/// A linear system M q'' = −K q − C q' in non-angle coordinates with unit scale.
struct Linear {
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
}

impl Linear {
    fn new(mass: &[f64], stiffness: &[f64], damping: &[f64]) -> Self {
        let n = (mass.len() as f64).sqrt() as usize;
        Linear {
            mass: DMatrix::from_row_slice(n, n, mass),
            stiffness: DMatrix::from_row_slice(n, n, stiffness),
            damping: DMatrix::from_row_slice(n, n, damping),
        }
    }

    fn conservative(mass: &[f64], stiffness: &[f64]) -> Self {
        Linear::new(mass, stiffness, &vec![0.0; mass.len()])
    }
}

impl MechanicalSystem for Linear {
    fn n_coords(&self) -> usize {
        self.mass.nrows()
    }
    fn is_angle(&self, _a: usize) -> bool {
        false
    }
    fn mass_matrix(&mut self, _q: &[f64], out: &mut [f64]) {
        let n = self.n_coords();
        for j in 0..n {
            for k in 0..n {
                out[j * n + k] = self.mass[(j, k)];
            }
        }
    }
    fn forcing(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let n = self.n_coords();
        for (j, out_j) in out.iter_mut().enumerate().take(n) {
            *out_j = -(0..n).map(|k| self.stiffness[(j, k)] * q[k] + self.damping[(j, k)] * qd[k]).sum::<f64>();
        }
    }
    fn forcing_jacobians(&mut self, _q: &[f64], _qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        let n = self.n_coords();
        for j in 0..n {
            for k in 0..n {
                dfdq[j * n + k] = -self.stiffness[(j, k)];
                dfdqd[j * n + k] = -self.damping[(j, k)];
            }
        }
    }
    fn scale(&self, _a: usize) -> f64 {
        1.0
    }
}

/// A bead on a hoop of radius a spinning at rate w about its vertical diameter (reduced to θ).
struct BeadOnHoop {
    m: f64,
    a: f64,
    g: f64,
    w: f64,
}

impl MechanicalSystem for BeadOnHoop {
    fn n_coords(&self) -> usize {
        1
    }
    fn is_angle(&self, _a: usize) -> bool {
        true
    }
    fn mass_matrix(&mut self, _q: &[f64], out: &mut [f64]) {
        out[0] = self.m * self.a * self.a;
    }
    fn forcing(&mut self, q: &[f64], _qd: &[f64], out: &mut [f64]) {
        let ma2 = self.m * self.a * self.a;
        out[0] = ma2 * q[0].sin() * (self.w * self.w * q[0].cos() - self.g / self.a);
    }
    fn forcing_jacobians(&mut self, q: &[f64], _qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        let ma2 = self.m * self.a * self.a;
        let (s, c) = (q[0].sin(), q[0].cos());
        dfdq[0] = ma2 * (c * (self.w * self.w * c - self.g / self.a) - self.w * self.w * s * s);
        dfdqd[0] = 0.0;
    }
    fn scale(&self, _a: usize) -> f64 {
        self.a
    }
}

/// A one-dimensional system with a given static force law F(x) and its derivative (unit mass).
struct OneDimensional {
    force: fn(f64) -> f64,
    derivative: fn(f64) -> f64,
}

impl MechanicalSystem for OneDimensional {
    fn n_coords(&self) -> usize {
        1
    }
    fn is_angle(&self, _a: usize) -> bool {
        false
    }
    fn mass_matrix(&mut self, _q: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    fn forcing(&mut self, q: &[f64], _qd: &[f64], out: &mut [f64]) {
        out[0] = (self.force)(q[0]);
    }
    fn forcing_jacobians(&mut self, q: &[f64], _qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        dfdq[0] = (self.derivative)(q[0]);
        dfdqd[0] = 0.0;
    }
    fn scale(&self, _a: usize) -> f64 {
        1.0
    }
}

/// A pendulum (mass m, length l) hanging from a cart (mass cart_mass) that slides freely along x.
struct CartPendulum {
    cart_mass: f64,
    m: f64,
    l: f64,
    g: f64,
}

impl MechanicalSystem for CartPendulum {
    fn n_coords(&self) -> usize {
        2
    }
    fn is_angle(&self, a: usize) -> bool {
        a == 1
    }
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
        let coupling = self.m * self.l * q[1].cos();
        out.copy_from_slice(&[self.cart_mass + self.m, coupling, coupling, self.m * self.l * self.l]);
    }
    fn forcing(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out[0] = self.m * self.l * q[1].sin() * qd[1] * qd[1];
        out[1] = -self.m * self.g * self.l * q[1].sin();
    }
    fn forcing_jacobians(&mut self, q: &[f64], qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        let (s, c) = (q[1].sin(), q[1].cos());
        dfdq.copy_from_slice(&[0.0, self.m * self.l * c * qd[1] * qd[1], 0.0, -self.m * self.g * self.l * c]);
        dfdqd.copy_from_slice(&[0.0, 2.0 * self.m * self.l * s * qd[1], 0.0, 0.0]);
    }
    fn scale(&self, _a: usize) -> f64 {
        self.l
    }
}

/// A system whose kernels return NaN.
struct Broken;

impl MechanicalSystem for Broken {
    fn n_coords(&self) -> usize {
        1
    }
    fn is_angle(&self, _a: usize) -> bool {
        false
    }
    fn mass_matrix(&mut self, _q: &[f64], out: &mut [f64]) {
        out[0] = f64::NAN;
    }
    fn forcing(&mut self, _q: &[f64], _qd: &[f64], out: &mut [f64]) {
        out[0] = f64::NAN;
    }
    fn forcing_jacobians(&mut self, _q: &[f64], _qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        dfdq[0] = f64::NAN;
        dfdqd[0] = f64::NAN;
    }
    fn scale(&self, _a: usize) -> f64 {
        1.0
    }
}

// ---------------------------------------------------------------------------
// Helpers.
// ---------------------------------------------------------------------------

fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: {actual} differs from {expected} by {:e} (tolerance {tolerance:e})",
        (actual - expected).abs()
    );
}

fn assert_vec_close(actual: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}: length");
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert_close(*a, *e, tolerance, &format!("{what}[{i}]"));
    }
}

fn search<S: MechanicalSystem>(system: &mut S) -> EquilibriumSet {
    find_equilibria(system, &SearchOptions::default()).expect("search runs")
}

fn omegas(modes: &NormalModes) -> Vec<f64> {
    modes.modes.iter().map(|m| m.omega).collect()
}

/// aᵀ M b.
fn m_inner(mass: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    (0..n).map(|i| (0..n).map(|j| a[i] * mass[i * n + j] * b[j]).sum::<f64>()).sum()
}

// ---------------------------------------------------------------------------
// Pendulums.
// ---------------------------------------------------------------------------

#[test]
fn simple_pendulum_has_exactly_a_stable_bottom_and_an_unstable_top() {
    let mut pendulum = NLinkPendulum { n: 1, m: 1.5, l: 2.0, g: 9.81 };
    let set = search(&mut pendulum);
    assert!(set.continuum.is_none());
    assert_eq!(set.points.len(), 2, "{set:?}");
    let bottom = &set.points[0];
    assert_eq!(bottom.q, vec![0.0]);
    assert_eq!(bottom.stability, Stability::Stable);
    assert_vec_close(&bottom.frequencies, &[(9.81_f64 / 2.0).sqrt()], 1e-12, "ω");
    let top = &set.points[1];
    assert_eq!(top.q, vec![PI]);
    assert_eq!(top.stability, Stability::Unstable);
    assert!(top.frequencies.is_empty());
    let rate = (9.81_f64 / 2.0).sqrt();
    assert_vec_close(&[top.eigenvalues[0].0, top.eigenvalues[1].0], &[-rate, rate], 1e-12, "growth");
}

#[test]
fn n_link_pendulum_jacobians_match_central_differences() {
    let mut pendulum = NLinkPendulum::new(4);
    let q = [0.3, -1.1, 2.0, 0.7];
    let qd = [0.5, -0.2, 1.3, -0.9];
    let n = 4;
    let (mut dfdq, mut dfdqd) = (vec![0.0; n * n], vec![0.0; n * n]);
    pendulum.forcing_jacobians(&q, &qd, &mut dfdq, &mut dfdqd);
    let h = 1e-6;
    for b in 0..n {
        for (which, analytic) in [(0, &dfdq), (1, &dfdqd)] {
            let (mut plus, mut minus) = ((q.to_vec(), qd.to_vec()), (q.to_vec(), qd.to_vec()));
            if which == 0 {
                plus.0[b] += h;
                minus.0[b] -= h;
            } else {
                plus.1[b] += h;
                minus.1[b] -= h;
            }
            let (mut f_plus, mut f_minus) = (vec![0.0; n], vec![0.0; n]);
            pendulum.forcing(&plus.0, &plus.1, &mut f_plus);
            pendulum.forcing(&minus.0, &minus.1, &mut f_minus);
            for a in 0..n {
                let numeric = (f_plus[a] - f_minus[a]) / (2.0 * h);
                assert_close(analytic[a * n + b], numeric, 1e-6, &format!("J{which}[{a},{b}]"));
            }
        }
    }
}

#[test]
fn double_pendulum_modes_and_equilibria() {
    let mut pendulum = NLinkPendulum::new(2);
    let set = search(&mut pendulum);
    assert_eq!(set.points.len(), 4, "{set:?}");
    assert_eq!(set.points[0].q, vec![0.0, 0.0]);
    assert_eq!(set.points[0].stability, Stability::Stable);
    let mut unstable: Vec<Vec<f64>> = set.points[1..].iter().map(|p| p.q.clone()).collect();
    unstable.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    assert_eq!(unstable, vec![vec![0.0, PI], vec![PI, 0.0], vec![PI, PI]]);
    assert!(set.points[1..].iter().all(|p| p.stability == Stability::Unstable));

    let g = 9.81_f64;
    let sqrt2 = 2.0_f64.sqrt();
    let expected = [(g * (2.0 - sqrt2)).sqrt(), (g * (2.0 + sqrt2)).sqrt()];
    assert_vec_close(&set.points[0].frequencies, &expected, 1e-12, "equilibrium frequencies");
    let modes = normal_modes(&mut pendulum, &[0.0, 0.0]).expect("modes");
    assert_eq!(modes.method, LinearMethod::Natural);
    assert_vec_close(&omegas(&modes), &expected, 1e-12, "ω");
    assert_vec_close(&modes.modes[0].shape, &[1.0 / sqrt2, 1.0], 1e-12, "slow shape");
    assert_vec_close(&modes.modes[1].shape, &[-1.0 / sqrt2, 1.0], 1e-12, "fast shape");
    let slow = &modes.modes[0];
    assert_close(slow.frequency, expected[0] / (2.0 * PI), 1e-14, "frequency");
    assert_close(slow.period.expect("oscillates"), 2.0 * PI / expected[0], 1e-12, "period");
    assert!(modes.modes.iter().all(|m| m.family.is_none() && m.kind == ModeKind::Oscillation));
}

#[test]
fn n_link_pendulum_matches_reference_frequencies() {
    assert_eq!(
        (1..=10).map(SearchOptions::default_starts).collect::<Vec<_>>(),
        vec![64, 128, 192, 256, 320, 384, 408, 312, 246, 200]
    );
    let references: [(usize, &[f64]); 2] = [
        (3, &[2.0195911472488506, 4.744142739667241, 7.855212362731939]),
        (5, &[1.6079573179767441, 3.7236385444662767, 5.939775821856367, 8.337373456759343, 11.135809637486867]),
    ];
    for (n, reference) in references {
        let mut pendulum = NLinkPendulum::new(n);
        let modes = normal_modes(&mut pendulum, &vec![0.0; n]).expect("modes");
        assert_vec_close(&omegas(&modes), reference, 1e-9, &format!("{n}-link ω"));
        let set = search(&mut pendulum);
        let first = set.first_stable().expect("the hanging chain is found");
        assert_eq!(first.q, vec![0.0; n]);
        assert_vec_close(&first.frequencies, reference, 1e-9, &format!("{n}-link equilibrium ω"));
        assert!(set.points.iter().filter(|p| p.stability == Stability::Stable).count() == 1);
        // Every equilibrium is a combination of hanging (0) and inverted (π) links.
        for point in &set.points {
            assert!(point.q.iter().all(|&x| x == 0.0 || x == PI), "{:?}", point.q);
        }
        if n == 3 {
            assert_eq!(set.points.len(), 8);
        }
    }
}

#[test]
fn ten_link_pendulum_timing() {
    // The machine may be shared, so the minimum and the median of several runs are printed.
    let mut pendulum = NLinkPendulum::new(10);
    let mut times = Vec::new();
    let mut found = 0;
    for _ in 0..15 {
        let started = Instant::now();
        let set = find_equilibria(&mut pendulum, &SearchOptions::default()).expect("search");
        let stable = set.first_stable().expect("hanging chain").q.clone();
        let modes = normal_modes(&mut pendulum, &stable).expect("modes");
        times.push(started.elapsed().as_secs_f64() * 1e3);
        assert_eq!(modes.modes.len(), 10);
        found = set.points.len();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "timing: 10-link pendulum equilibria + modes: min {:.2} ms, median {:.2} ms ({found} equilibria from {} starts)",
        times[0],
        times[times.len() / 2],
        SearchOptions::default_starts(10)
    );
}

// ---------------------------------------------------------------------------
// Springs and masses.
// ---------------------------------------------------------------------------

#[test]
fn two_masses_between_walls_with_three_springs() {
    let (k, m) = (3.0, 2.0);
    let mut system = Linear::conservative(&[m, 0.0, 0.0, m], &[2.0 * k, -k, -k, 2.0 * k]);
    let set = search(&mut system);
    assert_eq!(set.points.len(), 1);
    assert_eq!(set.points[0].q, vec![0.0, 0.0]);
    assert_eq!(set.points[0].stability, Stability::Stable);
    let modes = normal_modes(&mut system, &[0.0, 0.0]).expect("modes");
    assert_vec_close(&omegas(&modes), &[(k / m).sqrt(), (3.0 * k / m).sqrt()], 1e-12, "ω");
    assert_vec_close(&modes.modes[0].shape, &[1.0, 1.0], 1e-12, "in phase");
    assert_vec_close(&modes.modes[1].shape, &[1.0, -1.0], 1e-12, "out of phase");
}

#[test]
fn isotropic_oscillator_is_one_degenerate_family_with_an_m_orthonormal_basis() {
    let mass = [1.0, 0.0, 0.0, 4.0];
    let mut system = Linear::conservative(&mass, &[2.0, 0.0, 0.0, 8.0]);
    let modes = normal_modes(&mut system, &[0.0, 0.0]).expect("modes");
    assert_vec_close(&omegas(&modes), &[2.0_f64.sqrt(), 2.0_f64.sqrt()], 1e-12, "ω");
    assert!(modes.modes.iter().all(|m| m.family == Some(0)), "{modes:?}");
    assert_vec_close(&modes.modes[0].shape, &[1.0, 0.0], 1e-12, "first basis shape");
    assert_vec_close(&modes.modes[1].shape, &[0.0, 1.0], 1e-12, "second basis shape");
    let (a, b) = (&modes.modes[0].mass_normalized, &modes.modes[1].mass_normalized);
    assert_close(m_inner(&mass, a, a), 1.0, 1e-12, "aᵀMa");
    assert_close(m_inner(&mass, b, b), 1.0, 1e-12, "bᵀMb");
    assert_close(m_inner(&mass, a, b), 0.0, 1e-12, "aᵀMb");
    let set = search(&mut system);
    assert_eq!(set.points.len(), 1);
    assert_eq!(set.points[0].stability, Stability::Stable);

    // A coupled isotropic pair: K ∝ M with M non-diagonal still gives one family.
    let mass = [2.0, 1.0, 1.0, 2.0];
    let mut coupled = Linear::conservative(&mass, &[6.0, 3.0, 3.0, 6.0]);
    let modes = normal_modes(&mut coupled, &[0.0, 0.0]).expect("modes");
    assert!(modes.modes.iter().all(|m| m.family == Some(0) && (m.omega - 3.0_f64.sqrt()).abs() < 1e-12));
    let (a, b) = (&modes.modes[0].mass_normalized, &modes.modes[1].mass_normalized);
    assert_close(m_inner(&mass, a, a), 1.0, 1e-12, "aᵀMa");
    assert_close(m_inner(&mass, a, b), 0.0, 1e-12, "aᵀMb");
}

#[test]
fn weakly_coupled_oscillators_are_resolved() {
    // ω² = 1 and 1 + 2c = 1.0001.
    let c = 0.00005;
    let mut system = Linear::conservative(&[1.0, 0.0, 0.0, 1.0], &[1.0 + c, -c, -c, 1.0 + c]);
    let modes = normal_modes(&mut system, &[0.0, 0.0]).expect("modes");
    assert_vec_close(&omegas(&modes), &[1.0, 1.0001_f64.sqrt()], 1e-12, "ω");
    assert!(modes.modes.iter().all(|m| m.family.is_none()));
    assert_vec_close(&modes.modes[0].shape, &[1.0, 1.0], 1e-9, "in phase");
    assert_vec_close(&modes.modes[1].shape, &[1.0, -1.0], 1e-9, "out of phase");

    // Detuned oscillators with a tiny coupling keep nearly local shapes.
    let mut detuned = Linear::conservative(&[1.0, 0.0, 0.0, 1.0], &[1.0, 1e-7, 1e-7, 1.0001]);
    let modes = normal_modes(&mut detuned, &[0.0, 0.0]).expect("modes");
    let expected_mix = 1e-7 / 1e-4;
    assert_vec_close(&modes.modes[0].shape, &[1.0, -expected_mix], 1e-8, "first local mode");
    assert_vec_close(&modes.modes[1].shape, &[expected_mix, 1.0], 1e-8, "second local mode");
}

#[test]
fn free_particle_is_a_continuum() {
    let mut particle = Linear::conservative(&[1.0, 0.0, 0.0, 1.0], &[0.0; 4]);
    let set = search(&mut particle);
    assert!(set.points.is_empty(), "{set:?}");
    let continuum = set.continuum.expect("continuum");
    assert_eq!(continuum.free_coords, vec![0, 1]);
    assert_eq!(continuum.branches.len(), 1);
    let branch = &continuum.branches[0];
    assert_eq!(branch.tangent.len(), 2);
    assert_eq!(branch.representative.q, vec![0.0, 0.0]);
    // Nothing but drift: no restoring force to judge.
    assert_eq!(branch.representative.stability, Stability::Marginal);
}

#[test]
fn spring_pair_has_a_translation_continuum_and_a_zero_frequency_mode() {
    let (k, m) = (2.0, 0.5);
    let mut pair = Linear::conservative(&[m, 0.0, 0.0, m], &[k, -k, -k, k]);
    let set = search(&mut pair);
    assert!(set.points.is_empty(), "{set:?}");
    let continuum = set.continuum.expect("continuum");
    assert_eq!(continuum.free_coords, vec![0, 1]);
    assert_eq!(continuum.branches.len(), 1);
    let branch = &continuum.branches[0];
    assert_eq!(branch.tangent.len(), 1);
    assert_vec_close(&branch.tangent[0], &[1.0, 1.0], 1e-9, "tangent");
    assert_vec_close(&branch.representative.q, &[0.0, 0.0], 1e-12, "representative");
    // Judged across the family: the translation's two zero eigenvalues are its drift.
    assert_eq!(branch.representative.stability, Stability::Stable);
    assert_vec_close(&branch.representative.frequencies, &[(2.0 * k / m).sqrt()], 1e-12, "ω");

    let modes = normal_modes(&mut pair, &[0.3, 0.3]).expect("modes");
    assert_eq!(modes.modes.len(), 2);
    let zero = &modes.modes[0];
    assert_eq!(zero.kind, ModeKind::ZeroFrequency);
    assert_eq!(zero.omega, 0.0);
    assert_eq!(zero.period, None);
    assert_vec_close(&zero.shape, &[1.0, 1.0], 1e-12, "translation");
    assert_close(modes.modes[1].omega, (2.0 * k / m).sqrt(), 1e-12, "ω");
    assert_vec_close(&modes.modes[1].shape, &[1.0, -1.0], 1e-12, "breathing");
}

#[test]
fn cart_pendulum_has_two_branches_of_equilibria() {
    let mut cart = CartPendulum { cart_mass: 2.0, m: 1.0, l: 0.5, g: 9.81 };
    let set = search(&mut cart);
    assert!(set.points.is_empty(), "{set:?}");
    let continuum = set.continuum.expect("continuum");
    assert_eq!(continuum.free_coords, vec![0]);
    assert_eq!(continuum.branches.len(), 2, "{continuum:?}");
    let hanging = &continuum.branches[0].representative;
    assert_eq!(hanging.q, vec![0.0, 0.0]);
    // The cart's drift is set aside: the pendulum hanging from it is stable.
    assert_eq!(hanging.stability, Stability::Stable);
    // The pendulum on a free cart swings at ω² = (g/l)(1 + m/M_cart).
    assert_vec_close(&hanging.frequencies, &[(9.81_f64 / 0.5 * 1.5).sqrt()], 1e-10, "ω");
    let inverted = &continuum.branches[1].representative;
    assert_eq!(inverted.q, vec![0.0, PI]);
    assert_eq!(inverted.stability, Stability::Unstable);
}

// ---------------------------------------------------------------------------
// Rotating and gyroscopic systems.
// ---------------------------------------------------------------------------

#[test]
fn bead_on_a_slowly_spinning_hoop_rests_at_the_bottom() {
    let (a, g, w) = (1.0, 9.81, 2.0);
    let mut hoop = BeadOnHoop { m: 0.3, a, g, w };
    let set = search(&mut hoop);
    assert_eq!(set.points.len(), 2, "{set:?}");
    assert_eq!(set.points[0].q, vec![0.0]);
    assert_eq!(set.points[0].stability, Stability::Stable);
    assert_vec_close(&set.points[0].frequencies, &[(g / a - w * w).sqrt()], 1e-12, "Ω");
    assert_eq!(set.points[1].q, vec![PI]);
    assert_eq!(set.points[1].stability, Stability::Unstable);
}

#[test]
fn bead_on_a_fast_spinning_hoop_rises_to_the_side() {
    let (a, g, w) = (0.5, 9.81, 6.0);
    let mut hoop = BeadOnHoop { m: 0.3, a, g, w };
    let set = search(&mut hoop);
    let theta0 = (g / (a * w * w)).acos();
    assert_eq!(set.points.len(), 4, "{set:?}");
    let stable: Vec<&Equilibrium> = set.points.iter().filter(|p| p.stability == Stability::Stable).collect();
    assert_eq!(stable.len(), 2);
    assert_close(stable[0].q[0], -theta0, 1e-12, "left");
    assert_close(stable[1].q[0], theta0, 1e-12, "right");
    for point in &stable {
        assert_vec_close(&point.frequencies, &[w * theta0.sin()], 1e-10, "Ω");
    }
    let unstable: Vec<f64> = set.points.iter().filter(|p| p.stability == Stability::Unstable).map(|p| p.q[0]).collect();
    assert_eq!(unstable, vec![0.0, PI]);

    // A given range confines the search.
    let options = SearchOptions::default().with_range(0, 0.1, 1.5);
    let confined = find_equilibria(&mut hoop, &options).expect("search");
    assert_eq!(confined.points.len(), 1);
    assert_close(confined.points[0].q[0], theta0, 1e-12, "confined");
}

/// A charged particle (charge·field = qb) on the potential hill V = −½k(x² + y²).
fn charged_particle_on_a_hill(m: f64, k: f64, qb: f64) -> Linear {
    Linear::new(&[m, 0.0, 0.0, m], &[-k, 0.0, 0.0, -k], &[0.0, -qb, qb, 0.0])
}

#[test]
fn magnetic_field_stabilizes_a_potential_hill_above_the_threshold() {
    // m z'' = −i qB z' + k z with z = x + iy gives s = i(−qB ± √((qB)² − 4mk))/(2m):
    // stable exactly when (qB)² > 4mk, with ω = (|qB| ∓ √((qB)² − 4mk))/(2m).
    let (m, k) = (1.0, 1.0);
    for qb in [3.0_f64, 2.5] {
        let mut particle = charged_particle_on_a_hill(m, k, qb);
        let set = search(&mut particle);
        assert_eq!(set.points.len(), 1, "{set:?}");
        let origin = &set.points[0];
        assert_eq!(origin.q, vec![0.0, 0.0]);
        assert_eq!(origin.stability, Stability::Stable, "qB = {qb}");
        let root = (qb * qb - 4.0 * m * k).sqrt();
        let expected = [(qb - root) / (2.0 * m), (qb + root) / (2.0 * m)];
        assert_vec_close(&origin.frequencies, &expected, 1e-10, "ω±");
        assert!(origin.eigenvalues.iter().all(|&(re, _)| re.abs() < 1e-12));

        let modes = normal_modes(&mut particle, &[0.0, 0.0]).expect("modes");
        assert_eq!(modes.method, LinearMethod::FirstOrder);
        assert_vec_close(&omegas(&modes), &expected, 1e-10, "mode ω");
        for mode in &modes.modes {
            // Circular motion: x = cos ωt, y = ± sin ωt.
            assert_vec_close(&mode.shape, &[1.0, 0.0], 1e-9, "in-phase part");
            assert_close(mode.quadrature[1].abs(), 1.0, 1e-9, "quadrature");
            assert_close(mode.damping_rate, 0.0, 1e-10, "no damping");
        }
    }
    // Exactly at the threshold the double frequency √(k/m) is a Jordan block: marginal.
    let mut critical = charged_particle_on_a_hill(m, k, 2.0);
    let set = search(&mut critical);
    assert_eq!(set.points[0].stability, Stability::Marginal);
    for qb in [1.5_f64, 1.9] {
        let mut particle = charged_particle_on_a_hill(m, k, qb);
        let set = search(&mut particle);
        assert_eq!(set.points.len(), 1);
        assert_eq!(set.points[0].stability, Stability::Unstable, "qB = {qb}");
    }
}

#[test]
fn damped_oscillator_is_stable_with_decaying_eigenvalues() {
    let (m, k, c) = (2.0, 8.0, 0.8);
    let mut oscillator = Linear::new(&[m], &[k], &[c]);
    let set = search(&mut oscillator);
    assert_eq!(set.points.len(), 1);
    let origin = &set.points[0];
    assert_eq!(origin.stability, Stability::Stable);
    let gamma = c / (2.0 * m);
    let omega_d = (k / m - gamma * gamma).sqrt();
    assert_vec_close(&[origin.eigenvalues[0].0, origin.eigenvalues[0].1], &[-gamma, -omega_d], 1e-12, "λ₋");
    assert_vec_close(&[origin.eigenvalues[1].0, origin.eigenvalues[1].1], &[-gamma, omega_d], 1e-12, "λ₊");
    assert_vec_close(&origin.frequencies, &[omega_d], 1e-12, "ω_d");
    let modes = normal_modes(&mut oscillator, &[0.0]).expect("modes");
    assert_eq!(modes.modes.len(), 1);
    assert_close(modes.modes[0].omega, omega_d, 1e-12, "mode ω");
    assert_close(modes.modes[0].damping_rate, gamma, 1e-12, "mode γ");
    assert_vec_close(&modes.modes[0].shape, &[1.0], 1e-12, "shape");

    // Overdamped: no oscillation, two decaying real modes.
    let mut overdamped = Linear::new(&[1.0], &[1.0], &[3.0]);
    let modes = normal_modes(&mut overdamped, &[0.0]).expect("modes");
    assert!(modes.modes.is_empty());
    let exponents: Vec<f64> = modes.real_modes.iter().map(|r| r.exponent).collect();
    let root = 5.0_f64.sqrt();
    assert_vec_close(&exponents, &[(-3.0 + root) / 2.0, (-3.0 - root) / 2.0], 1e-12, "exponents");
}

#[test]
fn defective_and_semisimple_repeated_imaginary_eigenvalues() {
    // A circulatory (non-symmetric) stiffness K = [[1, 1], [0, 1]] gives A a Jordan
    // block at ±i: the motion grows like t·sin t, which linear analysis calls marginal.
    let mut jordan = Linear::new(&[1.0, 0.0, 0.0, 1.0], &[1.0, 1.0, 0.0, 1.0], &[0.0; 4]);
    let set = search(&mut jordan);
    assert_eq!(set.points.len(), 1);
    assert_eq!(set.points[0].stability, Stability::Marginal, "{:?}", set.points[0]);
    // Two identical oscillators with a gyroscopic coupling of 10⁻¹¹ take the first-order
    // route; their double ±i is semisimple (split far below the cluster width), so stable.
    let mut semisimple = Linear::new(&[1.0, 0.0, 0.0, 1.0], &[1.0, 0.0, 0.0, 1.0], &[0.0, 1e-11, -1e-11, 0.0]);
    let set = search(&mut semisimple);
    assert_eq!(set.points[0].stability, Stability::Stable, "{:?}", set.points[0]);
}

// ---------------------------------------------------------------------------
// Degenerate, empty and erroneous cases.
// ---------------------------------------------------------------------------

#[test]
fn quartic_well_is_one_isolated_degenerate_point() {
    let mut quartic = OneDimensional { force: |x| -4.0 * x * x * x, derivative: |x| -12.0 * x * x };
    let set = search(&mut quartic);
    assert!(set.continuum.is_none(), "{set:?}");
    assert_eq!(set.points.len(), 1, "{set:?}");
    assert_eq!(set.points[0].q, vec![0.0]);
    assert_eq!(set.points[0].stability, Stability::Marginal);
}

#[test]
fn degenerate_points_away_from_the_origin_are_found_once_and_marginal() {
    // V = (x − 0.777)⁴: Newton approaches the root only linearly, from both sides.
    let mut shifted = OneDimensional {
        force: |x| -4.0 * (x - 0.777) * (x - 0.777) * (x - 0.777),
        derivative: |x| -12.0 * (x - 0.777) * (x - 0.777),
    };
    let set = search(&mut shifted);
    assert!(set.continuum.is_none(), "{set:?}");
    assert_eq!(set.points.len(), 1, "{set:?}");
    assert_close(set.points[0].q[0], 0.777, 1e-3, "quartic minimum");
    assert_eq!(set.points[0].stability, Stability::Marginal);
    assert!(set.points[0].eigenvalues.iter().all(|&(re, im)| re == 0.0 && im == 0.0));
    // V = (x − 0.5)³: an inflection point, zero stiffness at linear order.
    let mut inflection = OneDimensional { force: |x| -3.0 * (x - 0.5) * (x - 0.5), derivative: |x| -6.0 * (x - 0.5) };
    let set = search(&mut inflection);
    assert_eq!(set.points.len(), 1, "{set:?}");
    assert_close(set.points[0].q[0], 0.5, 1e-3, "inflection");
    assert_eq!(set.points[0].stability, Stability::Marginal);
}

#[test]
fn systems_without_equilibria_give_an_empty_set() {
    let mut constant = OneDimensional { force: |_| -9.81, derivative: |_| 0.0 };
    assert!(search(&mut constant).is_empty());
    // A push that dies off with distance has F → 0 only at infinity.
    let mut dying = OneDimensional { force: |x| (-x * x).exp(), derivative: |x| -2.0 * x * (-x * x).exp() };
    let set = search(&mut dying);
    assert!(set.is_empty(), "{set:?}");
}

#[test]
fn errors_are_typed() {
    let mut pendulum = NLinkPendulum::new(2);
    assert!(matches!(normal_modes(&mut pendulum, &[0.5, 0.0]), Err(AnalysisError::NotAnEquilibrium { .. })));
    assert_eq!(normal_modes(&mut pendulum, &[0.0]).unwrap_err(), AnalysisError::WrongLength { expected: 2, found: 1 });
    let bad_range = SearchOptions::default().with_range(0, 1.0, -1.0);
    assert!(matches!(find_equilibria(&mut pendulum, &bad_range), Err(AnalysisError::InvalidRange { coord: 0, .. })));
    let unknown = SearchOptions::default().with_range(5, 0.0, 1.0);
    assert!(matches!(find_equilibria(&mut pendulum, &unknown), Err(AnalysisError::UnknownCoordinate { coord: 5, .. })));
    let mut singular = Linear::conservative(&[1.0, 1.0, 1.0, 1.0], &[1.0, 0.0, 0.0, 1.0]);
    assert!(matches!(
        normal_modes(&mut singular, &[0.0, 0.0]),
        Err(AnalysisError::MassMatrixNotPositiveDefinite { .. })
    ));
    let set = search(&mut singular);
    assert!(set.points.is_empty() && set.singular == vec![vec![0.0, 0.0]], "{set:?}");
    assert!(matches!(normal_modes(&mut Broken, &[0.0]), Err(AnalysisError::NonFinite { .. })));
    assert!(matches!(
        find_equilibria(&mut Broken, &SearchOptions::default()),
        Err(AnalysisError::UndefinedEverywhere { kernel: "forcing", .. })
    ));
    let empty = SearchOptions::default().with_domain(0, Domain { lo: 1.0, hi: 1.0 });
    assert!(matches!(find_equilibria(&mut pendulum, &empty), Err(AnalysisError::EmptyDomain { coord: 0, .. })));
}

/// A system defined only for |q| < 1 (M = 1, F = −q/√(1 − q²)): the starts
/// outside are dropped, the one equilibrium q = 0 is found, and its modes
/// (ω = 1) are computed although the probes one scale away are undefined.
struct Bounded;

impl MechanicalSystem for Bounded {
    fn n_coords(&self) -> usize {
        1
    }
    fn is_angle(&self, _a: usize) -> bool {
        false
    }
    fn mass_matrix(&mut self, _q: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    fn forcing(&mut self, q: &[f64], _qd: &[f64], out: &mut [f64]) {
        out[0] = -q[0] / (1.0 - q[0] * q[0]).sqrt();
    }
    fn forcing_jacobians(&mut self, q: &[f64], _qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        dfdq[0] = -(1.0 - q[0] * q[0]).powf(-1.5);
        dfdqd[0] = 0.0;
    }
    fn scale(&self, _a: usize) -> f64 {
        2.0
    }
}

#[test]
fn starts_and_probes_where_the_system_is_undefined_are_dropped() {
    let set = search(&mut Bounded);
    assert_eq!(set.points.len(), 1, "{set:?}");
    assert_close(set.points[0].q[0], 0.0, 1e-12, "the equilibrium");
    let modes = normal_modes(&mut Bounded, &[0.0]).expect("modes");
    assert_vec_close(&omegas(&modes), &[1.0], 1e-12, "ω");
}

// ---------------------------------------------------------------------------
// The linearization about a state and the scale of λ.
// ---------------------------------------------------------------------------

#[test]
fn frequency_scale_finds_k_over_m_and_refuses_mixed_parameters() {
    // Parameters (m, k, a): M = m, K = k, with `a` not entering at all.
    let evaluate = |p: &[f64]| Some((DMatrix::from_element(1, 1, p[0]), DMatrix::from_element(1, 1, p[1]), 0.0));
    let scale = linear::frequency_scale(&[2.0, 3.0, 5.0], 1e-12, evaluate).expect("a scale");
    assert_eq!(scale.powers, vec![(0, -1), (1, 1)]);
    assert!((scale.value - 1.5).abs() < 1e-15);
    // K = k1 + k2: not homogeneous in either spring alone.
    let mixed = |p: &[f64]| Some((DMatrix::from_element(1, 1, 1.0), DMatrix::from_element(1, 1, p[0] + p[1]), 0.0));
    assert!(linear::frequency_scale(&[2.0, 3.0], 1e-12, mixed).is_none());
    // A state that moves off balance when a parameter is doubled has no scale.
    let moving = |p: &[f64]| Some((DMatrix::from_element(1, 1, 1.0), DMatrix::from_element(1, 1, 1.0), p[0] - 2.0));
    assert!(linear::frequency_scale(&[2.0], 1e-12, moving).is_none());
}

#[test]
fn the_n_link_pendulum_linearized_at_rest_matches_its_stability_analysis() {
    let mut system = NLinkPendulum::new(3);
    let q = vec![0.0; 3];
    let linear = linearize_state(&mut system, &q, &[0.0; 3]).expect("linearizes");
    let reference = analyze(&linearize(&mut system, &q).expect("linearizes")).expect("analyzes");
    assert_eq!(linear.method, LinearMethod::Natural);
    assert_eq!(linear.stability, reference.stability);
    let frequencies: Vec<f64> = linear.omega_squared.iter().map(|w2| w2.sqrt()).collect();
    for (a, b) in frequencies.iter().zip(&reference.frequencies) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    }
    assert!(linear.residual.balanced() && linear.gyroscopic.amax() == 0.0);
    assert!(linear.input.is_none() && linear.input_first_order.is_none());
}
