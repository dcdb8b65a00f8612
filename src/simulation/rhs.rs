//! The first-order right-hand side of M(q, t) q'' = F(q, q', t): evaluate
//! the kernels into buffers allocated once, then solve for q''.
//!
//! For up to [`MAX_FIXED`] coordinates the solve is specialised to the size:
//! an `L D Lᵀ` factorisation on stack arrays, loops the compiler unrolls,
//! and no copy of M kept for the fallback (the kernel's output is left
//! intact for it: the general Cholesky, then LU).

use crate::numeric::linalg::{MAX_FIXED, ldlt_solve_fixed, solve_in_place};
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
        match self.system.n {
            1 => self.accelerations_fixed::<1>(t, y, acc),
            2 => self.accelerations_fixed::<2>(t, y, acc),
            3 => self.accelerations_fixed::<3>(t, y, acc),
            4 => self.accelerations_fixed::<4>(t, y, acc),
            5 => self.accelerations_fixed::<5>(t, y, acc),
            6 => self.accelerations_fixed::<6>(t, y, acc),
            7 => self.accelerations_fixed::<7>(t, y, acc),
            8 => self.accelerations_fixed::<8>(t, y, acc),
            _ => {
                self.evaluate(t, y);
                self.solve_general(y, acc)
            }
        }
    }

    /// [`MechanicalRhs::accelerations`] for `N` coordinates.
    #[inline(always)]
    fn accelerations_fixed<const N: usize>(&mut self, t: f64, y: &[f64], acc: &mut [f64]) -> Result<(), RhsError> {
        const { assert!(N <= MAX_FIXED) };
        self.evaluate(t, &y[..2 * N]);
        let mut q2: [f64; N] = std::array::from_fn(|i| self.terms[N * N + i]);
        if ldlt_solve_fixed::<N>(&self.terms[..N * N], &mut q2) {
            acc[..N].copy_from_slice(&q2);
            Ok(())
        } else {
            self.solve_general(y, acc)
        }
    }

    /// Writes M and F at (t, y) into `terms`.
    fn evaluate(&mut self, t: f64, y: &[f64]) {
        self.vars[0] = t;
        self.vars[1..].copy_from_slice(y);
        self.system.dynamics.call(&self.vars, &self.system.params, &mut self.terms);
    }

    /// Solves M q'' = F from `terms` (which it overwrites) into `acc`:
    /// Cholesky, else LU.
    fn solve_general(&mut self, y: &[f64], acc: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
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
        /// y' = (q', q'') for `N` coordinates, every length known.
        fn fixed<const N: usize>(
            rhs: &mut MechanicalRhs<'_>,
            t: f64,
            y: &[f64],
            dy: &mut [f64],
        ) -> Result<(), RhsError> {
            let (dq, dv) = dy[..2 * N].split_at_mut(N);
            dq.copy_from_slice(&y[N..2 * N]);
            rhs.accelerations_fixed::<N>(t, y, dv)
        }
        match self.system.n {
            1 => fixed::<1>(self, t, y, dy),
            2 => fixed::<2>(self, t, y, dy),
            3 => fixed::<3>(self, t, y, dy),
            4 => fixed::<4>(self, t, y, dy),
            5 => fixed::<5>(self, t, y, dy),
            6 => fixed::<6>(self, t, y, dy),
            7 => fixed::<7>(self, t, y, dy),
            8 => fixed::<8>(self, t, y, dy),
            n => {
                let (dq, dv) = dy.split_at_mut(n);
                dq.copy_from_slice(&y[n..]);
                self.accelerations(t, y, dv)
            }
        }
    }
}
