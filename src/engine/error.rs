//! Why an engine method cannot answer: [`EngineError`]. Each variant says in
//! physics words what is wrong and, through [`EngineError::to_diagnostic`],
//! how to fix it. Errors carry no span of the command that asked (the
//! engine has no commands); the few that point into the model (a constraint,
//! the Lagrangian) carry that span. The session puts the rest at the
//! command.

use crate::analysis::PotentialKind;
use crate::analysis::principal::TensorError;
use crate::numeric::ode::{RhsError, SetupError};
use crate::simulation::constrained::ProjectionError;
use crate::simulation::taylor::NoSeries;
use crate::syntax::diagnostic::{Code, Diagnostic};
use crate::syntax::span::Span;

/// What in a model depends on time explicitly.
#[derive(Clone, Debug, PartialEq)]
pub enum TimeDependence {
    /// L depends on t (the span is the statement defining it).
    Lagrangian(Span),
    /// A constraint moves with t (its multiplier's name and span).
    Constraint(String, Span),
    /// A generalized force depends on t (the span is the statement
    /// defining L, the place to show when no force can be named).
    Force(Span),
}

/// Something the engine cannot yet do for a model with constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstrainedFeature {
    /// The Hamiltonian (`hamiltonian`).
    Hamiltonian,
    /// Integration in phase space (`simulate … canonical`).
    Canonical,
    /// The effective potential with held momenta.
    HeldMomenta,
}

/// Where a trajectory was needed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrajectoryUse {
    /// Writing it to a file.
    Export,
    /// Plotting or animating it.
    Plot,
    /// Evaluating an expression on it (`print … at end`).
    Query,
}

/// Why `modes` has no equilibrium to linearize about.
#[derive(Clone, Debug, PartialEq)]
pub enum NoEquilibrium {
    /// No equilibrium (or steady motion) was found at all.
    NoneFound,
    /// Every equilibrium found is unstable, so there is no default.
    AllUnstable,
    /// The only rest points are where the coordinates are singular (the
    /// configurations, as `name = value` lists).
    OnlySingular(Vec<String>),
    /// The number asked for is beyond the list (the number, and how many there are).
    NoSuchNumber(usize, usize),
}

/// Why an engine method cannot answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// No model is loaded.
    #[error("no model is loaded")]
    NoModel,
    /// A name given to `set` is neither a parameter nor a coordinate.
    #[error("`{name}` is neither a parameter nor a coordinate of the model")]
    UnknownName {
        /// The name.
        name: String,
    },
    /// A value is NaN or infinite.
    #[error("the value is not a finite number ({value})")]
    NotFinite {
        /// The value.
        value: f64,
    },
    /// A command argument is a vector where a number is needed.
    #[error("{what} must be a number")]
    NotANumber {
        /// What the argument is.
        what: String,
    },
    /// A command argument is not finite.
    #[error("{what} must be a finite constant")]
    NotFiniteConstant {
        /// What the argument is.
        what: String,
    },
    /// A value that must be a constant depends on the state or on t.
    #[error("{what} must be a constant, not an expression of t or of the motion")]
    NotConstant {
        /// What the value is for (`the final time`, `the level of an event`).
        what: String,
    },
    /// A coordinate named in a request is not one of the model's.
    #[error("`{name}` is not a coordinate of the model")]
    UnknownCoordinate {
        /// The name given.
        name: String,
        /// The model's coordinates.
        coordinates: Vec<String>,
    },
    /// A search range names a cyclic coordinate.
    #[error("`{name}` is cyclic, so it is not searched")]
    CyclicSearched {
        /// The coordinate.
        name: String,
    },
    /// A potential was asked for along a cyclic coordinate.
    #[error("`{name}` is cyclic: the potential does not depend on it")]
    CyclicPotential {
        /// The coordinate.
        name: String,
    },
    /// A held momentum does not belong to a cyclic coordinate.
    #[error("`{name}` is not the momentum of a cyclic coordinate")]
    NotCyclicMomentum {
        /// The momentum's name as written (`p_x`).
        name: String,
        /// The cyclic coordinates of the model.
        cyclic: Vec<String>,
    },
    /// A range is empty or not finite.
    #[error("the range {lo} to {hi} is empty or not finite")]
    EmptyRange {
        /// Its lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
    /// A coordinate's domain is empty with the current parameters, or does
    /// not meet the search range given.
    #[error("the domain of `{name}` ({lo} to {hi}) {}", if *.range_given { "does not meet the search range" } else { "is empty" })]
    EmptyDomain {
        /// The coordinate.
        name: String,
        /// The lower end as evaluated.
        lo: f64,
        /// The upper end as evaluated.
        hi: f64,
        /// A search range was given, and the domain misses it.
        range_given: bool,
        /// The `in LOW..HIGH` in the model.
        span: Span,
    },
    /// The model is undefined at every start of a search.
    #[error(
        "the model is undefined wherever the search could start: the {kernel} is not finite at {at}, and everywhere else tried"
    )]
    UndefinedEverywhere {
        /// Which part of the model (the forcing, the mass matrix).
        kernel: &'static str,
        /// One start, as `name = value` pairs.
        at: String,
    },
    /// The momentum of a cyclic coordinate is undefined in the initial state.
    #[error("the momentum p_{coordinate} is undefined in the initial state")]
    UndefinedMomentum {
        /// The cyclic coordinate.
        coordinate: String,
    },
    /// `equilibria` or `modes` on a model that depends on time.
    #[error("`{command}` needs a model without explicit time dependence, but {}", describe_time(.cause))]
    NotAutonomous {
        /// The command (`equilibria`, `modes`).
        command: &'static str,
        /// What depends on time.
        cause: TimeDependence,
    },
    /// Every coordinate is cyclic, so no coordinate is left to oscillate.
    #[error("every coordinate is cyclic: no coordinate is left to oscillate")]
    EveryCoordinateCyclic,
    /// Every coordinate is cyclic, so there is no potential along any.
    #[error("every coordinate is cyclic: there is no potential to draw")]
    NoPotential,
    /// `modes` has no equilibrium to linearize about.
    #[error("{}", describe_no_equilibrium(.0))]
    NoEquilibrium(NoEquilibrium),
    /// The potential is nowhere finite on the range.
    #[error("{} is undefined for {coordinate} from {} to {}", .kind.symbol(), .range.0, .range.1)]
    PotentialUndefined {
        /// The potential.
        kind: PotentialKind,
        /// The coordinate.
        coordinate: String,
        /// The range sampled.
        range: (f64, f64),
    },
    /// A feature that does not handle constraints yet, on a model with them.
    #[error("constraints are not supported with {} yet", feature_name(*.feature))]
    ConstraintsUnsupported {
        /// What was asked for.
        feature: ConstrainedFeature,
        /// The first constraint's name.
        constraint: String,
        /// Its span.
        span: Span,
    },
    /// Equilibria or modes of a model whose forces at rest depend on a
    /// constraint force (friction written with `sign(v)` vanishes at rest and
    /// is not refused).
    #[error("equilibria and modes cannot use a force that depends on the constraint force `{constraint}` at rest")]
    MultiplierForceAtRest {
        /// The multiplier's name.
        constraint: String,
        /// Its constraint.
        span: Span,
    },
    /// Störmer–Verlet on a constrained model.
    #[error("`verlet` cannot integrate constraints (the constraint forces depend on the velocities)")]
    VerletWithConstraints,
    /// The Taylor method on a model whose motion has no Taylor series here.
    #[error("`taylor` cannot integrate this model: {}", match .0 {
        NoSeries::Constraints => "its constraints make the motion a differential-algebraic system",
        NoSeries::Coupled => "its forces depend on the constraint forces",
        NoSeries::Switching => "its forces switch sign across surfaces (`sign`), where the motion is not smooth",
        NoSeries::Unresolved => "an expression has a symbol with no value",
        NoSeries::Canonical => "it integrates Lagrange's equations only (drop `canonical`: the motion is the same)",
    })]
    TaylorNotApplicable(NoSeries),
    /// Störmer–Verlet on a model that is not separable.
    #[error("`verlet` needs a separable system (constant mass matrix, forces independent of velocities)")]
    VerletNotSeparable,
    /// Störmer–Verlet on a Hamiltonian that is not separable.
    #[error("`verlet` needs a separable Hamiltonian H = T(p) + V(q), but {}", if *.separable {
        "a force or the dissipation depends on the velocities"
    } else {
        "the kinetic part of H depends on the coordinates (M or b is not constant)"
    })]
    VerletHamiltonianNotSeparable {
        /// H is separable (so a velocity-dependent force is at fault).
        separable: bool,
    },
    /// The integrator refused to start.
    #[error("cannot start the simulation: {0}")]
    CannotStart(SetupError),
    /// The initial state cannot be put on the constraints.
    #[error("{}", describe_projection(.error))]
    InconsistentInitialState {
        /// Why not.
        error: ProjectionError,
        /// The constraint at fault.
        span: Span,
    },
    /// `simulate … with NAME = …` names something not declared with `input`.
    #[error("`{name}` is not an input")]
    NotAnInput {
        /// The name given.
        name: String,
        /// The model's inputs.
        inputs: Vec<String>,
    },
    /// An input given to `simulate` depends on the state, not only on time.
    #[error("the input `{name}` must be a function of time and the parameters only")]
    InputNotOfTime {
        /// The input.
        name: String,
    },
    /// Inputs given to a canonical run.
    #[error("`canonical` runs cannot take inputs yet")]
    CanonicalInputs,
    /// A canonical run's initial momentum is not finite.
    #[error("the initial momentum `{name}` is not finite (the velocity map is singular at the initial state)")]
    SingularInitialMomentum {
        /// The momentum's name.
        name: String,
    },
    /// Hamilton's equations are singular at the initial state.
    #[error("{0}")]
    SingularPhaseSpace(RhsError),
    /// There is no trajectory yet.
    #[error("{}", match .0 {
        TrajectoryUse::Export => "there is no trajectory to export",
        TrajectoryUse::Plot => "there is no trajectory to plot yet",
        TrajectoryUse::Query => "there is no trajectory yet to evaluate on",
    })]
    NoTrajectory(TrajectoryUse),
    /// A time outside the last run.
    #[error("t = {t} is outside the last run, which goes from t = {start} to {end}")]
    TimeOutsideRun {
        /// The time asked for.
        t: f64,
        /// The run's first time.
        start: f64,
        /// Its last time.
        end: f64,
    },
    /// The last run has no samples.
    #[error("the last run has no samples")]
    EmptyTrajectory,
    /// The last trajectory has another number of coordinates than the model now.
    #[error("the last trajectory belongs to a model that has changed since")]
    TrajectoryOutdated,
    /// An expression evaluated along the trajectory is not finite.
    #[error("this expression is undefined on the trajectory at t = {t}")]
    UndefinedOnTrajectory {
        /// Which of the expressions given (0-based).
        index: usize,
        /// The first time at which it is undefined.
        t: f64,
    },
    /// The model has no particles to animate.
    #[error("the model has no particles to animate")]
    NoParticles,
    /// An animation longer than the last run was asked for.
    #[error("the last run covers only {duration} s")]
    AnimationTooLong {
        /// The span of the last run.
        duration: f64,
    },
    /// `period`: the coordinate does not repeat along the last run.
    #[error("`{coordinate}` {} along the last run, so it has no period there", match .turning_points {
        0 => "has no maximum".to_string(),
        1 => "has only one maximum".to_string(),
        n => format!("has {n} maxima"),
    })]
    NotPeriodic {
        /// The coordinate.
        coordinate: String,
        /// How many maxima it has along the run.
        turning_points: usize,
    },
    /// `plot lyapunov` before any `lyapunov`.
    #[error("no Lyapunov exponents computed yet")]
    NoExponents,
    /// `lyapunov` over a final time that is not positive.
    #[error("the time of `lyapunov` must be positive, not {t}")]
    LyapunovTime {
        /// The time given.
        t: f64,
    },
    /// `sweep` names something that is not a parameter.
    #[error("`{name}` is not a parameter of the model, so it cannot be swept")]
    NotAParameter {
        /// The name given.
        name: String,
        /// The model's parameters.
        parameters: Vec<String>,
    },
    /// `sweep` was asked to run a command it cannot run per value.
    #[error("`{command}` cannot be swept")]
    NotSweepable {
        /// The command's keyword.
        command: String,
    },
    /// A sweep's slice does not exist (`--shard i/N` with i outside 1..=N).
    #[error("there is no slice {index} of {count}")]
    NoSuchShard {
        /// The 1-based slice asked for.
        index: usize,
        /// The number of slices.
        count: usize,
    },
    /// `plot poincare` on a surface other than a coordinate at a level.
    #[error("the surface of `plot poincare` must be a coordinate at a level, such as `x = 0`")]
    OverlaySurface,
    /// An axis of `plot poincare` that is not a coordinate or a velocity
    /// (other than the surface's, and not both the same).
    #[error("{} of `plot poincare` must be a coordinate or a velocity other than the surface's and the other axis's", match .index {
        0 => "the ordinate",
        1 => "the abscissa",
        _ => "the axes",
    })]
    OverlayAxis {
        /// 0: the ordinate, 1: the abscissa, 2: both are missing.
        index: usize,
    },
    /// `plot poincare` on a model whose energy is not conserved, or which has constraints.
    #[error("`plot poincare` starts its orbits at one energy, which needs a conserved energy and no constraints")]
    OverlayNotConservative,
    /// No start on the section has the energy asked for.
    #[error("no state on the section near the initial values has energy {energy}")]
    OverlayUnreachable {
        /// The energy.
        energy: f64,
    },
    /// The region of the energy on the section does not end along an axis.
    #[error("the region of energy {energy} on the section does not end along `{axis}`")]
    OverlayUnbounded {
        /// The energy.
        energy: f64,
        /// The axis.
        axis: String,
    },
    /// `principal` or `body … inertia` given something other than a 3×3 matrix.
    #[error("expected a 3×3 tensor, found {found}")]
    NotATensor {
        /// What it is (`a 2-vector`, `a 2×2 matrix`).
        found: String,
    },
    /// A tensor that is not symmetric, or not one a body can have.
    #[error("{0}")]
    BadTensor(crate::analysis::principal::TensorError),
    /// `extremize` has no answer.
    #[error(transparent)]
    Extremize(#[from] super::extremize::ExtremizeError),
    /// A particle's position is undefined at a frame.
    #[error("the position of `{name}` is undefined at t = {t}")]
    PositionUndefined {
        /// The particle.
        name: String,
        /// The frame's time.
        t: f64,
    },
}

impl EngineError {
    /// The stable code of this kind of error.
    pub fn code(&self) -> Code {
        Code(match self {
            EngineError::NoModel => "no-model",
            EngineError::UnknownName { .. } => "unknown-name",
            EngineError::NotFinite { .. } | EngineError::NotFiniteConstant { .. } => "not-finite",
            EngineError::NotANumber { .. } => "not-a-number",
            EngineError::NotATensor { .. } => "not-a-tensor",
            EngineError::BadTensor(reason) => match reason {
                TensorError::NotSymmetric { .. } => "not-symmetric",
                TensorError::NegativeMoment { .. } => "negative-moment",
                TensorError::Triangle { .. } => "triangle-inequality",
                TensorError::Eigen(_) => "not-finite",
            },
            EngineError::NotConstant { .. } => "not-constant",
            EngineError::UnknownCoordinate { .. } => "unknown-coordinate",
            EngineError::CyclicSearched { .. } | EngineError::CyclicPotential { .. } => "cyclic-coordinate",
            EngineError::NotCyclicMomentum { .. } => "not-a-cyclic-momentum",
            EngineError::EmptyRange { .. } => "empty-range",
            EngineError::EmptyDomain { .. } => "empty-domain",
            EngineError::UndefinedEverywhere { .. } => "undefined-everywhere",
            EngineError::UndefinedMomentum { .. } => "undefined-momentum",
            EngineError::NotAutonomous { .. } => "not-autonomous",
            EngineError::EveryCoordinateCyclic | EngineError::NoPotential => "every-coordinate-cyclic",
            EngineError::NoEquilibrium(_) => "no-equilibrium",
            EngineError::PotentialUndefined { .. } => "potential-undefined",
            EngineError::ConstraintsUnsupported { .. } => "constraints-unsupported",
            EngineError::MultiplierForceAtRest { .. } => "multiplier-force-at-rest",
            EngineError::VerletWithConstraints
            | EngineError::VerletNotSeparable
            | EngineError::VerletHamiltonianNotSeparable { .. } => "verlet-not-applicable",
            EngineError::TaylorNotApplicable(_) => "taylor-not-applicable",
            EngineError::CannotStart(_) => "cannot-start",
            EngineError::InconsistentInitialState { .. } => "inconsistent-initial-state",
            EngineError::SingularInitialMomentum { .. } | EngineError::SingularPhaseSpace(_) => "singular-phase-space",
            EngineError::NoTrajectory(_) | EngineError::EmptyTrajectory => "no-trajectory",
            EngineError::NotPeriodic { .. } => "not-periodic",
            EngineError::TrajectoryOutdated => "trajectory-outdated",
            EngineError::TimeOutsideRun { .. } => "time-outside-run",
            EngineError::UndefinedOnTrajectory { .. } => "undefined-on-trajectory",
            EngineError::NoParticles => "no-particles",
            EngineError::NotAnInput { .. } | EngineError::InputNotOfTime { .. } | EngineError::CanonicalInputs => {
                "bad-input"
            }
            EngineError::AnimationTooLong { .. } => "animation-too-long",
            EngineError::PositionUndefined { .. } => "position-undefined",
            EngineError::LyapunovTime { .. } => "bad-option",
            EngineError::NoExponents => "no-exponents",
            EngineError::NotAParameter { .. } => "not-a-parameter",
            EngineError::NotSweepable { .. } => "not-sweepable",
            EngineError::NoSuchShard { .. } => "no-such-shard",
            EngineError::OverlaySurface | EngineError::OverlayAxis { .. } => "bad-overlay",
            EngineError::OverlayNotConservative => "not-conservative",
            EngineError::OverlayUnreachable { .. } | EngineError::OverlayUnbounded { .. } => "energy-unreachable",
            EngineError::Extremize(e) => e.code(),
        })
    }

    /// The span in the model this error points at, if it has one (a
    /// constraint, the Lagrangian).
    pub fn model_span(&self) -> Option<Span> {
        match self {
            EngineError::NotAutonomous { cause: TimeDependence::Lagrangian(span), .. }
            | EngineError::NotAutonomous { cause: TimeDependence::Constraint(_, span), .. }
            | EngineError::NotAutonomous { cause: TimeDependence::Force(span), .. }
            | EngineError::InconsistentInitialState { span, .. }
            | EngineError::MultiplierForceAtRest { span, .. }
            | EngineError::EmptyDomain { span, .. } => Some(*span),
            _ => None,
        }
    }

    /// The diagnostic for this error, at `at` (the command that asked) when
    /// given. An error about a place in the model points there, with the
    /// command's span as the main location when there is one.
    pub fn to_diagnostic(&self, at: Option<Span>) -> Diagnostic {
        let message = self.to_string();
        let mut d = match (at, self) {
            (_, EngineError::InconsistentInitialState { span, .. }) => Diagnostic::error(*span, message),
            (Some(s), _) => Diagnostic::error(s, message),
            (None, _) => match self.model_span() {
                Some(s) => Diagnostic::error(s, message),
                None => Diagnostic::error_unlocated(message),
            },
        };
        if let Some(s) = at {
            match self {
                EngineError::NotAutonomous { cause: TimeDependence::Lagrangian(span), .. } => {
                    d = d.with_label(*span, "the Lagrangian");
                }
                EngineError::NotAutonomous { cause: TimeDependence::Constraint(_, span), .. } => {
                    d = d.with_label(*span, "the constraint");
                }
                EngineError::ConstraintsUnsupported { constraint, span, .. } => {
                    d = d.with_label(*span, format!("the constraint `{constraint}`"));
                }
                EngineError::EmptyDomain { span, .. } => d = d.with_label(*span, "the domain"),
                EngineError::MultiplierForceAtRest { constraint, span } => {
                    d = d.with_label(*span, format!("the constraint `{constraint}`"));
                }
                _ => {}
            }
            let _ = s;
        } else if let EngineError::ConstraintsUnsupported { span, .. } = self {
            d.span = Some(*span);
        }
        for hint in self.hints() {
            d = d.with_hint(hint);
        }
        d.with_code(self.code())
    }

    /// What to do about it.
    pub fn hints(&self) -> Vec<String> {
        let hint: String = match self {
            EngineError::NoModel => "declare coordinates and a Lagrangian first, or `:load FILE`".into(),
            EngineError::NotATensor { .. } => {
                "write it by rows, `[[A, -F, -E], [-F, B, -D], [-E, -D, C]]`, or with `inertia SHAPE …`".into()
            }
            EngineError::BadTensor(TensorError::NotSymmetric { .. }) => {
                "an inertia tensor equals its transpose: entry (i, j) is entry (j, i)".into()
            }
            EngineError::BadTensor(TensorError::NegativeMoment { .. } | TensorError::Triangle { .. }) => {
                "a body's principal moments are not negative and none exceeds the sum of the other two; check the \
                 signs of the products of inertia (off the diagonal they are −∫xy dm)"
                    .into()
            }
            EngineError::UnknownName { .. } => {
                "`set` changes parameters (`set g = 1.62`) and initial values (`set theta' = 0`)".into()
            }
            EngineError::UnknownCoordinate { coordinates, .. } => {
                format!("the coordinates are {}", list(coordinates.iter()))
            }
            EngineError::CyclicSearched { name } => {
                format!("steady motions hold its momentum fixed instead: `equilibria p_{name} = …`")
            }
            EngineError::CyclicPotential { name } => format!(
                "its momentum p_{name} is conserved and held; plot the effective potential along another coordinate"
            ),
            EngineError::NotCyclicMomentum { cyclic, .. } if cyclic.is_empty() => {
                "this model has no cyclic coordinate, so no momentum can be held; leave the `p_… = …` out".into()
            }
            EngineError::NotCyclicMomentum { cyclic, .. } => {
                format!("the conserved momenta are {}", list(cyclic.iter().map(|c| format!("p_{c}"))))
            }
            EngineError::EmptyRange { .. } => "give the lower end first".into(),
            EngineError::EmptyDomain { range_given: false, .. } => {
                "give the lower end first, and check the parameters the ends depend on".into()
            }
            EngineError::EmptyDomain { range_given: true, .. } => {
                "equilibria outside a coordinate's domain are never reported; search inside it".into()
            }
            EngineError::UndefinedEverywhere { .. } => "search where the model is defined: `equilibria x in a..b`, \
                                                        or declare the coordinate's domain, `coord x in a..b`"
                .into(),
            EngineError::UndefinedMomentum { coordinate } => {
                format!("give it a value: `equilibria p_{coordinate} = …`, or change `init`")
            }
            EngineError::NotAutonomous { .. } => "a driven system has no equilibria or steady motions (states that \
                                                  stay put); follow its motion with `simulate T` instead"
                .into(),
            EngineError::EveryCoordinateCyclic => {
                "the steady motion is uniform; `equilibria` shows its velocities".into()
            }
            EngineError::NoEquilibrium(NoEquilibrium::NoneFound) => {
                "`equilibria` searches for them; give a range (`equilibria x in a..b`) to look elsewhere".into()
            }
            EngineError::NoEquilibrium(NoEquilibrium::AllUnstable) => {
                "`modes N` linearizes about equilibrium N of the `equilibria` list".into()
            }
            EngineError::NoEquilibrium(NoEquilibrium::OnlySingular(_)) => {
                "choose coordinates that are regular there: z-x-z Euler angles are singular at theta = 0 and pi \
                 (phi and psi then turn about the same axis), so orient the body by a unit quaternion \
                 (`rotation q`, singular nowhere) or measure the tilt from an axis the body does not \
                 point along at rest; polar angles are singular at r = 0"
                    .into()
            }
            EngineError::NoEquilibrium(NoEquilibrium::NoSuchNumber(..)) => {
                "`equilibria` lists them with their numbers".into()
            }
            EngineError::PotentialUndefined { .. } => "choose another range with `from A to B`".into(),
            EngineError::ConstraintsUnsupported {
                feature: ConstrainedFeature::Hamiltonian | ConstrainedFeature::Canonical,
                ..
            } => "`simulate T` without `canonical` integrates the constrained equations and reports the multipliers"
                .into(),
            EngineError::ConstraintsUnsupported { feature: ConstrainedFeature::HeldMomenta, .. } => {
                "the effective potential ignores constraints; `plot potential` without `p_… = …` draws V".into()
            }
            EngineError::MultiplierForceAtRest { .. } => {
                "at rest the multipliers and the forces that use them are one coupled system, which only \
                 `simulate` solves; a friction force −mu*|N|*sign(v) vanishes at rest and is fine"
                    .into()
            }
            EngineError::VerletWithConstraints => {
                "use `method gauss4` for a symplectic method, or the default `dop853`".into()
            }
            EngineError::TaylorNotApplicable(_) => {
                "use the default `dop853`, with tight `rtol` and `atol` if need be".into()
            }
            EngineError::VerletNotSeparable => {
                "use `method gauss4` for a symplectic method on general conservative systems".into()
            }
            EngineError::VerletHamiltonianNotSeparable { .. } => {
                "use `method gauss4` for a symplectic method on any conservative system".into()
            }
            EngineError::InconsistentInitialState { error: ProjectionError::Unsatisfiable { .. }, .. } => {
                "give `init` values that satisfy the constraint (they are where the search for a consistent state \
                 starts)"
                    .into()
            }
            EngineError::InconsistentInitialState { error: ProjectionError::Singular { .. }, .. } => {
                "start from a regular point: give `init` values where the constraints are independent".into()
            }
            EngineError::NoTrajectory(TrajectoryUse::Export) => "run `simulate T` first".into(),
            EngineError::NoTrajectory(TrajectoryUse::Plot) => "run `simulate T` first (e.g. `simulate 10`)".into(),
            EngineError::NoTrajectory(TrajectoryUse::Query) => {
                "run `simulate T` first, or ask for `at start` or `at equilibrium N`".into()
            }
            EngineError::TimeOutsideRun { .. } => "simulate for longer, or ask for a time within the run".into(),
            EngineError::EmptyTrajectory | EngineError::TrajectoryOutdated => "run `simulate T` again".into(),
            EngineError::UndefinedOnTrajectory { .. } => "it takes no finite value there (a logarithm or square root \
                                                          of a negative number, a division by zero, …)"
                .into(),
            EngineError::NotAnInput { inputs, .. } if inputs.is_empty() => {
                "declare it with `input NAME` (a parameter stays constant: change it with `set`)".into()
            }
            EngineError::NotAnInput { inputs, .. } => format!("the inputs are {}", list(inputs.iter())),
            EngineError::InputNotOfTime { .. } => {
                "write it in t and the parameters (`with u = 0.5*sin(2*t)`); a feedback law belongs in a `force`".into()
            }
            EngineError::CanonicalInputs => "drop `canonical` to integrate the driven equations".into(),
            EngineError::NoParticles => {
                "`animate` draws `particle`s; `plot r.y vs r.x` draws the path of any point".into()
            }
            EngineError::AnimationTooLong { .. } => "simulate for longer, or ask for a shorter `duration`".into(),
            EngineError::LyapunovTime { .. } => "write e.g. `lyapunov 1000`".into(),
            EngineError::NoExponents => "run `lyapunov [T]` first".into(),
            EngineError::NotPeriodic { .. } => {
                "simulate for longer (two maxima, or for an angle two full turns, are needed), or name another \
                 coordinate: `period x`"
                    .into()
            }
            EngineError::NotAParameter { parameters, .. } => format!(
                "the parameters are {}; to sweep an initial value, give it a parameter: \
                 `param A = 0.5` and `init theta = A`",
                list(parameters.iter())
            ),
            EngineError::NotSweepable { .. } => {
                "a sweep runs `equilibria`, `modes`, `simulate T` or `simulate T period` at each value".into()
            }
            EngineError::NoSuchShard { count, .. } => format!("slices are numbered 1 to {count}: `--shard 1/{count}`"),
            EngineError::OverlaySurface | EngineError::OverlayAxis { .. } => {
                "write e.g. `plot poincare x = 0 rising y' vs y`: the starts are on x = 0 with x' solved from the \
                 energy, on a grid over y and y'"
                    .into()
            }
            EngineError::OverlayNotConservative => {
                "`poincare` takes the section of the motion from `init`, whatever the model".into()
            }
            EngineError::OverlayUnreachable { .. } => {
                "give an energy above the least on the section (`energy E`), or `init` values where it is reached"
                    .into()
            }
            EngineError::OverlayUnbounded { .. } => {
                "give an energy below the escape energy, so that the motion stays in a bounded region".into()
            }
            EngineError::Extremize(e) => return e.hints(),
            _ => return Vec::new(),
        };
        vec![hint]
    }
}

/// What depends on time, for the message.
fn describe_time(cause: &TimeDependence) -> String {
    match cause {
        TimeDependence::Lagrangian(_) => "L depends on t".into(),
        TimeDependence::Constraint(name, _) => format!("the constraint `{name}` depends on t"),
        TimeDependence::Force(_) => "a force depends on t".into(),
    }
}

/// Why `modes` has no default equilibrium, for the message.
fn describe_no_equilibrium(why: &NoEquilibrium) -> String {
    match why {
        NoEquilibrium::NoneFound => "the model has no equilibrium to oscillate about".into(),
        NoEquilibrium::AllUnstable => "every equilibrium is unstable, so there is no default one for `modes`".into(),
        NoEquilibrium::OnlySingular(points) => format!(
            "the coordinates are singular at the only rest {} found ({}): the mass matrix is singular there, \
             so small motions about {} cannot be described in these coordinates",
            if points.len() == 1 { "point" } else { "points" },
            points.join("; "),
            if points.len() == 1 { "it" } else { "them" },
        ),
        NoEquilibrium::NoSuchNumber(n, total) => {
            let found = match total {
                0 => "no equilibria were found".to_string(),
                1 => "there is only 1 equilibrium".to_string(),
                k => format!("there are only {k} equilibria"),
            };
            format!("no equilibrium number {n}: {found}")
        }
    }
}

/// The feature, for the message.
fn feature_name(feature: ConstrainedFeature) -> &'static str {
    match feature {
        ConstrainedFeature::Hamiltonian => "the Hamiltonian (`hamiltonian`, `canonical`)",
        ConstrainedFeature::Canonical => "`canonical`",
        ConstrainedFeature::HeldMomenta => "held momenta",
    }
}

/// Why the initial state cannot be put on the constraints, for the message.
fn describe_projection(e: &ProjectionError) -> String {
    match e {
        ProjectionError::Unsatisfiable { name, residual, .. } => {
            format!("the constraint `{name}` cannot hold near the initial state (it is still off by {residual:.3e})")
        }
        ProjectionError::Singular { name, .. } => format!(
            "the constraint `{name}` is singular at the initial state: its gradient vanishes or repeats another constraint's"
        ),
    }
}

/// `a`, `a and b`, `a, b and c`, with backticks.
pub fn list<S: AsRef<str>>(names: impl Iterator<Item = S>) -> String {
    let names: Vec<String> = names.map(|n| format!("`{}`", n.as_ref())).collect();
    match names.len() {
        0 => "none".to_string(),
        1 => names[0].clone(),
        k => format!("{} and {}", names[..k - 1].join(", "), names[k - 1]),
    }
}
