//! Shared by the benches: the planar n-link pendulum as mech source, and
//! the same equations written out by hand in Rust as the baseline.

#![allow(dead_code)]

use mech::derive::System;
use mech::numeric::linalg::solve_in_place;
use mech::numeric::ode::{OdeSystem, RhsError};
use mech::session::{Mode, Session};

/// The mech source of a planar chain of `n` point masses `m` on massless
/// rods `l` under gravity `g`, every angle 0.5 rad from the downward vertical
/// and at rest.
pub fn chain_source(n: usize) -> String {
    let mut src = String::from("param m = 1, l = 1, g = 9.81\ncoord ");
    src += &(1..=n).map(|i| format!("q{i}: angle")).collect::<Vec<_>>().join(", ");
    src += "\nlet r1 = l*(sin(q1), -cos(q1))\n";
    for i in 2..=n {
        src += &format!("let r{i} = r{} + l*(sin(q{i}), -cos(q{i}))\n", i - 1);
    }
    for i in 1..=n {
        src += &format!("particle b{i} mass m at r{i}\n");
    }
    src += "gravity (0, -g)\ninit ";
    src += &(1..=n).map(|i| format!("q{i} = 0.5")).collect::<Vec<_>>().join(", ");
    src += "\n";
    src
}

/// [`chain_source`] with units on its parameters, coordinates and initial
/// angles (`m = 1 kg`, `q1: rad`, `q1 = 0.5 rad`), so `mech` checks its dimensions.
pub fn chain_source_with_units(n: usize) -> String {
    let mut src =
        chain_source(n).replacen("param m = 1, l = 1, g = 9.81", "param m = 1 kg, l = 1 m, g = 9.81 m/s^2", 1);
    for i in 1..=n {
        src = src.replacen(&format!("q{i}: angle"), &format!("q{i}: rad"), 1);
        src = src.replacen(&format!("q{i} = 0.5"), &format!("q{i} = 0.5 rad"), 1);
    }
    src
}

/// A session with `source` parsed and derived (what `mech check` does).
pub fn load(source: &str) -> Session {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("chain.mech", source);
    if session.load_model_only(id).is_err() {
        panic!("the chain model derives");
    }
    session
}

/// The session of [`load`] and a copy of its derived system.
pub fn derive(source: &str) -> (Session, System) {
    let session = load(source);
    let system = session.system().expect("derived").clone();
    (session, system)
}

/// The chain's equations written by hand: with c_ij = n − max(i, j)
/// (0-based), M_ij = c_ij m l² cos(θi − θj) and
/// F_i = −Σ_j c_ij m l² sin(θi − θj) θj'² − (n − i) m g l sin θi,
/// the differences expanded by the angle-addition formulas so that only
/// 2n sines and cosines are computed; then the same Cholesky solve as mech.
pub struct HandChain {
    n: usize,
    m: f64,
    l: f64,
    g: f64,
    sin: Vec<f64>,
    cos: Vec<f64>,
    mass: Vec<f64>,
    backup: Vec<f64>,
    pivots: Vec<usize>,
}

impl HandChain {
    /// The chain with m = l = 1, g = 9.81.
    pub fn new(n: usize) -> HandChain {
        HandChain {
            n,
            m: 1.0,
            l: 1.0,
            g: 9.81,
            sin: vec![0.0; n],
            cos: vec![0.0; n],
            mass: vec![0.0; n * n],
            backup: vec![0.0; n * n],
            pivots: vec![0; n],
        }
    }
}

impl OdeSystem for HandChain {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.n;
        let (q, v) = y.split_at(n);
        for i in 0..n {
            self.sin[i] = q[i].sin();
            self.cos[i] = q[i].cos();
        }
        let ml2 = self.m * self.l * self.l;
        let (dq, acc) = dy.split_at_mut(n);
        dq.copy_from_slice(v);
        for i in 0..n {
            let (si, ci) = (self.sin[i], self.cos[i]);
            let mut f = -((n - i) as f64) * self.m * self.g * self.l * si;
            for j in 0..n {
                let w = (n - i.max(j)) as f64 * ml2;
                let (sj, cj) = (self.sin[j], self.cos[j]);
                self.mass[i * n + j] = w * (ci * cj + si * sj);
                f -= w * (si * cj - ci * sj) * v[j] * v[j];
            }
            acc[i] = f;
        }
        solve_in_place(&mut self.mass, acc, n, &mut self.backup, &mut self.pivots)
            .map_err(|_| RhsError::new("singular mass matrix"))
    }
}
