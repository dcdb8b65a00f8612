//! What commands produce: typed reports, rendered as text or JSON by
//! `output/`. Commands never print; they return one of these.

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
    /// q_a'' solved explicitly (one or two coordinates only).
    pub solved: Option<String>,
}

/// One constraint in the `eom` report: a row of G q'' = γ.
#[derive(Clone, Debug)]
pub struct ConstraintReport {
    /// The multiplier's name.
    pub name: String,
    /// `holonomic` or `velocity`.
    pub kind: &'static str,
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
    pub reason: Option<String>,
    /// Conserved momenta (cyclic coordinates).
    pub momenta: Vec<MomentumRow>,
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
    /// Integrator name.
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Final state, by name (`q` and `q'`).
    pub state: Vec<(String, f64)>,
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
    /// Why the run stopped early, if it did.
    pub stop: Option<String>,
    /// The multipliers at the final state, by name (constrained systems).
    pub multipliers: Vec<(String, f64)>,
    /// The largest constraint residuals over the samples, (|g|, |ġ or c|).
    pub constraint_residual: Option<(f64, f64)>,
    /// What was changed to make the run possible (an initial state moved onto the constraints).
    pub warnings: Vec<String>,
}

/// What a command produced.
#[derive(Clone, Debug)]
pub enum Report {
    /// `eom`.
    Eom(EomReport),
    /// `lagrangian`: text and LaTeX.
    Lagrangian {
        /// L in mech syntax.
        text: String,
        /// L in LaTeX.
        latex: String,
    },
    /// `momenta`.
    Momenta(Vec<MomentumRow>),
    /// `conserved`.
    Conserved(ConservedReport),
    /// `print expr`.
    Print {
        /// The expression, simplified, in mech syntax (one per component).
        expr: Vec<String>,
        /// Its value at the current state (one per component), if finite.
        value: Option<Vec<f64>>,
    },
    /// `set`.
    Set(Vec<(String, f64)>),
    /// A model statement was taken in (REPL feedback).
    Defined(String),
    /// `simulate`.
    Simulation(SimReport),
    /// A file was written (`export`, `plot`).
    Wrote {
        /// Path.
        path: String,
        /// What it holds.
        what: String,
    },
}

impl Report {
    /// The failure a report carries (a simulation that stopped early): the
    /// report is shown, then the command counts as failed.
    pub fn failure(&self) -> Option<&str> {
        match self {
            Report::Simulation(s) => s.stop.as_deref(),
            _ => None,
        }
    }
}
