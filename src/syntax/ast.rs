//! The typed syntax tree of a `.mech` text: model statements ([`Item`]) and
//! commands ([`Command`]) in source order, every node with its [`Span`].
//!
//! The tree is exactly what was written: names are strings, nothing is
//! resolved, numbers keep their literal text (so `model` can make them exact
//! rationals).

use super::span::Span;

/// A whole parsed text: statements in source order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ast {
    /// Model statements and commands, in the order written.
    pub stmts: Vec<Stmt>,
}

impl Ast {
    /// The model statements, in order, without the commands.
    pub fn into_items(self) -> Vec<Item> {
        self.stmts
            .into_iter()
            .filter_map(|s| match s {
                Stmt::Item(i) => Some(i),
                Stmt::Command(_) => None,
            })
            .collect()
    }
}

/// One line-level statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// A model statement (`param`, `coord`, `L = …`, …).
    Item(Item),
    /// A command (`eom`, `simulate 10`, …).
    Command(Command),
}

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name (may be Greek, e.g. `θ`).
    pub name: String,
    /// Where it was written.
    pub span: Span,
}

/// A string literal (`"out.png"`), without its quotes.
#[derive(Debug, Clone, PartialEq)]
pub struct StrLit {
    /// The contents (no escapes are interpreted).
    pub value: String,
    /// Span including the quotes.
    pub span: Span,
}

/// A model statement.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// What it says.
    pub kind: ItemKind,
    /// The whole statement.
    pub span: Span,
}

/// `name = value` inside `param`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDef {
    /// Parameter name.
    pub name: Ident,
    /// Constant expression.
    pub value: Expr,
    /// The unit written after the value (`9.81 m/s^2`), if any.
    pub unit: Option<UnitExpr>,
}

/// One name inside `coord`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordDef {
    /// Coordinate name.
    pub name: Ident,
    /// `: angle` was given (2π-periodic).
    pub angle: bool,
    /// The unit after `:` (`x: m`, `theta: rad`), if one other than `angle` was given.
    pub unit: Option<UnitExpr>,
    /// `in LOW..HIGH`: the physical domain, if given.
    pub domain: Option<Domain>,
}

/// `in LOW..HIGH` after a coordinate: its physical domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// The lower end; `None` for `-inf`.
    pub lo: Option<Expr>,
    /// The upper end; `None` for `inf`.
    pub hi: Option<Expr>,
    /// The whole `in LOW..HIGH`.
    pub span: Span,
}

/// `theta = 0.3` or `theta' = 0` inside `init` (also used by `set`).
#[derive(Debug, Clone, PartialEq)]
pub struct Assign {
    /// The name being given a value.
    pub name: Ident,
    /// `true` for `name' = …` (an initial velocity).
    pub velocity: bool,
    /// The value, a constant expression.
    pub value: Expr,
    /// The unit written after the value (`init x = 30 cm`), if any.
    pub unit: Option<UnitExpr>,
    /// `init top.omega = …`: the body quantity given (`name` is then the
    /// body's name); `None` for a coordinate's value.
    pub member: Option<Ident>,
}

/// A unit as written (`m/s^2`, `kg*m^2`, `N·m`): named units with integer
/// powers, quotients and parentheses folded into the powers (`m/s^2` is
/// `m^1`, `s^-2`). Whether the names are units is for `units` to say.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitExpr {
    /// The named units in the order written, each with its power.
    pub factors: Vec<UnitFactor>,
    /// The whole unit.
    pub span: Span,
}

impl UnitExpr {
    /// The unit as a label: `cm`, `km/h`, `kg·m^2`, `deg`.
    pub fn written(&self) -> String {
        let part = |f: &UnitFactor, power: i32| match power {
            1 => f.name.name.clone(),
            p => format!("{}^{p}", f.name.name),
        };
        let above: Vec<String> = self.factors.iter().filter(|f| f.power > 0).map(|f| part(f, f.power)).collect();
        let below: Vec<String> = self.factors.iter().filter(|f| f.power < 0).map(|f| part(f, -f.power)).collect();
        let above = if above.is_empty() { "1".to_string() } else { above.join("·") };
        match below.len() {
            0 => above,
            1 => format!("{above}/{}", below[0]),
            _ => format!("{above}/({})", below.join("·")),
        }
    }
}

/// One named unit of a [`UnitExpr`] with its power (`s` in `m/s^2` has power −2).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitFactor {
    /// The unit's name with its prefix (`cm`, `kg`, `deg`).
    pub name: Ident,
    /// Its integer power (negative in a denominator).
    pub power: i32,
}

/// Which energy a `T = …`, `V = …` or `L = …` statement gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Energy {
    /// `T`, kinetic energy.
    Kinetic,
    /// `V`, potential energy.
    Potential,
    /// `L`, the Lagrangian.
    Lagrangian,
}

/// How a `frame` moves relative to the inertial one.
#[derive(Clone, Debug, PartialEq)]
pub enum FrameMotion {
    /// `rotating w about AXIS [at POINT]`: turning at the rate `w` (which
    /// may depend on t) about the fixed axis through `POINT` (the origin
    /// when absent).
    Rotating {
        /// The angular velocity's magnitude.
        rate: Expr,
        /// The axis (a 3-vector, any length but zero).
        axis: Expr,
        /// The fixed point the axis goes through.
        at: Option<Expr>,
    },
    /// `accelerating R`: translating, its origin at R(t).
    Accelerating(Expr),
}

/// How a `body` is oriented.
#[derive(Debug, Clone, PartialEq)]
pub enum Orientation {
    /// Planar body: `inertia I angle phi`.
    Angle(Expr),
    /// 3-D body: `inertia (I1, I2, I3) euler (phi, theta, psi)`, z-x-z Euler
    /// angles, or another sequence with `order xyz` (the word as written).
    Euler(Box<[Expr; 3]>, Option<Ident>),
    /// 3-D body: `inertia I rotation q`, a unit quaternion whose components
    /// `q.w`, `q.x`, `q.y`, `q.z` are new coordinates.
    Rotation(Ident),
}

/// The statements of the model language (SPEC §2).
#[derive(Debug, Clone, PartialEq)]
pub enum ItemKind {
    /// `param m = 1, l = 2.5`.
    Param(Vec<ParamDef>),
    /// `coord theta: angle, x`.
    Coord(Vec<CoordDef>),
    /// `let r = expr`.
    Let {
        /// The name defined.
        name: Ident,
        /// Its scalar or vector value.
        value: Expr,
    },
    /// `fn polar(r, phi) = expr`.
    Fn {
        /// Function name.
        name: Ident,
        /// Parameter names.
        params: Vec<Ident>,
        /// Body, inlined at each call.
        body: Expr,
    },
    /// `use "stdlib/coords"`.
    Use(StrLit),
    /// `T = …`, `V = …`, `L = …`.
    Energy {
        /// Which one.
        which: Energy,
        /// Where `T`, `V` or `L` was written.
        target_span: Span,
        /// The expression.
        value: Expr,
    },
    /// `particle bob mass m at r [in FRAME]`.
    Particle {
        /// Particle name.
        name: Ident,
        /// Mass expression.
        mass: Expr,
        /// Position (2- or 3-vector), in the coordinates of `frame` when given.
        position: Expr,
        /// `in FRAME`: the frame the position is written in.
        frame: Option<Ident>,
    },
    /// `gravity (0, -g) [in FRAME]`.
    Gravity {
        /// The field.
        field: Expr,
        /// `in FRAME`: the frame the field is fixed in (its coordinates).
        frame: Option<Ident>,
    },
    /// `frame NAME rotating w about AXIS [at POINT]` or `frame NAME accelerating R`.
    Frame {
        /// The frame's name.
        name: Ident,
        /// How it moves.
        motion: FrameMotion,
    },
    /// `body rod mass M at c inertia I angle phi` or `… inertia (I1, I2, I3) euler (φ, θ, ψ)`.
    Body {
        /// Body name.
        name: Ident,
        /// Mass.
        mass: Expr,
        /// Centre of mass position.
        position: Expr,
        /// Moment of inertia about the centre (scalar), or principal moments (3-vector).
        inertia: Expr,
        /// Orientation angle(s).
        orientation: Orientation,
        /// `in FRAME`: the frame its centre and orientation are given in.
        frame: Option<Ident>,
    },
    /// `constraint rod: x^2 + y^2 = l^2` (the name is optional).
    Constraint {
        /// Multiplier name, if given.
        name: Option<Ident>,
        /// Left-hand side.
        lhs: Expr,
        /// Right-hand side.
        rhs: Expr,
    },
    /// `force on theta -b*theta'`: a generalized force on one coordinate.
    ForceOn {
        /// The coordinate.
        coord: Ident,
        /// Q for that coordinate.
        value: Expr,
    },
    /// `force at r (0, -k*r.y')`: a force applied at a point.
    ForceAt {
        /// Point of application (vector).
        point: Expr,
        /// Force (vector).
        force: Expr,
    },
    /// `torque on BODY (…) [from OTHER]`: a torque on a body, in space
    /// axes; with `from`, the opposite torque acts on `OTHER`.
    Torque {
        /// The body.
        body: Ident,
        /// The torque: a vector, or a scalar about z for a planar body.
        value: Expr,
        /// `from OTHER`: the body the torque reacts on.
        from: Option<Ident>,
    },
    /// `dissipation 1/2*c*x'^2`: a Rayleigh dissipation function.
    Dissipation(Expr),
    /// `input u, v`: specified inputs (functions of time given to `simulate`).
    Input(Vec<Ident>),
    /// `init theta = 0.3, theta' = 0`.
    Init(Vec<Assign>),
    /// `along x [: UNIT]`: the independent variable is `x`, not time (SPEC §8),
    /// with the unit it is measured in, if written.
    Along {
        /// The independent variable.
        variable: Ident,
        /// Its unit (`along x: m`).
        unit: Option<UnitExpr>,
    },
}

/// A command (SPEC §4), in a script or typed at the REPL.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// Which command.
    pub kind: CommandKind,
    /// The whole command.
    pub span: Span,
}

/// `x in -5..5` in `equilibria`.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchRange {
    /// Coordinate.
    pub coord: Ident,
    /// Lower end.
    pub from: Expr,
    /// Upper end.
    pub to: Expr,
}

/// Integrator choice in `simulate … method NAME`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 8(5,3), the default.
    Dop853,
    /// Dormand–Prince 5(4).
    Rk45,
    /// Classical fixed-step Runge–Kutta 4.
    Rk4,
    /// Störmer–Verlet (separable systems).
    Verlet,
    /// 2-stage Gauss–Legendre, order 4, symplectic.
    Gauss4,
    /// The adaptive Taylor method of high order.
    Taylor,
}

impl Method {
    /// Every integrator, in the order the language lists them.
    pub const ALL: [Method; 6] =
        [Method::Dop853, Method::Rk45, Method::Rk4, Method::Verlet, Method::Gauss4, Method::Taylor];

    /// The name written after `method`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dop853 => "dop853",
            Method::Rk45 => "rk45",
            Method::Rk4 => "rk4",
            Method::Verlet => "verlet",
            Method::Gauss4 => "gauss4",
            Method::Taylor => "taylor",
        }
    }
}

/// `simulate 10 dt 0.01 method rk4 rtol 1e-9 atol 1e-9 [canonical]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulate {
    /// Final time.
    pub t_end: Expr,
    /// Output sampling interval.
    pub dt: Option<Expr>,
    /// Integrator, with the span of its name.
    pub method: Option<(Method, Span)>,
    /// Relative tolerance.
    pub rtol: Option<Expr>,
    /// Absolute tolerance.
    pub atol: Option<Expr>,
    /// `canonical`: integrate Hamilton's equations in (q, p).
    pub canonical: bool,
    /// `with u = …, v = …`: the inputs as expressions of t.
    pub inputs: Vec<Assign>,
    /// `until EXPR = c [rising|falling]`: stop at the first such crossing.
    pub until: Option<EventCondition>,
}

/// `poincare x = 0 rising n 500 plot y' vs y to "p.png"`: a Poincaré section.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The surface and the direction of the crossings that count.
    pub condition: EventCondition,
    /// `n N`: run until N points.
    pub count: Option<Expr>,
    /// `plot a vs b`: the ordinate and abscissa of a figure of the points.
    pub plot: Option<(Expr, Expr)>,
    /// `to "FILE"`: a figure (`.png`, `.svg`) or the points as CSV (`.csv`).
    pub to: Option<StrLit>,
}

/// `y = 0 [rising | falling]`: an expression crossing a level.
#[derive(Debug, Clone, PartialEq)]
pub struct EventCondition {
    /// The expression.
    pub expr: Expr,
    /// The level it crosses.
    pub level: Expr,
    /// Which crossings count.
    pub direction: CrossingDirection,
    /// The whole condition.
    pub span: Span,
}

/// Which crossings of an event count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrossingDirection {
    /// `rising`: from below the level.
    Rising,
    /// `falling`: from above it.
    Falling,
    /// Both (no word).
    Either,
}

/// What a `plot` draws.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotKind {
    /// `plot e1, e2 [vs x]`.
    Series {
        /// The plotted expressions.
        exprs: Vec<Expr>,
        /// Abscissa; `None` means `t`.
        against: Option<Expr>,
        /// `aspect equal`: one unit as long on both axes.
        equal_aspect: bool,
    },
    /// `plot phase theta [from a to b] [grid]`.
    Phase {
        /// The coordinate.
        coord: Ident,
        /// `from a to b`: the window of the coordinate.
        range: Option<(Expr, Expr)>,
        /// `grid`: a portrait of the flow, not only the last trajectory.
        grid: bool,
        /// `vs p`: the momentum on the vertical axis, not the velocity.
        momentum: bool,
    },
    /// `plot potential r [from a to b] [, p_phi = 2, …]`.
    Potential {
        /// The coordinate along which V (or the effective potential) is drawn.
        coord: Ident,
        /// Range start.
        from: Option<Expr>,
        /// Range end.
        to: Option<Expr>,
        /// Held cyclic momenta `p_phi = 2`, as in `equilibria`.
        momenta: Vec<Assign>,
    },
    /// `plot modes`.
    Modes,
    /// `plot lyapunov`: the convergence of the last `lyapunov`.
    Lyapunov,
    /// `plot poincare x = 0 rising …`: the sections of a grid of starts at one energy.
    Poincare(Overlay),
}

/// `plot poincare x = 0 rising [y' vs y] [energy E] [grid N] [n N]`: the
/// Poincaré sections of many orbits at one energy, on one figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// The surface and the direction of the crossings that count.
    pub condition: EventCondition,
    /// `y' vs y`: the ordinate and abscissa (coordinates or velocities).
    pub axes: Option<(Expr, Expr)>,
    /// `energy E`: the energy of every start.
    pub energy: Option<Expr>,
    /// `grid N`: N × N starts over the section.
    pub grid: Option<Expr>,
    /// `n N`: points per orbit.
    pub count: Option<Expr>,
}

/// The commands of SPEC §4 (REPL-only `:` commands are not part of the language).
#[derive(Debug, Clone, PartialEq)]
pub enum CommandKind {
    /// `eom`.
    Eom,
    /// `lagrangian`.
    Lagrangian,
    /// `hamiltonian`.
    Hamiltonian,
    /// `momenta`.
    Momenta,
    /// `conserved`.
    Conserved,
    /// `fictitious`.
    Fictitious,
    /// `equilibria [x in a..b, …] [p_phi = 2, …]`.
    Equilibria {
        /// Search ranges given by the user.
        ranges: Vec<SearchRange>,
        /// Cyclic momenta held at given values (`p_phi = 2`).
        momenta: Vec<Assign>,
    },
    /// `modes [N] [full]`.
    Modes {
        /// The 1-based equilibrium number, when given.
        number: Option<Expr>,
        /// `full`: keep the cyclic coordinates in the modes.
        full: bool,
    },
    /// `linearize [N]` or `linearize at q = …, q' = …`.
    Linearize(LinearizeAbout),
    /// `simulate …`.
    Simulate(Simulate),
    /// `plot … [to "FILE"]`.
    Plot {
        /// What to draw.
        kind: PlotKind,
        /// Output file, if given.
        to: Option<StrLit>,
    },
    /// `animate "FILE.gif" [fps N] [duration S]`.
    Animate {
        /// Output file.
        file: StrLit,
        /// Frames per second.
        fps: Option<Expr>,
        /// Length of the animation in seconds.
        duration: Option<Expr>,
    },
    /// `set g = 1.62, theta' = 0`.
    Set(Vec<Assign>),
    /// `export "run.csv" [expr, …]`.
    Export {
        /// Output file.
        file: StrLit,
        /// Extra columns.
        exprs: Vec<Expr>,
    },
    /// `integral expr`: along the last trajectory.
    Integral(Expr),
    /// `events y = 0 [rising|falling], …`: recorded during the next `simulate`.
    Events(Vec<EventCondition>),
    /// `period [q]`: the period of a coordinate along the last run.
    Period(Option<Ident>),
    /// `poincare EXPR = c [rising|falling] [n N] [plot a vs b] [to "FILE"]`.
    Poincare(Section),
    /// `lyapunov [T] [spectrum]`.
    Lyapunov {
        /// The time, when given.
        t_end: Option<Expr>,
        /// `spectrum`: every exponent.
        spectrum: bool,
    },
    /// `sweep P in a..b [steps N] COMMAND [to "FILE"] [plot … vs P]`.
    Sweep(Box<Sweep>),
    /// `inertia …`: a tensor with its principal axes and the shift applied.
    Inertia(Inertia),
    /// `principal I`: the principal moments and axes of a tensor.
    Principal(Expr),
    /// `extremize from … to … [subject to …] [mesh N] [tol T]`.
    Extremize(Box<Extremize>),
    /// `print expr [at …]`.
    Print {
        /// What to print.
        expr: Expr,
        /// Where to evaluate it, when given.
        at: Option<PrintAt>,
    },
}

impl CommandKind {
    /// The command's keyword, as written (`simulate`, `print`).
    pub fn keyword(&self) -> &'static str {
        match self {
            CommandKind::Eom => "eom",
            CommandKind::Lagrangian => "lagrangian",
            CommandKind::Hamiltonian => "hamiltonian",
            CommandKind::Momenta => "momenta",
            CommandKind::Conserved => "conserved",
            CommandKind::Fictitious => "fictitious",
            CommandKind::Equilibria { .. } => "equilibria",
            CommandKind::Modes { .. } => "modes",
            CommandKind::Linearize(_) => "linearize",
            CommandKind::Simulate(_) => "simulate",
            CommandKind::Plot { .. } => "plot",
            CommandKind::Animate { .. } => "animate",
            CommandKind::Set(_) => "set",
            CommandKind::Export { .. } => "export",
            CommandKind::Integral(_) => "integral",
            CommandKind::Events(_) => "events",
            CommandKind::Period(_) => "period",
            CommandKind::Poincare(_) => "poincare",
            CommandKind::Lyapunov { .. } => "lyapunov",
            CommandKind::Sweep(_) => "sweep",
            CommandKind::Inertia(_) => "inertia",
            CommandKind::Principal(_) => "principal",
            CommandKind::Extremize(_) => "extremize",
            CommandKind::Print { .. } => "print",
        }
    }

    /// Whether the command works on constants alone (a model with no
    /// coordinates): `print`, `set`, `inertia`, `principal`.
    pub fn needs_coordinates(&self) -> bool {
        !matches!(
            self,
            CommandKind::Print { .. } | CommandKind::Set(_) | CommandKind::Inertia(_) | CommandKind::Principal(_)
        )
    }
}

/// `extremize from x = a, y = ya to x = b, y = yb [subject to integral G = c
/// as lam, …] [mesh N] [tol T]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Extremize {
    /// The first end.
    pub from: PathEnd,
    /// The last end.
    pub to: PathEnd,
    /// `subject to integral G = c as lam, …`, in order.
    pub constraints: Vec<IntegralCondition>,
    /// `mesh N`: the intervals of the first mesh.
    pub mesh: Option<Expr>,
    /// `tol T`: the error solved to.
    pub tol: Option<Expr>,
}

/// `x = 0, y = 10` (or `y free`): one end of a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathEnd {
    /// The independent variable as written (`x`).
    pub variable: Ident,
    /// Its value at this end.
    pub at: Expr,
    /// The coordinates' values there, in the order written.
    pub values: Vec<EndValue>,
    /// The whole end.
    pub span: Span,
}

/// `y = 10` or `y free` at an end of a path.
#[derive(Debug, Clone, PartialEq)]
pub struct EndValue {
    /// The coordinate.
    pub coord: Ident,
    /// Its value, or `None` for `free` (the natural boundary condition).
    pub value: Option<Expr>,
    /// The whole `y = 10` or `y free`.
    pub span: Span,
}

/// `integral G = c [as lam]`: an isoperimetric constraint.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegralCondition {
    /// G.
    pub integrand: Expr,
    /// c.
    pub value: Expr,
    /// The multiplier's name, when given.
    pub name: Option<Ident>,
    /// The whole condition.
    pub span: Span,
}

/// `sweep P in a..b [steps N] COMMAND [then] [to "FILE"] [plot y, … vs P [to "FILE"]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The swept parameter.
    pub parameter: Ident,
    /// The first value.
    pub from: Expr,
    /// The last value.
    pub to: Expr,
    /// `steps N`: how many values, ends included.
    pub steps: Option<Expr>,
    /// The command run at each value.
    pub command: Box<Command>,
    /// A command run after it at each value (`simulate T period`: the `period`).
    pub then: Option<Box<Command>>,
    /// `to "FILE"`: where the rows are written as CSV.
    pub csv: Option<StrLit>,
    /// `plot y, … vs P [to "FILE"]`: columns drawn against the parameter.
    pub plot: Option<SweepPlot>,
}

/// `plot theta, phi vs w [to "FILE"]` after a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPlot {
    /// The columns drawn (coordinates for `equilibria`, columns of the rows otherwise).
    pub columns: Vec<Ident>,
    /// `vs P`: the abscissa, which must be the swept parameter.
    pub against: Option<Ident>,
    /// Output file, if given.
    pub to: Option<StrLit>,
}

/// What `linearize` linearizes about.
#[derive(Debug, Clone, PartialEq)]
pub enum LinearizeAbout {
    /// Equilibrium N of the last search (the default one when `None`).
    Equilibrium(Option<Expr>),
    /// A state named coordinate by coordinate (`theta = 0.1, phi' = 2`).
    State(Vec<Assign>),
}

/// Where `print` evaluates (`at start`, `at end`, `at t = 3`, `at equilibrium 2`).
#[derive(Debug, Clone, PartialEq)]
pub enum PrintAt {
    /// The initial state.
    Start,
    /// The end of the last run.
    End,
    /// A time of the last run: `t = 3`, or `x = 3` along `x` (the
    /// variable as written, checked by the session).
    Time {
        /// The variable written before `=`.
        variable: Ident,
        /// Its value.
        value: Expr,
    },
    /// Equilibrium N of the last search.
    Equilibrium(Expr),
}

/// An expression node.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where.
    pub span: Span,
}

impl Expr {
    /// The subexpressions written directly inside this one, in source order.
    pub fn children(&self) -> Vec<&Expr> {
        match &self.kind {
            ExprKind::Number { .. } | ExprKind::Name(_) => vec![],
            ExprKind::Neg(x) | ExprKind::Component(x, _) | ExprKind::Abs(x) | ExprKind::Prime(x, _) => vec![x],
            ExprKind::BodyQuantity { quantity: BodyQuantity::Axis(k), .. } => vec![k],
            ExprKind::BodyQuantity { .. } => vec![],
            ExprKind::Binary(_, a, b) | ExprKind::Index(a, b) => vec![a, b],
            ExprKind::Call { args, .. } | ExprKind::Vector(args) => args.iter().collect(),
            ExprKind::Matrix(rows) => rows.iter().flatten().collect(),
            ExprKind::Inertia(inertia) => inertia.exprs(),
        }
    }
}

impl Inertia {
    /// Every expression written in it, in source order.
    pub fn exprs(&self) -> Vec<&Expr> {
        let mut out: Vec<&Expr> = match &self.source {
            InertiaSource::Shape { mass, sizes, .. } => {
                std::iter::once(mass).chain(sizes.iter().map(|(_, e)| e)).collect()
            }
            InertiaSource::Particles(points) => points.iter().flat_map(|(m, p)| [m, p]).collect(),
        };
        out.extend(self.rotated.iter().chain(self.about.iter()));
        out
    }
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^` (right-associative, binds tightest)
    Pow,
}

/// A vector component `.x`, `.y`, `.z`, or a quaternion's `.w`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// First component.
    X,
    /// Second component.
    Y,
    /// Third component.
    Z,
    /// A quaternion's scalar part (no vector has it).
    W,
}

/// What `top.omega`, `top.L` and `top.axis(k)` ask of a body.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyQuantity {
    /// `.omega`: the angular velocity in body axes.
    Omega,
    /// `.L`: the angular momentum about the origin, in space axes.
    AngularMomentum,
    /// `.axis(k)`: the body's k-th axis (k = 1, 2, 3) in space axes.
    Axis(Box<Expr>),
}

/// Expression forms (SPEC §3).
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A numeric literal: its text as written (`9.81`, `6.674e-11`) and value.
    Number {
        /// The literal text.
        text: String,
        /// Its value (finite: the parser rejects overflowing literals).
        value: f64,
    },
    /// A name: variable, coordinate, parameter, `t`, `pi`, `T`, `V`, `L`.
    Name(String),
    /// `-e`.
    Neg(Box<Expr>),
    /// `a op b`.
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `f(a, b)`.
    Call {
        /// Function name.
        func: Ident,
        /// Arguments.
        args: Vec<Expr>,
    },
    /// `(a, b)` or `(a, b, c)`.
    Vector(Vec<Expr>),
    /// `e.x`, `e.y`, `e.z` (and `q.w` of a quaternion).
    Component(Box<Expr>, Axis),
    /// `top.omega`, `top.L`, `top.axis(k)`: a quantity of the body named.
    BodyQuantity {
        /// The body's name.
        body: Ident,
        /// Which quantity.
        quantity: BodyQuantity,
    },
    /// `|e|`: norm of a vector, absolute value of a scalar.
    Abs(Box<Expr>),
    /// `e'` (order 1) or `e''` (order 2): total time derivative.
    Prime(Box<Expr>, u8),
    /// `[[a, b], [c, d]]`: a matrix, by rows (the parser checks every row is as long).
    Matrix(Vec<Vec<Expr>>),
    /// `e[i]`: entry i of a vector, row i of a matrix (from 1).
    Index(Box<Expr>, Box<Expr>),
    /// `inertia …`: an inertia tensor.
    Inertia(Box<Inertia>),
}

/// `inertia SHAPE mass M … [rotated R] [about P]` or `inertia of particles
/// [(m, P), …] [about P]` (SPEC §9).
#[derive(Debug, Clone, PartialEq)]
pub struct Inertia {
    /// What the tensor is of.
    pub source: InertiaSource,
    /// `rotated R`: a rotation matrix turning the shape first.
    pub rotated: Option<Expr>,
    /// `about P`: the point the tensor is about (the origin when absent).
    pub about: Option<Expr>,
    /// The whole `inertia …`.
    pub span: Span,
}

/// The mass distribution of an `inertia` expression.
#[derive(Debug, Clone, PartialEq)]
pub enum InertiaSource {
    /// A stdlib shape, its centre of mass at the origin.
    Shape {
        /// The shape's name as written (`cube`, `rod`, …).
        shape: Ident,
        /// `mass M`.
        mass: Expr,
        /// Its dimensions as written: `(length, l)`, `(radius, R)`, ….
        sizes: Vec<(Ident, Expr)>,
    },
    /// `of particles [(m, P), …]`: point masses and their positions.
    Particles(Vec<(Expr, Expr)>),
}
