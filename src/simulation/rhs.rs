//! The first-order right-hand side of M(q, t) q'' = F(q, q', t): evaluate
//! the kernels into buffers allocated once, then solve for q''.

use crate::numeric::linalg::solve_in_place;
use crate::numeric::ode::{OdeSystem, RhsError};

use super::compiled::CompiledSystem;

/// y = (q, q') → y' = (q', q''), with work buffers allocated once.
pub struct MechanicalRhs<'a> {
    system: &'a CompiledSystem,
    vars: Vec<f64>,
    /// The outputs of the dynamics kernel: M (n²) then F (n).
    terms: Vec<f64>,
    backup: Vec<f64>,
    pivots: Vec<usize>,
}

impl<'a> MechanicalRhs<'a> {
    /// A right-hand side over compiled kernels.
    pub fn new(system: &'a CompiledSystem) -> MechanicalRhs<'a> {
        let n = system.n;
        MechanicalRhs {
            system,
            vars: vec![0.0; 1 + 2 * n],
            terms: vec![0.0; n * n + n],
            backup: vec![0.0; n * n],
            pivots: vec![0; n],
        }
    }

    /// q'' at (t, q, q'), written into `acc`.
    pub fn accelerations(&mut self, t: f64, y: &[f64], acc: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        self.vars[0] = t;
        self.vars[1..].copy_from_slice(y);
        self.system.dynamics.call(&self.vars, &self.system.params, &mut self.terms);
        let (mass, forcing) = self.terms.split_at_mut(n * n);
        acc.copy_from_slice(forcing);
        solve_in_place(mass, acc, n, &mut self.backup, &mut self.pivots).map_err(|_| {
            let at = self.system.configuration(y);
            RhsError::new(CompiledSystem::singular_message("the mass matrix", &at))
        })
    }
}

impl OdeSystem for MechanicalRhs<'_> {
    fn dim(&self) -> usize {
        2 * self.system.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        let (dq, dv) = dy.split_at_mut(n);
        dq.copy_from_slice(&y[n..]);
        self.accelerations(t, y, dv)
    }
}
