//! `extremize`: the extremal of the functional ∫L dx between two ends, as
//! a two-point boundary-value problem solved by collocation
//! (`numeric::bvp`) over the compiled Euler–Lagrange equations
//! (`simulation::extremal`), with no initial guess asked of the user.
//!
//! What is solved:
//! - Isoperimetric constraints ∫G_k dx = c_k make the integrand L + Σ λ_k
//!   G_k, the multipliers λ_k parameters of a model derived again, and
//!   unknowns (constant states) of the boundary-value problem.
//! - An integrand that is not finite at an end (the brachistochrone
//!   released from rest, 1/√(h − y) at y = h, whose cycloid leaves the
//!   start vertically, y ∝ x^(2/3)) is solved in a stretched variable s on
//!   [0, 1], x = a + (b − a) s³ (x = b − (b − a)(1 − s)³ at a singular last
//!   end, the quintic 10s³ − 15s⁴ + 6s⁵ when both are): the functional is
//!   ∫L(x(s), y, y_s/x_s) x_s ds, whose extremal is the same curve and is
//!   smooth in s (y ∝ s² at the cusp), and Gauss collocation never
//!   evaluates the integrand at the ends. Next to such an end the terms of
//!   the equations in s grow like 1/s² and cancel, so there M and F are
//!   evaluated in double-double (`PRECISE_WIDTH`); only the system in s
//!   is compiled (the first integrals come from its kernels too).
//! - The starts, none of them the user's: the straight line between the
//!   ends (constant to a free end), then the line bent by a sine bump of
//!   ±1/4, ±1/2, ±3/4 of the scale of the problem; with one isoperimetric
//!   constraint, the bumps whose amplitude meets it instead (found along a
//!   scan of amplitudes), so that the constraint's linearization is not
//!   degenerate at the start (the length's derivative vanishes on a
//!   straight line); the multipliers start at their least-squares fit of
//!   the Euler–Lagrange equations along the start. Every start is solved on
//!   the first mesh; the distinct extremals found are then solved to the
//!   tolerance, and the one of least value is reported first.

use std::time::Instant;

use rayon::prelude::*;

use crate::Error;
use crate::derive::System;
use crate::numeric::bvp::{self, BvpFailure, BvpOptions, Collocation, Grading};
use crate::numeric::ode::{Method, Outcome, StopReason, Trajectory};
use crate::simulation::extremal::{CompiledExtremal, EndCondition};
use crate::simulation::{Simulation, StateVariables};
use crate::symbolic::{ExprArena, ExprId, Func, Number, SymbolId};
use crate::syntax::ast::Expr;
use crate::syntax::diagnostic::format_number;

use super::Engine;
use super::error::EngineError;
use super::report::{ExtremalReport, FirstIntegral, OtherExtremal};

/// The tolerance of `extremize` when none is given.
pub const DEFAULT_EXTREMIZE_TOL: f64 = 1e-10;

/// The intervals of the first mesh when none is given.
pub const DEFAULT_MESH: usize = 16;

/// The fewest samples of the extremal kept as the last trajectory (so that
/// plots draw it as it is, not refined from a few nodes).
const MIN_SAMPLES: usize = 1501;

/// The part of the stretched span next to a singular end where the
/// equations are evaluated in double-double: there the terms of the
/// Euler–Lagrange equations in s grow like 1/s² (s the distance to the end)
/// and cancel to a finite acceleration, so that in `f64` their rounding,
/// 10⁻¹⁶/s² relative, would be carried by every quantity that divides by the
/// vanishing offset (1/√(h − y) at the brachistochrone's cusp) into the
/// value. Beyond it the rounding is below 10⁻¹² of the acceleration.
const PRECISE_WIDTH: f64 = 0.01;

/// One end of the path: the independent variable's value, and each
/// coordinate's (by index; `None` for a free end).
#[derive(Clone, Debug, PartialEq)]
pub struct PathEndSetting {
    /// x at this end.
    pub at: f64,
    /// y at this end per coordinate, `None` where free.
    pub values: Vec<Option<f64>>,
}

/// `integral G = c as name`.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegralSetting {
    /// The multiplier's name.
    pub name: String,
    /// G as written (an expression of x, the coordinates and their derivatives).
    pub integrand: Expr,
    /// c.
    pub value: f64,
}

/// What `extremize` solves.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremizeSettings {
    /// The first end.
    pub from: PathEndSetting,
    /// The last end.
    pub to: PathEndSetting,
    /// The isoperimetric constraints.
    pub constraints: Vec<IntegralSetting>,
    /// Intervals of the first mesh ([`DEFAULT_MESH`] when `None`).
    pub mesh: Option<usize>,
    /// The error allowed ([`DEFAULT_EXTREMIZE_TOL`] when `None`).
    pub tol: Option<f64>,
}

/// Why `extremize` has no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExtremizeError {
    /// The ends are not in increasing order of the independent variable.
    #[error("the path must run to a larger `{independent}`: from {independent} = {from} to {independent} = {to}")]
    NotIncreasing {
        /// The independent variable.
        independent: String,
        /// Its first value.
        from: f64,
        /// Its last value.
        to: f64,
    },
    /// A coordinate is free at both ends.
    #[error("`{coord}` is free at both ends, so nothing fixes it")]
    FreeAtBothEnds {
        /// The coordinate.
        coord: String,
    },
    /// The model has `constraint` statements.
    #[error("`extremize` does not take a model with `constraint` statements yet (`{constraint}`)")]
    ModelConstraints {
        /// The first constraint's name.
        constraint: String,
    },
    /// A multiplier's name is taken.
    #[error("`{name}` already names something in the model")]
    NameTaken {
        /// The name.
        name: String,
    },
    /// The integrand of a constraint is not a scalar function of the path.
    #[error(
        "the integrand of `{name}` must be a number along the path (a function of x, the coordinates and their first derivatives)"
    )]
    BadIntegrand {
        /// The multiplier's name.
        name: String,
    },
    /// No start led to an extremal.
    #[error("no extremal joins the ends: {reason}")]
    NoExtremal {
        /// What was tried, for the hint.
        tried: String,
        /// The last failure.
        reason: String,
        /// Whether Newton's method was going to a place where the
        /// integrand's M vanishes (the soap film pinching off).
        degenerate: bool,
    },
    /// An isoperimetric constraint cannot be met by the starts.
    #[error(
        "`integral … = {}` (`{name}`) cannot be met: along the paths tried, the integral ranges over [{}, {}]",
        format_number(*value),
        format_number(*low),
        format_number(*high)
    )]
    ConstraintUnreachable {
        /// The multiplier's name.
        name: String,
        /// c.
        value: f64,
        /// The least value seen.
        low: f64,
        /// The largest value seen.
        high: f64,
    },
    /// The integrand is not finite on the first mesh of the straight line.
    #[error("the integrand is not finite on the path at {independent} = {at}")]
    IntegrandNotFinite {
        /// The independent variable.
        independent: String,
        /// Where.
        at: f64,
    },
    /// The tolerance was not reached.
    #[error("the extremal was found but not to the tolerance: {reason}")]
    Tolerance {
        /// What the solver said.
        reason: String,
    },
}

impl ExtremizeError {
    /// The stable code.
    pub fn code(&self) -> &'static str {
        match self {
            ExtremizeError::NotIncreasing { .. } => "bad-ends",
            ExtremizeError::FreeAtBothEnds { .. } => "free-at-both-ends",
            ExtremizeError::ModelConstraints { .. } => "constraints-unsupported",
            ExtremizeError::NameTaken { .. } => "duplicate-name",
            ExtremizeError::BadIntegrand { .. } => "not-a-number",
            ExtremizeError::NoExtremal { .. } => "no-extremal",
            ExtremizeError::ConstraintUnreachable { .. } => "constraint-unreachable",
            ExtremizeError::IntegrandNotFinite { .. } => "not-finite",
            ExtremizeError::Tolerance { .. } => "tolerance-not-reached",
        }
    }

    /// What to do about it.
    pub fn hints(&self) -> Vec<String> {
        match self {
            ExtremizeError::NotIncreasing { .. } => vec!["give the end with the smaller value first".into()],
            ExtremizeError::FreeAtBothEnds { coord } => {
                vec![format!("give `{coord}` a value at one end at least (`{coord} = …`)")]
            }
            ExtremizeError::ModelConstraints { .. } => {
                vec!["write the curve in coordinates that satisfy the constraint, or use `subject to integral`".into()]
            }
            ExtremizeError::NameTaken { .. } => vec!["name the multiplier with `as` another name".into()],
            ExtremizeError::BadIntegrand { .. } => {
                vec!["write G as a scalar, e.g. `integral sqrt(1 + y'^2) = 3`".into()]
            }
            ExtremizeError::NoExtremal { tried, degenerate, .. } => {
                let mut hints = vec![format!("tried {tried}")];
                if *degenerate {
                    hints.push(
                        "Newton's method went where ∂²L/∂y'∂y' vanishes or changes sign (the Legendre condition \
                         fails there), as when no extremal exists: for a soap film between two rings (L = \
                         y*sqrt(1 + y'^2)) this means the rings are too far apart for any catenoid, and the film \
                         breaks into two discs"
                            .into(),
                    );
                } else {
                    hints.push(
                        "the ends may be out of reach of any extremal, or the integrand undefined between them; \
                         try ends closer together, or another `mesh`"
                            .into(),
                    );
                }
                hints
            }
            ExtremizeError::ConstraintUnreachable { .. } => {
                vec!["a length shorter than the straight line between the ends cannot be met, for instance".into()]
            }
            ExtremizeError::IntegrandNotFinite { .. } => {
                vec!["the integrand must be defined between the ends (check square roots and divisions)".into()]
            }
            ExtremizeError::Tolerance { .. } => vec!["ask for less with `tol`, or start from a finer `mesh`".into()],
        }
    }
}

impl From<ExtremizeError> for Error {
    fn from(e: ExtremizeError) -> Error {
        Error::Engine(EngineError::Extremize(e))
    }
}

/// Which ends are singular, and so how the variable is stretched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stretch {
    /// Solved in x itself.
    None,
    /// x = a + (b − a) s³.
    Start,
    /// x = b − (b − a)(1 − s)³.
    End,
    /// x = a + (b − a)(10 s³ − 15 s⁴ + 6 s⁵).
    Both,
}

impl Stretch {
    /// x(s) and x'(s) for the span [a, b].
    fn map(self, s: f64, [a, b]: [f64; 2]) -> (f64, f64) {
        let w = b - a;
        match self {
            Stretch::None => (s, 1.0),
            Stretch::Start => (a + w * s * s * s, 3.0 * w * s * s),
            Stretch::End => {
                let r = 1.0 - s;
                (b - w * r * r * r, 3.0 * w * r * r)
            }
            Stretch::Both => {
                let p = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
                (a + w * p, 30.0 * w * s * s * (1.0 - s) * (1.0 - s))
            }
        }
    }

    /// x(s) and x'(s) as expressions of the symbol `s`.
    fn expressions(self, arena: &mut ExprArena, s: SymbolId, [a, b]: [f64; 2]) -> (ExprId, ExprId) {
        let num = |arena: &mut ExprArena, x: f64| arena.num(Number::Float(x));
        let w = b - a;
        let s = arena.sym(s);
        let one = arena.one();
        match self {
            Stretch::None => (s, one),
            Stretch::Start => {
                let (a, w, w3) = (num(arena, a), num(arena, w), num(arena, 3.0 * w));
                let s3 = arena.powi(s, 3);
                let s2 = arena.powi(s, 2);
                let ws3 = arena.mul2(w, s3);
                (arena.add2(a, ws3), arena.mul2(w3, s2))
            }
            Stretch::End => {
                let (b, w, w3) = (num(arena, b), num(arena, w), num(arena, 3.0 * w));
                let r = arena.sub(one, s);
                let r3 = arena.powi(r, 3);
                let r2 = arena.powi(r, 2);
                let wr3 = arena.mul2(w, r3);
                (arena.sub(b, wr3), arena.mul2(w3, r2))
            }
            Stretch::Both => {
                let (a, w, w30) = (num(arena, a), num(arena, w), num(arena, 30.0 * w));
                let (ten, fifteen, six) = (arena.int(10), arena.int(15), arena.int(6));
                let s3 = arena.powi(s, 3);
                let s4 = arena.powi(s, 4);
                let s5 = arena.powi(s, 5);
                let t3 = arena.mul2(ten, s3);
                let t4 = arena.mul2(fifteen, s4);
                let t4 = arena.neg(t4);
                let t5 = arena.mul2(six, s5);
                let p = arena.add(&[t3, t4, t5]);
                let wp = arena.mul2(w, p);
                let r = arena.sub(one, s);
                let r2 = arena.powi(r, 2);
                let s2 = arena.powi(s, 2);
                (arena.add2(a, wp), arena.mul(&[w30, s2, r2]))
            }
        }
    }
}

/// The problem as built from the model: the augmented (and maybe
/// stretched) system, compiled, and what maps its solution back.
struct Problem {
    /// The kernels of the boundary-value problem (in s when stretched).
    compiled: CompiledExtremal,
    /// The augmented, unstretched system (its facts say which first integrals hold).
    augmented: System,
    /// How x depends on the variable solved in.
    stretch: Stretch,
    /// x at the ends.
    span: [f64; 2],
    /// What the coordinates of the problem solved are offset by (their
    /// values at a singular end; zero when not stretched): y = shift + u.
    shift: Vec<f64>,
    /// Coordinates, constraints.
    n: usize,
    m: usize,
}

impl Problem {
    /// The span of the variable solved in.
    fn solved_span(&self) -> [f64; 2] {
        if self.stretch == Stretch::None { self.span } else { [0.0, 1.0] }
    }

    /// x and dx/ds at a point of the variable solved in.
    fn x_of(&self, s: f64) -> (f64, f64) {
        if self.stretch == Stretch::None { (s, 1.0) } else { self.stretch.map(s, self.span) }
    }
}

impl Engine {
    /// The extremal of ∫L dx between the ends of `settings` (see the module
    /// documentation of `engine::extremize` for what is solved and how),
    /// kept as the last trajectory.
    ///
    /// # Errors
    ///
    /// [`ExtremizeError`] (as [`EngineError::Extremize`]) for ends or
    /// constraints that cannot be solved, and when no start leads to an
    /// extremal; as [`Engine::compiled`] (JIT) and [`Error::Derive`] for the
    /// augmented model.
    pub fn extremize(&mut self, settings: &ExtremizeSettings) -> Result<ExtremalReport, Error> {
        let start_time = Instant::now();
        let system = self.loaded()?.system.clone();
        let model = &system.model;
        let independent = model.independent().to_string();
        let (a, b) = (settings.from.at, settings.to.at);
        if !(a < b) {
            return Err(ExtremizeError::NotIncreasing { independent, from: a, to: b }.into());
        }
        if let Some(c) = model.constraints.first() {
            return Err(ExtremizeError::ModelConstraints { constraint: c.name.clone() }.into());
        }
        let n = model.coords.len();
        for (c, coord) in model.coords.iter().enumerate() {
            if settings.from.values[c].is_none() && settings.to.values[c].is_none() {
                return Err(ExtremizeError::FreeAtBothEnds { coord: coord.name.clone() }.into());
            }
        }
        let tol = settings.tol.unwrap_or(DEFAULT_EXTREMIZE_TOL);
        let mesh = settings.mesh.unwrap_or(DEFAULT_MESH).max(2);
        let params = self.parameter_values();
        let problem = self.extremal_problem(&system, settings, &params)?;
        let derived = start_time.elapsed().as_secs_f64();
        let m = problem.m;
        let start = end_conditions(&settings.from.values, &problem.shift);
        let end = end_conditions(&settings.to.values, &problem.shift);
        let targets: Vec<f64> = settings.constraints.iter().map(|c| c.value).collect();
        let mut bvp_system =
            problem.compiled.problem(problem.solved_span(), start.clone(), end.clone(), targets.clone());
        // At a stretched end the equations have a regular singular point,
        // where uniform meshes converge at order three; meshes graded
        // toward it are back near the full order.
        let order = bvp::ORDER;
        let grading = match problem.stretch {
            Stretch::None => Grading::None,
            Stretch::Start => Grading::Start,
            Stretch::End => Grading::End,
            Stretch::Both => Grading::Both,
        };
        let options = BvpOptions { tol, order, grading, ..BvpOptions::default() };

        // Every start, on the first mesh.
        let (starts, unreachable) = self.starts(&problem, settings, mesh, grading);
        if starts.is_empty()
            && let Some(e) = unreachable
        {
            return Err(e.into());
        }
        let mut found: Vec<Collocation> = Vec::new();
        let mut failures: Vec<BvpFailure> = Vec::new();
        let mut iterations = 0;
        let mut rhs_evals = 0;
        // A start that leads somewhere converges in a few iterations; it
        // need only be told apart from the others (to 10⁻⁴) and give the
        // solve to the tolerance its start, so Newton stops at a step of
        // 10⁻⁶ (the tolerance 10⁻³ asks for that).
        let first = BvpOptions { max_iterations: 30, tol: options.tol.max(1e-3), ..options };
        let mut legendre_lost = false;
        // The starts are independent: solved on the first mesh on every
        // core, then taken in their order (the same result on one core).
        let first_tries: Vec<(Result<bvp::BvpSolution, BvpFailure>, bool)> = starts
            .par_iter()
            .map(|guess| {
                let mut system =
                    problem.compiled.problem(problem.solved_span(), start.clone(), end.clone(), targets.clone());
                let solved = bvp::solve_on_mesh(&mut system, guess.clone(), &first);
                (solved, system.legendre_lost())
            })
            .collect();
        for (guess, (mut solved, lost)) in starts.iter().zip(first_tries) {
            legendre_lost |= lost;
            if solved.is_err() && m > 0 {
                // Continuation in the constraints' values, from those of the start.
                let (start, end) = (start.clone(), end.clone());
                let mut conditions = |targets: Vec<f64>| {
                    problem.compiled.problem(problem.solved_span(), start.clone(), end.clone(), targets)
                };
                if let Ok((sol, lost)) = continued(&problem, guess, &targets, &first, &mut conditions) {
                    solved = Ok(sol);
                    legendre_lost |= lost;
                }
            }
            match solved {
                Ok(sol) => {
                    iterations += sol.iterations;
                    rhs_evals += sol.rhs_evals;
                    if !found.iter().any(|f| same_path(f, &sol.collocation, n)) {
                        found.push(sol.collocation);
                    }
                }
                Err(e) => failures.push(e),
            }
        }
        if found.is_empty() {
            if let Some(e) = unreachable {
                return Err(e.into());
            }
            let degenerate = bvp_system.legendre_lost() || legendre_lost;
            return Err(self.no_extremal(&problem, &starts, &failures, settings, degenerate).into());
        }
        // Each distinct extremal to the tolerance, least value first.
        let mut solved = Vec::new();
        let mut last_failure = None;
        for guess in found {
            match bvp::solve(&mut bvp_system, guess, &options) {
                Ok(sol) => {
                    iterations += sol.iterations;
                    rhs_evals += sol.rhs_evals;
                    if !solved.iter().any(|s: &bvp::BvpSolution| same_path(&s.collocation, &sol.collocation, n)) {
                        solved.push(sol);
                    }
                }
                Err(e) => last_failure = Some(e),
            }
        }
        if solved.is_empty() {
            let reason = last_failure.map_or_else(|| "no extremal".to_string(), |e| e.to_string());
            return Err(ExtremizeError::Tolerance { reason }.into());
        }
        let value_of = |s: &bvp::BvpSolution| {
            let c = &s.collocation;
            c.node(c.intervals())[c.dim - 1]
        };
        solved.sort_by(|p, q| value_of(p).total_cmp(&value_of(q)));
        let names: Vec<String> = settings.constraints.iter().map(|c| c.name.clone()).collect();
        let multipliers_of = |s: &bvp::BvpSolution| -> Vec<(String, f64)> {
            let z = s.collocation.node(0);
            names.iter().enumerate().map(|(k, name)| (name.clone(), z[2 * n + m + k])).collect()
        };
        let best = &solved[0];
        let (x, states, mesh) = path_samples(&problem, &best.collocation, &mut bvp_system);
        let integrals = first_integrals(&problem, &best.collocation, &multipliers_of(best));
        let report = ExtremalReport {
            independent: independent.clone(),
            coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
            value: value_of(best),
            multipliers: multipliers_of(best),
            integrals,
            nodes: best.collocation.x.len(),
            residual: best.residual,
            mesh,
            error: best.error,
            tol,
            limited: best.limited,
            x: x.clone(),
            path: (0..n).map(|c| states.iter().map(|s| s[c]).collect()).collect(),
            stretched: problem.stretch != Stretch::None,
            others: solved[1..]
                .iter()
                .map(|s| OtherExtremal {
                    value: value_of(s),
                    multipliers: multipliers_of(s),
                    nodes: s.collocation.x.len(),
                })
                .collect(),
            starts: starts.len(),
            iterations,
            rhs_evals,
            seconds: start_time.elapsed().as_secs_f64(),
            derive_seconds: derived,
            units: model.dimensions.as_ref().map(|d| {
                let mut units = d.units_of(model.coords.iter().map(|c| c.name.clone()));
                if let Some(rate) = d.rate {
                    units.push_si(independent.clone(), rate.unit_text(false));
                }
                if let Some(unit) = d.functional_unit() {
                    units.push_si("value", unit);
                }
                units
            }),
        };
        // The extremal is the last trajectory: (x, y, y') at every sample.
        let mut trajectory = Trajectory::new(2 * n);
        for (xi, state) in x.iter().zip(&states) {
            trajectory.t.push(*xi);
            trajectory.y.extend_from_slice(state);
        }
        self.last_run = Some(Simulation {
            outcome: Outcome {
                trajectory,
                stop: StopReason::Reached,
                steps: iterations,
                rejected: 0,
                rhs_evals,
                crossings: Vec::new(),
            },
            energy: None,
            method: Method::Dop853,
            variables: StateVariables::Velocities,
            multipliers: None,
        });
        self.last_settings = None;
        Ok(report)
    }

    /// The augmented model derived and compiled, stretched at singular ends.
    fn extremal_problem(
        &self,
        system: &System,
        settings: &ExtremizeSettings,
        params: &[f64],
    ) -> Result<Problem, Error> {
        let mut model = system.model.clone();
        let n = model.coords.len();
        let independent = model.independent().to_string();
        let mut multipliers = Vec::new();
        let mut integrands = Vec::new();
        for c in &settings.constraints {
            if model.binding(&c.name).is_some() || model.arena.find_symbol(&c.name).is_some() {
                return Err(ExtremizeError::NameTaken { name: c.name.clone() }.into());
            }
            let value = model.lower_expression(&c.integrand).map_err(|e| self.invalid(e.to_diagnostic().into()))?;
            let crate::model::Value::Scalar(g) = value else {
                return Err(ExtremizeError::BadIntegrand { name: c.name.clone() }.into());
            };
            if model.has_acceleration(g) {
                return Err(ExtremizeError::BadIntegrand { name: c.name.clone() }.into());
            }
            let symbol = model.arena.symbol(&c.name);
            let zero = model.arena.zero();
            model.params.push(crate::model::Param {
                name: c.name.clone(),
                symbol,
                definition: zero,
                span: model.lagrangian_span,
                input: false,
            });
            multipliers.push(symbol);
            integrands.push(g);
        }
        let value = model.lagrangian;
        let mut terms = vec![value];
        for (&l, &g) in multipliers.iter().zip(&integrands) {
            let ls = model.arena.sym(l);
            terms.push(model.arena.mul2(ls, g));
        }
        model.lagrangian = model.arena.add(&terms);
        model.kinetic = None;
        model.potential = None;
        let span = [settings.from.at, settings.to.at];
        let singular = |end: &PathEndSetting| {
            let Some(values) = end.values.iter().copied().collect::<Option<Vec<f64>>>() else { return false };
            !finite_somewhere(&model, value, end.at, &values, params)
        };
        let stretch = match (singular(&settings.from), singular(&settings.to)) {
            (false, false) => Stretch::None,
            (true, false) => Stretch::Start,
            (false, true) => Stretch::End,
            (true, true) => Stretch::Both,
        };
        // The offsets of the stretched problem's coordinates: the values at the singular end.
        let singular_end = if stretch == Stretch::End { &settings.to } else { &settings.from };
        let shift: Vec<f64> = match stretch {
            Stretch::None => vec![0.0; n],
            _ => singular_end.values.iter().map(|v| v.unwrap_or(0.0)).collect(),
        };
        // The augmented system in x gives the facts (which first integrals
        // hold); only the system solved in is compiled.
        let augmented = System::derive(model.clone()).map_err(Error::from)?;
        let compiled =
            if stretch == Stretch::None {
                CompiledExtremal::compile(&augmented, &multipliers, &integrands, value, params.to_vec())?
            } else {
                // L(x(s), y, y_s/x_s) x_s: the same functional in s, in the
                // offsets u = y − y_end from the singular end, with the
                // parameters' values folded in, so that h − y there is −u
                // exactly, not the difference of two nearly equal numbers.
                let mut stretched = model;
                let arena = &mut stretched.arena;
                let (x_of_s, rate) = stretch.expressions(arena, stretched.time, span);
                let mut map = std::collections::HashMap::new();
                map.insert(stretched.time, x_of_s);
                for (c, &offset) in stretched.coords.iter().zip(&shift) {
                    let v = arena.sym(c.velocity);
                    map.insert(c.velocity, arena.div(v, rate));
                    let (u, offset) = (arena.sym(c.q), arena.num(Number::Float(offset)));
                    map.insert(c.q, arena.add2(offset, u));
                }
                for (p, &value) in stretched.params.iter().zip(params) {
                    if !multipliers.contains(&p.symbol) {
                        map.insert(p.symbol, arena.num(Number::Float(value)));
                    }
                }
                let mut pieces = vec![value];
                pieces.extend(&integrands);
                let replaced = arena.substitute_many(&pieces, &map);
                let scaled: Vec<ExprId> = replaced.iter().map(|&e| arena.mul2(e, rate)).collect();
                let mut terms = vec![scaled[0]];
                for (&l, &g) in multipliers.iter().zip(&scaled[1..]) {
                    let ls = arena.sym(l);
                    terms.push(arena.mul2(ls, g));
                }
                stretched.lagrangian = arena.add(&terms);
                let system = System::derive(stretched).map_err(Error::from)?;
                let ends = match stretch {
                    Stretch::Start => vec![0.0],
                    Stretch::End => vec![1.0],
                    _ => vec![0.0, 1.0],
                };
                CompiledExtremal::compile(&system, &multipliers, &scaled[1..], scaled[0], params.to_vec())?
                    .precise_near(&system, &multipliers, ends, PRECISE_WIDTH)
            };
        let _ = independent;
        Ok(Problem { compiled, augmented, stretch, span, shift, n, m: multipliers.len() })
    }

    /// The starts: the straight line and the bent lines (see the module
    /// documentation), as collocation guesses on the first mesh in the
    /// variable solved in; and, when one constraint cannot be met by any
    /// bent line, why. In a stretched variable s the base path is not
    /// straight but leaves each singular end as s² (as the cycloid leaves
    /// its cusp, y − y_a ∝ x^(2/3)).
    fn starts(
        &self,
        problem: &Problem,
        settings: &ExtremizeSettings,
        mesh: usize,
        grading: Grading,
    ) -> (Vec<Collocation>, Option<ExtremizeError>) {
        let n = problem.n;
        let [a, b] = problem.span;
        let [s0, s1] = problem.solved_span();
        let ends: Vec<(f64, f64)> = (0..n)
            .map(|c| match (settings.from.values[c], settings.to.values[c]) {
                (Some(p), Some(q)) => (p, q),
                (Some(p), None) => (p, p),
                (None, Some(q)) => (q, q),
                (None, None) => (0.0, 0.0),
            })
            .collect();
        let shifted: Vec<(f64, f64)> = ends.iter().zip(&problem.shift).map(|(&(p, q), s)| (p - s, q - s)).collect();
        let scale = ends.iter().fold(b - a, |m, &(p, q)| m.max(p.abs()).max(q.abs()).max((q - p).abs()));
        let free_end = (0..n).any(|c| settings.to.values[c].is_none());
        let free_start = (0..n).any(|c| settings.from.values[c].is_none());
        let stretch = problem.stretch;
        // The base profile from 0 to 1 over the solved span, and the bump
        // (zero at fixed ends, flat at a free one), each with two derivatives in s.
        let profile = move |s: f64| -> [f64; 3] {
            let (u, du) = ((s - s0) / (s1 - s0), 1.0 / (s1 - s0));
            let [p, dp, ddp] = match stretch {
                Stretch::None => [u, 1.0, 0.0],
                Stretch::Start => [u * u, 2.0 * u, 2.0],
                Stretch::End => [1.0 - (1.0 - u) * (1.0 - u), 2.0 * (1.0 - u), -2.0],
                Stretch::Both => [u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u), 6.0 - 12.0 * u],
            };
            [p, dp * du, ddp * du * du]
        };
        let bump = move |s: f64| -> [f64; 3] {
            let (u, du) = ((s - s0) / (s1 - s0), 1.0 / (s1 - s0));
            let (k, phase) = match (free_start, free_end) {
                (false, true) => (0.5, 0.0),
                (true, false) => (0.5, 0.5),
                _ => (1.0, 0.0),
            };
            let w = std::f64::consts::PI * k;
            let arg = w * u + std::f64::consts::PI * phase;
            let (sn, cs) = (Func::Sin.apply(&[arg]), Func::Cos.apply(&[arg]));
            [sn, cs * w * du, -sn * w * w * du * du]
        };
        let path = |alpha: f64| {
            let ends = shifted.clone();
            move |s: f64| -> [Vec<f64>; 3] {
                let (p, beta) = (profile(s), bump(s));
                let mut out = [Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n)];
                for &(ya, yb) in &ends {
                    for (k, column) in out.iter_mut().enumerate() {
                        let base = if k == 0 { ya } else { 0.0 };
                        column.push(base + (yb - ya) * p[k] + alpha * beta[k]);
                    }
                }
                out
            }
        };
        let mut amplitudes: Vec<f64> =
            [0.0, -0.25, 0.25, -0.5, 0.5, -0.75, 0.75].into_iter().map(|f| f * scale).collect();
        let mut unreachable = None;
        if let [constraint] = &settings.constraints[..] {
            // The amplitudes whose bent path meets the constraint.
            let integral = |alpha: f64| -> f64 {
                let f = path(alpha);
                quadrature(s0, s1, 8, &mut |s| {
                    let [y, v, _] = f(s);
                    problem.compiled.integrands(s, &y, &v, &[0.0]).1.first().copied().unwrap_or(f64::NAN)
                })
            };
            let grid: Vec<f64> = (-20..=20).map(|i| 2.0 * scale * f64::from(i) / 20.0).collect();
            let values: Vec<f64> = grid.iter().map(|&alpha| integral(alpha) - constraint.value).collect();
            let mut roots = Vec::new();
            for i in 0..grid.len() - 1 {
                let (f0, f1) = (values[i], values[i + 1]);
                if f0 == 0.0 {
                    roots.push(grid[i]);
                } else if f0.is_finite() && f1.is_finite() && f0.signum() != f1.signum() {
                    let mut g = |alpha: f64| integral(alpha) - constraint.value;
                    roots.push(crate::numeric::roots::brent(&mut g, [grid[i], grid[i + 1]], [f0, f1], 1e-8 * scale));
                }
            }
            if roots.is_empty() {
                let finite = values.iter().filter(|v| v.is_finite()).map(|v| v + constraint.value);
                let (low, high) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
                unreachable = Some(ExtremizeError::ConstraintUnreachable {
                    name: constraint.name.clone(),
                    value: constraint.value,
                    low,
                    high,
                });
            } else {
                // The bent paths that meet it, the least bent on each side.
                let negative = roots.iter().rev().find(|r| **r < 0.0).copied();
                let positive = roots.iter().find(|r| **r >= 0.0).copied();
                amplitudes = negative.into_iter().chain(positive).collect();
            }
        }
        let nodes = grading.mesh(s0, s1, mesh);
        let m = problem.m;
        let d = problem.compiled.dim();
        let mut out = Vec::new();
        for alpha in amplitudes {
            let f = path(alpha);
            let lambda = fitted_multipliers(problem, &f);
            let guess = Collocation::from_function(d, nodes.clone(), &mut |s, z, dz| {
                let [y, v, acc] = f(s);
                z.fill(0.0);
                dz.fill(0.0);
                z[..n].copy_from_slice(&y);
                z[n..2 * n].copy_from_slice(&v);
                dz[..n].copy_from_slice(&v);
                dz[n..2 * n].copy_from_slice(&acc);
                z[2 * n + m..2 * n + 2 * m].copy_from_slice(&lambda);
            });
            out.push(guess);
        }
        (out, unreachable)
    }

    /// Why no start led to an extremal.
    fn no_extremal(
        &self,
        problem: &Problem,
        starts: &[Collocation],
        failures: &[BvpFailure],
        settings: &ExtremizeSettings,
        degenerate: bool,
    ) -> ExtremizeError {
        let independent = problem.augmented.model.independent().to_string();
        // An integrand not finite on the straight line itself.
        if let Some(line) = starts.first() {
            for (s, _, z) in line.quadrature() {
                let (x, _) = problem.x_of(s);
                let n = problem.n;
                // L in the variable solved in: L(x, y, y') dx/ds, finite where L is.
                let (l, _) = problem.compiled.integrands(s, &z[..n], &z[n..2 * n], &vec![0.0; problem.m]);
                if !l.is_finite() {
                    return ExtremizeError::IntegrandNotFinite { independent, at: x };
                }
            }
        }
        let bent = if settings.constraints.len() == 1 {
            format!("{} line{} bent to meet the constraint", starts.len(), if starts.len() == 1 { "" } else { "s" })
        } else {
            format!(
                "the straight line and {} bent lines (sine bumps of ±1/4, ±1/2, ±3/4 of the scale)",
                starts.len().saturating_sub(1)
            )
        };
        let reason = failures.last().map_or_else(|| "no start".to_string(), |f| f.to_string());
        ExtremizeError::NoExtremal {
            tried: format!("{bent}, each with damped Newton iterations on the collocation equations"),
            reason,
            degenerate,
        }
    }
}

/// The extremal at enough samples for plots, in x: the nodes and points
/// between them, each (y, y'). Between two nodes where the accelerations
/// are defined, y and y' come from the quintic through y, y' and y'' at
/// both (as accurate as the nodes; in the variable solved in, s at a
/// stretched end); elsewhere from the collocation polynomial.
fn path_samples(
    problem: &Problem,
    sol: &Collocation,
    system: &mut dyn bvp::BvpSystem,
) -> (Vec<f64>, Vec<Vec<f64>>, Vec<usize>) {
    let n = problem.n;
    let intervals = sol.intervals();
    let per = MIN_SAMPLES.div_ceil(intervals).max(1);
    let accelerations = node_accelerations(sol, n, system);
    let mut x = Vec::with_capacity(intervals * per + 1);
    let mut states = Vec::with_capacity(intervals * per + 1);
    let mut value = vec![0.0; sol.dim];
    let mut slope = vec![0.0; sol.dim];
    let mut push = |s: f64, z: &[f64], near: f64| {
        let (xi, rate) = problem.x_of(s);
        let mut state: Vec<f64> = z[..n].iter().zip(&problem.shift).map(|(u, s)| u + s).collect();
        for c in 0..n {
            // At a stretched end dy/dx is the limit, infinite.
            let v = if rate == 0.0 { f64::INFINITY.copysign(near) } else { z[n + c] / rate };
            state.push(v);
        }
        x.push(xi);
        states.push(state);
    };
    let mesh: Vec<usize> = (0..=intervals).map(|i| i * per).collect();
    for i in 0..intervals {
        for k in 0..per {
            let theta = k as f64 / per as f64;
            match (&accelerations[i], &accelerations[i + 1]) {
                (Some(a), Some(b)) if k > 0 => sol.eval_second_order(i, theta, n, [a, b], &mut value, &mut slope),
                _ => sol.eval_in(i, theta, &mut value, &mut slope),
            }
            let near = slope[0];
            push(sol.x[i] + theta * (sol.x[i + 1] - sol.x[i]), &value, near);
        }
    }
    let last = sol.node(intervals).to_vec();
    push(sol.x[intervals], &last, last[n]);
    (x, states, mesh)
}

/// y'' at every node of `sol`, `None` where the right-hand side is not
/// defined or not finite.
fn node_accelerations(sol: &Collocation, n: usize, system: &mut dyn bvp::BvpSystem) -> Vec<Option<Vec<f64>>> {
    let d = sol.dim;
    let (mut f, mut jacobian) = (vec![0.0; d], vec![0.0; d * d]);
    (0..=sol.intervals())
        .map(|i| {
            let defined = system.rhs(sol.x[i], sol.node(i), &mut f, &mut jacobian).is_ok();
            let acc = &f[n..2 * n];
            (defined && acc.iter().all(|a| a.is_finite())).then(|| acc.to_vec())
        })
        .collect()
}

/// Whether L is finite at (x, y) for some slope: an integrand not finite
/// at an end for every slope is singular there.
fn finite_somewhere(model: &crate::model::Model, l: ExprId, x: f64, y: &[f64], params: &[f64]) -> bool {
    [0.0, 0.7, -1.3, 2.9].iter().any(|&slope| {
        let value = crate::symbolic::eval::eval(&model.arena, l, &mut |s| {
            if s == model.time {
                return x;
            }
            if let Some(c) = model.coords.iter().position(|c| c.q == s) {
                return y[c];
            }
            if model.coords.iter().any(|c| c.velocity == s) {
                return slope;
            }
            match model.params.iter().position(|p| p.symbol == s) {
                Some(i) => params.get(i).copied().unwrap_or(0.0),
                None => f64::NAN,
            }
        });
        value.is_finite()
    })
}

/// The conditions of one end, per coordinate.
fn end_conditions(values: &[Option<f64>], shift: &[f64]) -> Vec<EndCondition> {
    values.iter().zip(shift).map(|(v, s)| v.map_or(EndCondition::Free, |v| EndCondition::Fixed(v - s))).collect()
}

/// Whether two solutions are the same path (their coordinates agree at the
/// nodes of the first to 10⁻⁴ of their size, the second evaluated there).
fn same_path(p: &Collocation, q: &Collocation, n: usize) -> bool {
    let mut value = vec![0.0; q.dim];
    let mut slope = vec![0.0; q.dim];
    (0..p.x.len()).all(|i| {
        q.eval(p.x[i], &mut value, &mut slope);
        (0..n).all(|c| (p.node(i)[c] - value[c]).abs() <= 1e-4 * (1.0 + value[c].abs()))
    })
}

/// Gauss–Legendre quadrature of `f` over [a, b] on `intervals` equal parts.
fn quadrature(a: f64, b: f64, intervals: usize, f: &mut dyn FnMut(f64) -> f64) -> f64 {
    let h = (b - a) / intervals as f64;
    (0..intervals)
        .map(|i| {
            let x0 = a + h * i as f64;
            crate::numeric::quadrature::gauss_legendre_5(x0, x0 + h).iter().map(|&(x, w)| w * f(x)).sum::<f64>()
        })
        .sum()
}

/// The first integrals of the augmented integrand L̂ along the path: the
/// Beltrami integral L̂ − Σ y'·∂L̂/∂y' when L̂ does not depend on x, and
/// ∂L̂/∂y' of each cyclic coordinate; each at the node in the middle of the
/// path, with its largest deviation over the nodes where it is finite. They
/// are evaluated with the kernels of the variable solved in: in a stretched
/// s, L̂ is L̂_s/x_s, y' is y_s/x_s, and ∂L̂_s/∂y_s is ∂L̂/∂y' itself.
fn first_integrals(problem: &Problem, sol: &Collocation, multipliers: &[(String, f64)]) -> Vec<FirstIntegral> {
    let n = problem.n;
    let system = &problem.augmented;
    let lambda: Vec<f64> = multipliers.iter().map(|(_, v)| *v).collect();
    let compiled = &problem.compiled;
    // Per node: L̂, y' and the momenta.
    let nodes: Vec<NodeValues> = (0..=sol.intervals())
        .map(|i| {
            let (s, z) = (sol.x[i], sol.node(i));
            let (_, rate) = problem.x_of(s);
            let (l, g) = compiled.integrands(s, &z[..n], &z[n..2 * n], &lambda);
            let lhat = (l + g.iter().zip(&lambda).map(|(g, l)| g * l).sum::<f64>()) / rate;
            let slope: Vec<f64> = z[n..2 * n].iter().map(|v| v / rate).collect();
            NodeValues { lhat, slope, momenta: compiled.momenta_at(s, &z[..n], &z[n..2 * n], &lambda) }
        })
        .collect();
    let mut quantities: Vec<Quantity> = Vec::new();
    if system.autonomous {
        // Along x, Beltrami's L − Σ y'·∂L/∂y'; in time, the energy function h, its negative.
        let (name, label, sign) = if system.model.is_path() {
            ("beltrami", "Beltrami integral L - Σ q'·∂L/∂q'", 1.0)
        } else {
            ("energy", "energy h = Σ q'·∂L/∂q' - L", -1.0)
        };
        quantities.push((
            name.into(),
            label.into(),
            Box::new(move |v: &NodeValues| {
                sign * (v.lhat - v.slope.iter().zip(&v.momenta).map(|(s, p)| s * p).sum::<f64>())
            }),
        ));
    }
    for (c, coord) in system.model.coords.iter().enumerate() {
        if system.cyclic[c] {
            let label = format!("∂L/∂{}'", coord.name);
            quantities.push((format!("p_{}", coord.name), label, Box::new(move |v: &NodeValues| v.momenta[c])));
        }
    }
    quantities
        .into_iter()
        .map(|(name, label, f)| {
            let values: Vec<f64> = nodes.iter().map(&f).collect();
            let value = values[values.len() / 2];
            let deviation = values.iter().filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max((v - value).abs()));
            FirstIntegral { name, label, value, deviation }
        })
        .collect()
}

/// A first integral: its name, its label and its value at a node.
type Quantity = (String, String, Box<dyn Fn(&NodeValues) -> f64>);

/// L̂, y' and ∂L̂/∂y' at a node of the extremal, in x.
struct NodeValues {
    lhat: f64,
    slope: Vec<f64>,
    momenta: Vec<f64>,
}

/// The multipliers that best satisfy the Euler–Lagrange equations along
/// a path (y, y', y'' in the variable solved in) in the least-squares
/// sense: M(λ) y'' − F(λ) is affine in λ.
fn fitted_multipliers(problem: &Problem, path: &dyn Fn(f64) -> [Vec<f64>; 3]) -> Vec<f64> {
    let (n, m) = (problem.n, problem.m);
    if m == 0 {
        return Vec::new();
    }
    let [s0, s1] = problem.solved_span();
    let residual = |s: f64, lambda: &[f64]| -> Vec<f64> {
        let [y, v, acc] = path(s);
        let (mass, forcing) = problem.compiled.mass_and_forcing(s, &y, &v, lambda);
        (0..n).map(|i| (0..n).map(|j| mass[i * n + j] * acc[j]).sum::<f64>() - forcing[i]).collect()
    };
    // Normal equations Σ (R_k − R_0)(R_l − R_0) λ_l = −Σ (R_k − R_0) R_0.
    let mut normal = vec![0.0; m * m];
    let mut rhs = vec![0.0; m];
    for i in 1..40 {
        let s = s0 + (s1 - s0) * f64::from(i) / 40.0;
        let r0 = residual(s, &vec![0.0; m]);
        let columns: Vec<Vec<f64>> = (0..m)
            .map(|k| {
                let mut unit = vec![0.0; m];
                unit[k] = 1.0;
                residual(s, &unit).iter().zip(&r0).map(|(r, r0)| r - r0).collect()
            })
            .collect();
        if r0.iter().chain(columns.iter().flatten()).any(|v| !v.is_finite()) {
            continue;
        }
        for k in 0..m {
            for l in 0..m {
                normal[k * m + l] += columns[k].iter().zip(&columns[l]).map(|(p, q)| p * q).sum::<f64>();
            }
            rhs[k] -= columns[k].iter().zip(&r0).map(|(p, q)| p * q).sum::<f64>();
        }
    }
    let mut pivots = vec![0; m];
    match crate::numeric::banded::dense_lu_factor(&mut normal, m, &mut pivots) {
        Ok(()) => {
            crate::numeric::banded::dense_lu_solve(&normal, m, &pivots, &mut rhs);
            if rhs.iter().all(|v| v.is_finite()) { rhs } else { vec![0.0; m] }
        }
        Err(_) => vec![0.0; m],
    }
}

/// Solves from `guess` by continuation in the constraints' values: first
/// with the values ∫G_k the guess itself has (so that the constraints hold
/// at the start), then moving them to `targets` in steps, halved when a
/// step fails. Also says whether the Legendre condition failed on the way.
fn continued<'a>(
    problem: &'a Problem,
    guess: &Collocation,
    targets: &[f64],
    options: &BvpOptions,
    conditions: &mut dyn FnMut(Vec<f64>) -> crate::simulation::extremal::ExtremalBvp<'a>,
) -> Result<(bvp::BvpSolution, bool), BvpFailure> {
    let (n, m) = (problem.n, problem.m);
    let mut own = vec![0.0; m];
    for (s, weight, z) in guess.quadrature() {
        let lambda = &z[2 * n + m..2 * n + 2 * m];
        let (_, g) = problem.compiled.integrands(s, &z[..n], &z[n..2 * n], lambda);
        for (k, g) in g.iter().enumerate() {
            own[k] += weight * g;
        }
    }
    if own.iter().any(|v| !v.is_finite()) {
        return Err(BvpFailure::Singular);
    }
    let at = |t: f64| -> Vec<f64> { own.iter().zip(targets).map(|(a, b)| a + t * (b - a)).collect() };
    let mut lost = false;
    let mut solve = |t: f64, from: &Collocation| {
        let mut system = conditions(at(t));
        let solved = bvp::solve_on_mesh(&mut system, from.clone(), options);
        lost |= system.legendre_lost();
        solved
    };
    let mut current = solve(0.0, guess)?;
    let (mut t, mut step): (f64, f64) = (0.0, 0.25);
    while t < 1.0 {
        let next = (t + step).min(1.0);
        match solve(next, &current.collocation) {
            Ok(sol) => {
                current = sol;
                t = next;
                step = (2.0 * step).min(1.0);
            }
            Err(e) => {
                step /= 2.0;
                if step < 1.0 / 64.0 {
                    return Err(e);
                }
            }
        }
    }
    Ok((current, lost))
}
