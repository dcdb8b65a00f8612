//! What a command produces: one [`Report`], wrapping the engine's typed
//! report, or saying what a model statement defined or which file a
//! command wrote. Commands never print; `output` renders these.

pub use crate::engine::SweepReport;
pub use crate::engine::report::*;

/// What a command produced.
#[derive(Clone, Debug)]
pub enum Report {
    /// `eom`.
    Eom(EomReport),
    /// `lagrangian`.
    Lagrangian(LagrangianReport),
    /// `momenta`.
    Momenta(Vec<MomentumRow>),
    /// `hamiltonian`.
    Hamiltonian(HamiltonianReport),
    /// `conserved`.
    Conserved(ConservedReport),
    /// `fictitious`.
    Fictitious(crate::engine::report::FictitiousReport),
    /// `print expr`.
    Print(PrintReport),
    /// `integral expr`.
    Integral(IntegralReport),
    /// `inertia …`.
    Inertia(InertiaReport),
    /// `principal I`.
    Principal(PrincipalReport),
    /// `events …`: the events the next `simulate` watches, by name and direction.
    EventsArmed(Vec<(String, crate::numeric::ode::Direction)>),
    /// `period [q]`.
    Period(PeriodReport),
    /// `lyapunov`.
    Lyapunov(LyapunovReport),
    /// `poincare`: the section, the labels of the expressions evaluated at
    /// its points (a figure's ordinate and abscissa), and the file written.
    Section {
        /// The points and how they were found.
        section: SectionReport,
        /// The labels of [`SectionPoint::values`], as written.
        axes: Vec<String>,
        /// The figure or CSV file written, if any.
        wrote: Option<(String, Written)>,
    },
    /// `set`: each name (with `'` for a velocity) and its new value.
    Set(Vec<(String, f64)>),
    /// Model statements were taken in (REPL feedback): what each defined.
    Defined(Vec<Definition>),
    /// `simulate`.
    Simulation(SimReport),
    /// `equilibria`.
    Equilibria(EquilibriaReport),
    /// `modes`.
    Modes(ModesReport),
    /// `linearize`.
    Linearize(LinearizeReport),
    /// `extremize`: the extremal, kept as the last trajectory.
    Extremal(ExtremalReport),
    /// `sweep`: the rows, and the files written (`to`, `plot`).
    Swept {
        /// The rows and, for `equilibria`, the branches and bifurcations.
        sweep: SweepReport,
        /// The files written: path and content.
        files: Vec<(String, Written)>,
    },
    /// A file was written (`export`, `plot`, `animate`).
    Wrote {
        /// Path.
        path: String,
        /// What it holds.
        content: Written,
    },
}

impl Report {
    /// The simulation a report carries when it stopped early: the report is
    /// shown, then the command counts as failed.
    pub fn stopped_run(&self) -> Option<&SimReport> {
        match self {
            Report::Simulation(s) if s.stopped_early() => Some(s),
            _ => None,
        }
    }
}

/// What one model statement defined.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Definition {
    /// A parameter.
    Parameter(String),
    /// A coordinate.
    Coordinate(String),
    /// A `let`.
    Let(String),
    /// A `fn`.
    Function(String),
    /// The kinetic energy `T`.
    Kinetic,
    /// The potential energy `V`.
    Potential,
    /// The Lagrangian `L`.
    Lagrangian,
    /// A particle.
    Particle(String),
    /// A rigid body.
    Body(String),
    /// A constraint, by its multiplier's name when it was given one.
    Constraint(Option<String>),
    /// The initial state (`init`).
    InitialState,
    /// Any other statement (`gravity`, `force`, `use`, …).
    Statement,
}

/// What a written file holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Written {
    /// A trajectory as CSV, with this many samples.
    Trajectory {
        /// Samples (rows).
        samples: usize,
    },
    /// The points of a Poincaré section as CSV.
    SectionPoints {
        /// Points (rows).
        points: usize,
    },
    /// The convergence of Lyapunov exponents.
    Convergence {
        /// Exponents drawn.
        exponents: usize,
        /// Points per curve.
        points: usize,
    },
    /// A figure of a Poincaré section.
    SectionFigure {
        /// Points drawn.
        points: usize,
    },
    /// The sections of a grid of orbits at one energy (`plot poincare`).
    SectionOverlay {
        /// The orbits drawn.
        orbits: usize,
        /// Their points, all together.
        points: usize,
        /// Grid points where the energy cannot be reached.
        skipped: usize,
        /// The energy of the starts.
        energy: f64,
        /// The largest |h − energy| over the points.
        max_deviation: f64,
        /// Stopped (Ctrl-C) before every orbit was done.
        interrupted: bool,
    },
    /// The rows of a sweep as CSV, with this many rows.
    SweepRows {
        /// Rows (one per value, or per equilibrium of a value).
        rows: usize,
    },
    /// A plot of expressions.
    Series {
        /// The figure's title.
        title: String,
        /// Points per curve.
        points: usize,
    },
    /// A phase portrait of a coordinate along the last run.
    PhasePath {
        /// The coordinate.
        coordinate: String,
        /// Points on the path.
        points: usize,
    },
    /// Level sets of h with their separatrices.
    EnergyLevels {
        /// The distinct separatrix levels drawn.
        separatrix_levels: usize,
        /// The equilibria marked.
        equilibria: usize,
    },
    /// The last run with trajectories started around it.
    Family {
        /// The coordinate.
        coordinate: String,
        /// The nearby trajectories drawn.
        count: usize,
    },
    /// A potential along a coordinate with its stationary points.
    Potential(PotentialCurve),
    /// Normal-mode shapes.
    ModeShapes {
        /// Panels drawn (oscillations and zero-frequency modes).
        drawn: usize,
        /// Non-oscillating directions counted but not drawn.
        not_drawn: usize,
    },
    /// An animation.
    Animation {
        /// Frames.
        frames: usize,
        /// Frames per second (as GIF delays allow).
        fps: f64,
        /// The time of the first frame.
        from: f64,
        /// The time of the last frame.
        to: f64,
    },
}
