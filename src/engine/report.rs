//! What the engine's methods return: typed reports of data (expressions
//! as text in mech syntax, numbers, enums), rendered as text, JSON or CSV
//! by `session::output` only.

use crate::analysis::{Domain, PotentialKind, StationaryPoint};
use crate::derive::ConstraintKind;
use crate::numeric::ode::{Method, StopReason};

/// One row of the equations of motion: Σ_b M_ab q_b'' = F_a.
#[derive(Clone, Debug)]
pub struct EomRow {
    /// The coordinate this row belongs to.
    pub coord: String,
    /// Σ_b M_ab q_b'' in mech syntax.
    pub lhs: String,
    /// F_a in mech syntax.
    pub rhs: String,
    /// The same row in LaTeX.
    pub latex: String,
    /// The two sides as SymPy's `sympify` reads them (`q'` is `q_dot`).
    pub sympy: (String, String),
    /// q_a'' solved explicitly (one or two coordinates only).
    pub solved: Option<String>,
    /// Along x, the Euler–Lagrange equation as written in the calculus of
    /// variations, d/dx ∂L/∂q_a' = ∂L/∂q_a (+ Q_a): the two sides' inner
    /// expressions, ∂L/∂q_a' and ∂L/∂q_a, simplified.
    pub euler: Option<(String, String)>,
}

/// One constraint in the `eom` report: a row of G q'' = γ.
#[derive(Clone, Debug)]
pub struct ConstraintReport {
    /// The multiplier's name.
    pub name: String,
    /// Holonomic (on positions) or on velocities.
    pub kind: ConstraintKind,
    /// The constraint as `lhs - rhs` (zero on every allowed motion), in mech syntax.
    pub function: String,
    /// The row G_k· (one entry per coordinate), in mech syntax.
    pub row: Vec<String>,
    /// γ_k, in mech syntax.
    pub gamma: String,
}

/// The `eom` report.
#[derive(Clone, Debug)]
pub struct EomReport {
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Parameter names and current values.
    pub parameters: Vec<(String, f64)>,
    /// Equations, one per coordinate.
    pub rows: Vec<EomRow>,
    /// M_ab as strings.
    pub mass_matrix: Vec<Vec<String>>,
    /// F_a as strings.
    pub forcing: Vec<String>,
    /// Constraint rows; the equations read M q'' = F + Gᵀλ.
    pub constraints: Vec<ConstraintReport>,
    /// Names of cyclic coordinates.
    pub cyclic: Vec<String>,
    /// ∂L/∂t ≡ 0.
    pub autonomous: bool,
    /// The declared domains (`coord r in 0..inf`), by coordinate name, ends
    /// evaluated with the current parameters (infinite where unbounded).
    pub domains: Vec<(String, Domain)>,
    /// The independent variable of a model `along x` (the equations are
    /// then the Euler–Lagrange equations of the functional ∫L dx); `None`
    /// for a motion in time.
    pub along: Option<String>,
}

/// A momentum p_a.
#[derive(Clone, Debug)]
pub struct MomentumRow {
    /// Coordinate.
    pub coord: String,
    /// p_a in mech syntax.
    pub expr: String,
    /// Conserved (the coordinate is cyclic).
    pub conserved: bool,
}

/// The `conserved` report.
#[derive(Clone, Debug)]
pub struct ConservedReport {
    /// The energy function h in mech syntax.
    pub energy: String,
    /// Whether h is conserved.
    pub energy_conserved: bool,
    /// Why not, when it is not.
    pub reason: Option<NotConserved>,
    /// Conserved momenta (cyclic coordinates).
    pub momenta: Vec<MomentumRow>,
    /// Whether h is the Jacobi integral T₂ − T₀ + V rather than the energy
    /// T + V: the model is written in a rotating frame, or with a
    /// prescribed motion (SPEC §10).
    pub jacobi: bool,
    /// The independent variable of a model `along x`; `None` for a motion
    /// in time. Along x, [`ConservedReport::energy`] is the Beltrami
    /// integral L − Σ q'·∂L/∂q' (= −h), the first integral of a functional
    /// whose integrand does not depend on x.
    pub along: Option<String>,
}

/// The `fictitious` report: the generalized fictitious forces of the
/// model's moving frames, per coordinate.
#[derive(Clone, Debug)]
pub struct FictitiousReport {
    /// The model's frames (none: it is written in an inertial frame).
    pub frames: Vec<String>,
    /// Each nonzero generalized force.
    pub rows: Vec<FictitiousRow>,
}

/// One generalized fictitious force Q_a on one coordinate.
#[derive(Clone, Debug)]
pub struct FictitiousRow {
    /// The coordinate q_a.
    pub coord: String,
    /// Centrifugal, Coriolis, Euler or translational.
    pub kind: crate::model::frames::Fictitious,
    /// Q_a in mech syntax.
    pub expr: String,
}

/// Why the energy function is not conserved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NotConserved {
    /// L depends on t explicitly.
    ExplicitTime,
    /// Forces or dissipation do work on the system.
    Work,
}

/// The `lagrangian` report.
#[derive(Clone, Debug)]
pub struct LagrangianReport {
    /// L in mech syntax.
    pub text: String,
    /// L in LaTeX.
    pub latex: String,
}

/// The `print` report: an expression and its value at a state.
#[derive(Clone, Debug)]
pub struct PrintReport {
    /// The expression, simplified, in mech syntax (one per component).
    pub expr: Vec<String>,
    /// Its value at the state (one per component), if finite.
    pub value: Option<Vec<f64>>,
    /// Which state it was evaluated at.
    pub at: PrintedAt,
    /// Its unit in SI base units, in a model with units (`None` otherwise,
    /// or when the expression's dimension is not definite).
    pub unit: Option<String>,
    /// For a matrix, the entries per row (`expr` and `value` hold its
    /// entries row by row); `None` for a scalar or a vector.
    pub columns: Option<usize>,
    /// The independent variable (`t`, or `x` along x), for the words of the place.
    pub independent: String,
}

/// The `integral` report: ∫ EXPR dt along the last trajectory.
#[derive(Clone, Debug)]
pub struct IntegralReport {
    /// The integrand, simplified, in mech syntax.
    pub expr: String,
    /// The value of the integral.
    pub value: f64,
    /// The run's first time.
    pub from: f64,
    /// Its last time.
    pub to: f64,
    /// The independent variable (`t`, or `x` along x).
    pub independent: String,
}

/// The state a printed value belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrintedAt {
    /// The initial state.
    Start,
    /// The end of the last run, at this time.
    End(f64),
    /// This time of the last run.
    Time(f64),
    /// Equilibrium N of the last search.
    Equilibrium(usize),
}

/// Seconds spent in each stage of the last run (SPEC §6 `timing`).
#[derive(Clone, Debug, Default)]
pub struct Timing {
    /// Parsing the source.
    pub parse: f64,
    /// Resolving the model and deriving the equations.
    pub derive: f64,
    /// JIT compilation.
    pub compile: f64,
    /// Integration.
    pub integrate: f64,
}

/// The `simulate` report.
#[derive(Clone, Debug)]
pub struct SimReport {
    /// Requested final time.
    pub t_end: f64,
    /// Time reached (equal to `t_end` unless the run failed).
    pub t: f64,
    /// The integrator.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Final state, by name (`q` and `q'`, or `q` and `p_q` in phase space).
    pub state: Vec<(String, f64)>,
    /// The initial state, in the order of `state`.
    pub initial_state: Vec<f64>,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Stored samples.
    pub samples: usize,
    /// Energy bookkeeping when h is conserved.
    pub energy: Option<crate::simulation::EnergyStats>,
    /// Seconds per stage.
    pub timing: Timing,
    /// Why the run stopped: [`StopReason::Reached`] unless it stopped early.
    pub stop: StopReason,
    /// Integrated in phase space (q, p): the state holds momenta.
    pub canonical: bool,
    /// The multipliers at the final state, by name (constrained systems).
    pub multipliers: Vec<(String, f64)>,
    /// The largest constraint residuals over the samples, (|g|, |ġ or c|).
    pub constraint_residual: Option<(f64, f64)>,
    /// What was changed to make the run possible.
    pub warnings: Vec<Warning>,
    /// The events watched, in the order of the settings.
    pub events: Vec<EventReport>,
    /// Their crossings, in time order (the terminal one last).
    pub crossings: Vec<CrossingReport>,
    /// The state's units (and the energy's), in a model with units.
    pub units: Option<crate::units::NamedUnits>,
    /// The independent variable of a model `along x` (the run is in x, and
    /// `energy` tracks h = −(the Beltrami integral)); `None` for time.
    pub along: Option<String>,
}

impl SimReport {
    /// Whether the run stopped before its final time for another reason
    /// than a terminal event.
    pub fn stopped_early(&self) -> bool {
        !matches!(self.stop, StopReason::Reached | StopReason::Event { .. })
    }
}

/// An event watched during a run.
#[derive(Clone, Debug, PartialEq)]
pub struct EventReport {
    /// Its name (`y = 0`).
    pub label: String,
    /// Which crossings count.
    pub direction: crate::numeric::ode::Direction,
    /// Whether it ends the run.
    pub terminal: bool,
}

/// One crossing of an event.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossingReport {
    /// The index of the event in [`SimReport::events`].
    pub event: usize,
    /// The time.
    pub t: f64,
    /// Whether the expression rose through its level.
    pub rising: bool,
    /// The state there, in the order (and with the names) of [`SimReport::state`].
    pub state: Vec<f64>,
}

/// The `period` report: the period of a coordinate's motion along the last run.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodReport {
    /// The coordinate.
    pub coordinate: String,
    /// What repeats: an oscillation (between maxima) or a rotation (by 2π).
    pub kind: PeriodKind,
    /// The mean period over the whole cycles found.
    pub period: f64,
    /// The number of whole cycles.
    pub cycles: usize,
    /// The time of the first and last crossing used.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// The largest difference between one cycle's period and the mean.
    pub spread: f64,
}

/// The `poincare` report: the points of a Poincaré section, in time order.
#[derive(Clone, Debug)]
pub struct SectionReport {
    /// The surface as written (`x = 0`).
    pub label: String,
    /// Which crossings count.
    pub direction: crate::numeric::ode::Direction,
    /// The names of the state's components (`q`, then `q'`).
    pub state_names: Vec<String>,
    /// The points.
    pub points: Vec<SectionPoint>,
    /// The number of points asked for (`n N`), if any.
    pub asked: Option<usize>,
    /// The run: to T of the settings, or the time cap with a count; it
    /// stops with [`StopReason::Event`] at the last point asked for (an
    /// interruption keeps the points found before it).
    pub run: RunSummary,
    /// The energy, when it is conserved.
    pub energy: Option<SectionEnergy>,
}

/// How the run behind a report went (a section's, the exponents'): the
/// integrator, its cost, and why it ended.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// The final time asked for.
    pub t_end: f64,
    /// The time reached.
    pub t: f64,
    /// Why the run ended.
    pub stop: StopReason,
    /// The integrator.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Seconds per stage.
    pub timing: Timing,
}

impl RunSummary {
    /// Whether the run ended for another reason than its final time or a terminal event.
    pub fn stopped_early(&self) -> bool {
        !matches!(self.stop, StopReason::Reached | StopReason::Event { .. })
    }
}

/// One point of a Poincaré section.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionPoint {
    /// The time of the crossing.
    pub t: f64,
    /// The state (q, q') there, in the order of [`SectionReport::state_names`].
    pub state: Vec<f64>,
    /// The expressions asked for (a plot's axes) there.
    pub values: Vec<f64>,
}

/// The energy on a Poincaré section of a conservative system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionEnergy {
    /// h at the initial state: the energy surface the points lie on.
    pub initial: f64,
    /// The largest |h − h₀| over the points.
    pub max_deviation: f64,
}

/// The `lyapunov` report: the exponents and how their estimate converged.
#[derive(Clone, Debug)]
pub struct LyapunovReport {
    /// λ_1 ≥ … (one, or the whole spectrum of 2n), in 1/time, at the time reached.
    pub exponents: Vec<f64>,
    /// The estimates after each re-orthonormalisation: (t, λ_1..).
    pub history: Vec<(f64, Vec<f64>)>,
    /// The state at the time reached, by name (`q`, then `q'`).
    pub state: Vec<(String, f64)>,
    /// The interval between re-orthonormalisations.
    pub interval: f64,
    /// Whether the energy is conserved (then phase-space volume is kept).
    pub conservative: bool,
    /// The run (right-hand sides of the state with its tangent vectors;
    /// `compile` in its timing is the tangent kernel's).
    pub run: RunSummary,
}

/// What a period measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeriodKind {
    /// The time between successive maxima of the coordinate.
    Oscillation,
    /// The time for an angle to advance by a full turn.
    Rotation,
}

/// Something changed to make a run possible, or that a physicist should
/// know about the run.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// The initial state did not satisfy the constraints and was moved onto
    /// them: each component changed, by name, from and to.
    MovedOntoConstraints(Vec<(String, f64, f64)>),
    /// A coordinate left its declared domain during the run (the first
    /// sample outside it).
    LeftDomain {
        /// The coordinate.
        coordinate: String,
        /// Its domain.
        domain: Domain,
        /// The time of the first sample outside.
        t: f64,
        /// The coordinate's value there.
        value: f64,
    },
}

/// One pair of Hamilton's equations.
#[derive(Clone, Debug)]
pub struct CanonicalRow {
    /// The coordinate q_a.
    pub coord: String,
    /// Its momentum `p_<coord>`.
    pub momentum: String,
    /// q_a' = ∂H/∂p_a in mech syntax (exact form only; the structured form
    /// solves M q' = p − b).
    pub coordinate_rate: Option<String>,
    /// p_a' in mech syntax: over (q, p, t) in the exact form, over (q, q', t)
    /// at q' = M⁻¹(p − b) in the structured form.
    pub momentum_rate: String,
}

/// The `hamiltonian` report.
#[derive(Clone, Debug)]
pub struct HamiltonianReport {
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Momentum names `p_<coord>`.
    pub momenta: Vec<String>,
    /// H(q, p, t) in mech syntax, in the exact form.
    pub hamiltonian: Option<String>,
    /// H in LaTeX, in the exact form.
    pub latex: Option<String>,
    /// M(q, t) of the velocity map p = M q' + b.
    pub mass_matrix: Vec<Vec<String>>,
    /// b(q, t) of the velocity map.
    pub offset: Vec<String>,
    /// V_eff(q, t) = −L at q' = 0.
    pub effective_potential: String,
    /// The blocks of coupled coordinates.
    pub blocks: Vec<Vec<String>>,
    /// The size limit of a block inverted symbolically.
    pub max_exact_block: usize,
    /// Hamilton's equations, one pair per coordinate.
    pub equations: Vec<CanonicalRow>,
    /// H = T(p) + V(q, t).
    pub separable: bool,
    /// Störmer–Verlet applies to `simulate … canonical`.
    pub verlet: bool,
    /// H is conserved.
    pub energy_conserved: bool,
}

/// One equilibrium (or steady motion) in an `equilibria` report.
#[derive(Clone, Debug)]
pub struct EquilibriumRow {
    /// The configuration (searched coordinates), stability, eigenvalues and frequencies.
    pub point: crate::analysis::Equilibrium,
    /// The cyclic velocities of a steady motion, in the order of
    /// [`EquilibriaReport::cyclic`] (empty without cyclic coordinates).
    pub velocities: Vec<f64>,
    /// The multipliers at rest, in the order of [`EquilibriaReport::constraints`]
    /// (empty without constraints): the constraint forces Gᵀλ that hold the
    /// system there, with M q'' = F + Gᵀλ.
    pub multipliers: Vec<f64>,
}

/// A family (continuum) of equilibria in an `equilibria` report.
#[derive(Clone, Debug)]
pub struct FamilyRow {
    /// The family: a representative point, its free coordinates and tangent directions.
    pub branch: crate::analysis::ContinuumBranch,
    /// The cyclic velocities at the representative (empty without cyclic coordinates).
    pub velocities: Vec<f64>,
    /// The multipliers at the representative (empty without constraints).
    pub multipliers: Vec<f64>,
}

/// The `equilibria` report: equilibria, or steady motions when the model
/// has cyclic coordinates (their momenta held fixed).
#[derive(Clone, Debug)]
pub struct EquilibriaReport {
    /// The coordinates searched (the non-cyclic ones), in order.
    pub coordinates: Vec<String>,
    /// The cyclic coordinates reduced away (empty for plain equilibria).
    pub cyclic: Vec<String>,
    /// The momentum held for each cyclic coordinate.
    pub momenta: Vec<f64>,
    /// The names of the constraints' multipliers (empty without constraints).
    pub constraints: Vec<String>,
    /// Isolated equilibria, numbered from 1 in this order (stable first).
    pub points: Vec<EquilibriumRow>,
    /// Families of equilibria, numbered after the points.
    pub families: Vec<FamilyRow>,
    /// Configurations with F = 0 where the mass matrix is singular (coordinate singularities).
    pub singular: Vec<Vec<f64>>,
    /// The coordinates' units, in a model with units.
    pub units: Option<crate::units::NamedUnits>,
}

/// The `modes` report: normal modes about one equilibrium or steady motion.
#[derive(Clone, Debug)]
pub struct ModesReport {
    /// The equilibrium's number in the `equilibria` list (1-based).
    pub number: usize,
    /// Whether the equilibrium is the representative of a family.
    pub on_family: bool,
    /// The coordinates of the (reduced) system, in order.
    pub coordinates: Vec<String>,
    /// The cyclic coordinates reduced away (empty for plain equilibria).
    pub cyclic: Vec<String>,
    /// The momentum held for each cyclic coordinate.
    pub momenta: Vec<f64>,
    /// The cyclic velocities of the steady motion.
    pub velocities: Vec<f64>,
    /// The modes, with the equilibrium configuration.
    pub modes: crate::analysis::NormalModes,
    /// `modes … full`: the cyclic coordinates are kept (listed in
    /// `coordinates`, with their zero modes), not reduced away.
    pub full: bool,
    /// The initial state (`init`, with `set` applied) in the normal
    /// coordinates of these modes (natural ones, or gyroscopic and damped
    /// ones in the state-space eigenvectors).
    pub decomposition: crate::analysis::ModalDecomposition,
    /// The coordinates' units, in a model with units.
    pub units: Option<crate::units::NamedUnits>,
}

/// What a `linearize` report is about.
#[derive(Clone, Debug, PartialEq)]
pub enum LinearizedAbout {
    /// Equilibrium (or steady motion) `number` of the last search.
    Equilibrium {
        /// Its number in the `equilibria` list (1-based).
        number: usize,
        /// Whether it is the representative of a family.
        on_family: bool,
    },
    /// A state named by the user (`linearize at …`).
    State,
}

/// The `linearize` report: the linearized equations
/// M δq'' + (C + G) δq' + K δq = 0 about a state (matrices as rows).
#[derive(Clone, Debug)]
pub struct LinearizeReport {
    /// What the state is.
    pub about: LinearizedAbout,
    /// Every coordinate of the model, in order (the rows and columns of the
    /// matrices, unless `directions` restricts them to allowed directions).
    pub coordinates: Vec<String>,
    /// The cyclic coordinates of a steady motion (empty otherwise).
    pub cyclic: Vec<String>,
    /// The momentum held for each cyclic coordinate of a steady motion.
    pub momenta: Vec<f64>,
    /// The configuration q* of the state.
    pub q: Vec<f64>,
    /// The velocities q'* of the state.
    pub v: Vec<f64>,
    /// For a constrained model, the allowed directions Z (n rows, one column
    /// per direction a, δq = Z a); the matrices are then over a.
    pub directions: Option<Vec<Vec<f64>>>,
    /// M.
    pub mass: Vec<Vec<f64>>,
    /// K = −∂F/∂q.
    pub stiffness: Vec<Vec<f64>>,
    /// C: the symmetric part of −∂F/∂q' (damping).
    pub damping: Vec<Vec<f64>>,
    /// G: the antisymmetric part of −∂F/∂q' (gyroscopic).
    pub gyroscopic: Vec<Vec<f64>>,
    /// A = [[0, I], [−M⁻¹K, −M⁻¹(C + G)]] over (δq, δq').
    pub first_order: Vec<Vec<f64>>,
    /// The eigenvalues of A as (re, im).
    pub eigenvalues: Vec<(f64, f64)>,
    /// The stability class of the state.
    pub stability: crate::analysis::Stability,
    /// Whether C = G = 0 and K is symmetric (ω² from K a = ω² M a).
    pub natural: bool,
    /// ω², ascending (see [`crate::analysis::linear`]).
    pub omega_squared: Vec<f64>,
    /// How far the state is from balance.
    pub residual: crate::analysis::StateResidual,
    /// The scale s of λ = ω²/s: parameter names with their exponents, when one scale carries the parameters.
    pub scale: Option<Vec<(String, i32)>>,
    /// λ = ω²/s, in the order of `omega_squared` (empty without a scale).
    pub lambda: Vec<f64>,
    /// The inputs (declared with `input`), in order; empty without.
    pub inputs: Vec<String>,
    /// F_u = ∂F/∂u: one row per coordinate (or allowed direction), one column per input.
    pub input_forces: Vec<Vec<f64>>,
    /// B = `[[0], [M⁻¹ F_u]]` of d/dt (δq, δq') = A (δq, δq') + B δu.
    pub input_matrix: Vec<Vec<f64>>,
    /// A moving state of a constrained model, linearized in state space: M,
    /// K, C and G are empty, `directions` is T (2n rows over (δq, δq'), δy
    /// = T a, a basis of the state space the constraints allow) and A is
    /// over a.
    pub state_space: bool,
}

/// A potential sampled along one coordinate, with its stationary points
/// (what `plot potential` draws).
#[derive(Clone, Debug, PartialEq)]
pub struct PotentialCurve {
    /// The coordinate along which it is sampled.
    pub coordinate: String,
    /// What is sampled: V, V − T₀, −L at rest, or the effective potential.
    pub kind: PotentialKind,
    /// The held cyclic momenta: coordinate name (without `p_`) and value.
    pub momenta: Vec<(String, f64)>,
    /// The other non-cyclic coordinates, held at their initial values.
    pub held: Vec<(String, f64)>,
    /// The range sampled along the coordinate.
    pub range: (f64, f64),
    /// The curve as polylines of (q, value), broken where the value is not finite.
    pub pieces: Vec<Vec<(f64, f64)>>,
    /// The stationary points, in increasing q.
    pub stationary: Vec<StationaryPoint>,
}

impl PotentialCurve {
    /// Whether this is the effective potential of the Routh-reduced system.
    pub fn effective(&self) -> bool {
        self.kind == PotentialKind::Effective
    }
}

/// The `inertia …` report: a tensor with the parts it was made of.
#[derive(Clone, Debug)]
pub struct InertiaReport {
    /// The total mass.
    pub mass: f64,
    /// The centre of mass.
    pub centre: [f64; 3],
    /// The point the tensor is about.
    pub point: [f64; 3],
    /// The tensor about the centre of mass.
    pub about_centre: [[f64; 3]; 3],
    /// The parallel-axis shift M (|d|² E − d dᵀ), d = centre − point.
    pub shift: [[f64; 3]; 3],
    /// The tensor about the point.
    pub tensor: [[f64; 3]; 3],
    /// Its principal moments and axes.
    pub principal: crate::analysis::principal::PrincipalAxes,
}

/// The `principal I` report: a tensor's principal moments and axes.
#[derive(Clone, Debug)]
pub struct PrincipalReport {
    /// The tensor.
    pub tensor: [[f64; 3]; 3],
    /// Its principal moments (ascending) and axes.
    pub principal: crate::analysis::principal::PrincipalAxes,
}

/// The extremal of a functional found by `extremize` (SPEC §8).
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremalReport {
    /// The independent variable (`x`).
    pub independent: String,
    /// The coordinates, in the order of [`ExtremalReport::path`].
    pub coordinates: Vec<String>,
    /// ∫L dx along the extremal (Gauss quadrature on the collocation polynomials).
    pub value: f64,
    /// The multipliers of the isoperimetric constraints, by name.
    pub multipliers: Vec<(String, f64)>,
    /// The first integrals of L + Σ λ G along the extremal.
    pub integrals: Vec<FirstIntegral>,
    /// Nodes of the final mesh.
    pub nodes: usize,
    /// The largest scaled residual of the collocation equations.
    pub residual: f64,
    /// The indices of the samples ([`ExtremalReport::x`]) at the nodes of the final mesh.
    pub mesh: Vec<usize>,
    /// The estimated error of the nodes (relative to 1 + magnitude).
    pub error: f64,
    /// The tolerance asked for.
    pub tol: f64,
    /// Rounding kept the error above the tolerance (the estimate stopped
    /// falling as the mesh was refined); [`ExtremalReport::error`] is what was reached.
    pub limited: bool,
    /// The independent variable at the samples of the path.
    pub x: Vec<f64>,
    /// Each coordinate at the samples.
    pub path: Vec<Vec<f64>>,
    /// Whether an end was singular, so that the problem was solved in a
    /// stretched variable (`engine::extremize`).
    pub stretched: bool,
    /// The other extremals found between the same ends, by value.
    pub others: Vec<OtherExtremal>,
    /// The starts tried.
    pub starts: usize,
    /// Newton iterations over every start and mesh.
    pub iterations: usize,
    /// Right-hand sides evaluated.
    pub rhs_evals: usize,
    /// Seconds spent in all.
    pub seconds: f64,
    /// Seconds spent deriving and compiling the problem.
    pub derive_seconds: f64,
    /// The units of the coordinates, of the independent variable and of
    /// the value (`"value"`), in a model with units (`along x: m`).
    pub units: Option<crate::units::NamedUnits>,
}

/// A first integral along an extremal.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstIntegral {
    /// Its key (`beltrami`, `p_y`).
    pub name: String,
    /// Its words (`Beltrami integral L - Σ q'·∂L/∂q'`, `∂L/∂y'`).
    pub label: String,
    /// Its value in the middle of the path.
    pub value: f64,
    /// Its largest deviation from that value along the path.
    pub deviation: f64,
}

/// Another extremal between the same ends.
#[derive(Clone, Debug, PartialEq)]
pub struct OtherExtremal {
    /// ∫L dx along it.
    pub value: f64,
    /// Its multipliers.
    pub multipliers: Vec<(String, f64)>,
    /// Nodes of its final mesh.
    pub nodes: usize,
}
