//! The Taylor series of a mechanical motion, for `method taylor`: the
//! series of M(q) and F(t, q, q') along the motion come from the tape of
//! their expressions ([`SeriesTape`]), and M q'' = F is solved order by
//! order,
//!
//!   M₀ a_k = F_k − Σ_{j=1}^{k} M_j a_{k−j},   q_{k+1} = v_k/(k+1),   v_{k+1} = a_k/(k+1),
//!
//! with M₀⁻¹ formed once per step from its Cholesky factor (none of M's
//! constant entries enter the sum). When M is constant, a = M⁻¹F is a fixed
//! combination of the outputs, and orders 1 to p − 1 run as one compiled
//! function ([`jit::compile_series`], prepared by [`TaylorRhs::prepare`];
//! the interpreter when the tape is too large, with the same bits). Models
//! with constraints or switching forces have no such series:
//! [`TaylorRhs::new`] says which.

use crate::jit::{self, Kernel};
use crate::numeric::linalg::{cholesky_factor, cholesky_substitute};
use crate::numeric::ode::{OdeSystem, RhsError};
use crate::symbolic::series::{DerivativeRow, SeriesError, SeriesOutput, SeriesTape};

use super::compiled::CompiledSystem;
use super::rhs::MechanicalRhs;

/// Why a model has no Taylor series of its motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoSeries {
    /// Its constraints make the motion a differential-algebraic system.
    Constraints,
    /// Its forces depend on the constraint forces (friction μ|N|).
    Coupled,
    /// Its forces switch across surfaces (`sign`).
    Switching,
    /// An expression has a symbol that is neither a coordinate, a velocity,
    /// the time nor a parameter.
    Unresolved,
    /// The run asked for is of Hamilton's equations (`canonical`), whose
    /// series is not built (the Lagrangian run is the same motion).
    Canonical,
}

/// The relative pivot floor of M₀'s Cholesky factorisation.
const CHOLESKY_TOLERANCE: f64 = 1e-14;

/// y' = (q', M⁻¹F) with its Taylor series (see the module documentation).
pub struct TaylorRhs<'a> {
    /// The system, for plain right-hand sides and messages.
    system: &'a CompiledSystem,
    /// The compiled right-hand side.
    rhs: MechanicalRhs<'a>,
    /// The series of M (row-major, n²) then F (n).
    tape: SeriesTape,
    /// The order the tape is sized for.
    order: usize,
    /// Whether every entry of M is constant.
    constant_mass: bool,
    /// Whether `inverse` holds M₀⁻¹ (of this step, or of the run when M is constant).
    inverted: bool,
    /// M₀, then its Cholesky factor.
    factor: Vec<f64>,
    /// M₀⁻¹, row-major.
    inverse: Vec<f64>,
    /// The accelerations' coefficients, coordinate after coordinate.
    accelerations: Vec<f64>,
    /// One right-hand side of the order-by-order solve.
    work: Vec<f64>,
    /// For a constant M: q' = v and q'' = M⁻¹F as rows of outputs (empty
    /// until M⁻¹ is known).
    rows: Vec<DerivativeRow>,
    /// For a constant M: orders 1 to p − 1 compiled, for the order it was
    /// prepared for.
    compiled: Option<(usize, Kernel)>,
}

impl<'a> TaylorRhs<'a> {
    /// The series of `system`'s motion.
    ///
    /// # Errors
    ///
    /// [`NoSeries`] for a model whose motion has none.
    pub fn new(system: &'a CompiledSystem) -> Result<TaylorRhs<'a>, NoSeries> {
        if system.constraints.is_some() {
            return Err(NoSeries::Constraints);
        }
        if system.coupling.is_some() {
            return Err(NoSeries::Coupled);
        }
        if system.switching.is_some() {
            return Err(NoSeries::Switching);
        }
        let exprs = &system.exprs;
        let roots: Vec<_> = exprs.mass.iter().chain(&exprs.forcing).copied().collect();
        let params = |s| exprs.params.iter().position(|&p| p == s).map(|i| system.params[i]);
        let tape = SeriesTape::new(&exprs.arena, &roots, &exprs.vars, &params).map_err(|e| match e {
            SeriesError::UnknownSymbol(_) => NoSeries::Unresolved,
        })?;
        let n = system.n;
        let constant_mass = (0..n * n).all(|i| matches!(tape.output(i), SeriesOutput::Constant(_)));
        Ok(TaylorRhs {
            system,
            rhs: MechanicalRhs::new(system),
            tape,
            order: usize::MAX,
            constant_mass,
            inverted: false,
            factor: vec![0.0; n * n],
            inverse: vec![0.0; n * n],
            accelerations: Vec::new(),
            work: vec![0.0; n],
            rows: Vec::new(),
            compiled: None,
        })
    }

    /// The compiled expansion, when [`TaylorRhs::prepare`] made one.
    pub fn compiled(&self) -> Option<&Kernel> {
        self.compiled.as_ref().map(|(_, kernel)| kernel)
    }

    /// Uses `kernel`, the compiled expansion of order `order` of this same
    /// system with the same parameter values (from an earlier
    /// [`TaylorRhs::compiled`]).
    pub fn use_compiled(&mut self, order: usize, kernel: Kernel) {
        if self.constant_mass {
            self.compiled = Some((order, kernel));
        }
    }

    /// Compiles the expansion of order `order` when M is constant and the
    /// tape is not too large ([`jit::MAX_SERIES_WORK`]); otherwise, or
    /// should compiling fail, the interpreter computes the same bits.
    pub fn prepare(&mut self, order: usize) {
        if !self.constant_mass || jit::series_work(&self.tape, order) > jit::MAX_SERIES_WORK {
            return;
        }
        if self.compiled.as_ref().is_some_and(|(o, _)| *o == order) {
            return;
        }
        // M is constant: its inverse (and so the rows) does not depend on the state.
        let n = self.system.n;
        if !self.inverted && self.invert_mass(&vec![0.0; 2 * n]).is_err() {
            return;
        }
        self.compiled = jit::compile_series(&self.tape, &self.rows, order).ok().map(|kernel| (order, kernel));
    }

    /// Forms M₀⁻¹ at state `y` from the order-0 coefficients of M.
    fn invert_mass(&mut self, y: &[f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        for i in 0..n * n {
            self.factor[i] = self.output(i, 0);
        }
        if cholesky_factor(&mut self.factor, n, CHOLESKY_TOLERANCE).is_err() {
            let at = self.system.configuration(y);
            return Err(RhsError::new(CompiledSystem::singular_message("the mass matrix", &at)));
        }
        for column in 0..n {
            self.work.fill(0.0);
            self.work[column] = 1.0;
            cholesky_substitute(&self.factor, &mut self.work, n);
            for row in 0..n {
                self.inverse[row * n + column] = self.work[row];
            }
        }
        self.inverted = self.constant_mass;
        if self.constant_mass {
            // q_a' = v_a (variable 1 + n + a), q_a'' = Σ_b (M⁻¹)_ab F_b.
            self.rows = (0..n)
                .map(|a| DerivativeRow { var: 1 + a, terms: vec![(1.0, SeriesOutput::Slot(1 + n + a))] })
                .chain((0..n).map(|a| DerivativeRow {
                    var: 1 + n + a,
                    terms: (0..n).map(|b| (self.inverse[a * n + b], self.tape.output(n * n + b))).collect(),
                }))
                .collect();
        }
        Ok(())
    }

    /// Coefficient k of output i.
    fn output(&self, i: usize, k: usize) -> f64 {
        match self.tape.output(i) {
            SeriesOutput::Constant(c) => {
                if k == 0 {
                    c
                } else {
                    0.0
                }
            }
            SeriesOutput::Slot(slot) => self.tape.coefficients(slot)[k],
        }
    }
}

impl OdeSystem for TaylorRhs<'_> {
    fn dim(&self) -> usize {
        2 * self.system.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.rhs.rhs(t, y, dy)
    }

    fn has_taylor_series(&self) -> bool {
        true
    }

    fn taylor_series(&mut self, t: f64, y: &[f64], order: usize, series: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        let width = order + 1;
        if self.order != order {
            self.tape.set_order(order);
            self.accelerations = vec![0.0; n * width];
            self.order = order;
        }
        // The variables [t, q, q'] at order 0 (and t's own series).
        let time = self.tape.variable_mut(0);
        time.fill(0.0);
        time[0] = t;
        if order >= 1 {
            time[1] = 1.0;
        }
        for (i, &value) in y.iter().enumerate() {
            self.tape.variable_mut(1 + i)[0] = value;
        }
        if self.constant_mass {
            self.tape.compute(0);
            if !self.inverted {
                self.invert_mass(y)?;
            }
            self.tape.advance(0, &self.rows);
            match &self.compiled {
                Some((o, kernel)) if *o == order => kernel.call(&[], &[], self.tape.all_coefficients_mut()),
                _ => {
                    for k in 1..order {
                        self.tape.compute(k);
                        self.tape.advance(k, &self.rows);
                    }
                }
            }
        } else {
            self.general_orders(y, order)?;
        }
        series[..2 * n * width].copy_from_slice(&self.tape.all_coefficients_mut()[width..(1 + 2 * n) * width]);
        Ok(())
    }
}

impl TaylorRhs<'_> {
    /// Orders 0 to p − 1 for a mass matrix that varies along the motion.
    fn general_orders(&mut self, y: &[f64], order: usize) -> Result<(), RhsError> {
        let n = self.system.n;
        let width = order + 1;
        for k in 0..order {
            self.tape.compute(k);
            if k == 0 {
                self.invert_mass(y)?;
            }
            // M₀ a_k = F_k − Σ_{j=1}^{k} M_j a_{k−j}.
            for a in 0..n {
                let mut rhs = self.output(n * n + a, k);
                if !self.constant_mass {
                    for j in 1..=k {
                        for b in 0..n {
                            rhs -= self.output(a * n + b, j) * self.accelerations[b * width + k - j];
                        }
                    }
                }
                self.work[a] = rhs;
            }
            let next = (k + 1) as f64;
            let coefficients = self.tape.all_coefficients_mut();
            for a in 0..n {
                let row = &self.inverse[a * n..(a + 1) * n];
                let acceleration = row.iter().zip(&self.work).fold(0.0, |acc, (m, r)| acc + m * r);
                self.accelerations[a * width + k] = acceleration;
                // The variables' slots: q_a is 1 + a, q_a' is 1 + n + a.
                let (q, v) = ((1 + a) * width, (1 + n + a) * width);
                coefficients[q + k + 1] = coefficients[v + k] / next;
                coefficients[v + k + 1] = acceleration / next;
            }
        }
        Ok(())
    }
}
