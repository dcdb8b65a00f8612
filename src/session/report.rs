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
    /// Constraint rows as strings.
    pub constraints: Vec<String>,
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
}
