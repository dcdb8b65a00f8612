//! The one table of everything a user can type at the start of a line —
//! model statements, commands (SPEC §4) and the REPL's own `:` commands —
//! with a usage line, a summary and an example each. `:help` is generated
//! from it, the `:` commands are parsed with it, and completion offers its
//! names, so the three cannot disagree.

use std::fmt::Write;

/// What kind of line an entry starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A model statement (SPEC §2): it changes the model.
    Statement,
    /// A command (SPEC §4): it asks the model a question or runs it.
    Command,
    /// A command of the REPL itself, written with a leading `:`.
    Repl(ReplCommand),
    /// A help topic that is not something to type (`:help keys`).
    Topic,
}

/// The REPL's own commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplCommand {
    /// `:load FILE`: start afresh from a file.
    Load,
    /// `:reload`: read the last loaded file again.
    Reload,
    /// `:help [topic]`.
    Help,
    /// `:quit`.
    Quit,
}

/// One row of the table.
#[derive(Debug)]
pub struct Entry {
    /// The word that starts the line (`:load` with its colon).
    pub name: &'static str,
    /// What it is.
    pub kind: Kind,
    /// The forms it takes.
    pub usage: &'static str,
    /// What it does, in one or two sentences.
    pub summary: &'static str,
    /// Lines that work as written (after the model lines of the example).
    pub example: &'static str,
}

/// Every statement, command, `:` command and topic, in the order `:help` lists them.
pub static ENTRIES: &[Entry] = &[
    // Model statements (SPEC §2).
    Entry {
        name: "param",
        kind: Kind::Statement,
        usage: "param NAME = VALUE, …",
        summary: "Named constants, changeable later with `set`. Typing `param g = …` again replaces the old value.",
        example: "param m = 1, l = 2.5, g = 9.81",
    },
    Entry {
        name: "coord",
        kind: Kind::Statement,
        usage: "coord NAME[: angle] [in LOW..HIGH], …",
        summary: "The generalized coordinates; `: angle` marks a 2π-periodic one, `in 0..inf` a physical domain \
                  (equilibria and modes keep to it). `x'` is the velocity of `x`.",
        example: "coord theta: angle, r in 0..inf",
    },
    Entry {
        name: "let",
        kind: Kind::Statement,
        usage: "let NAME = EXPR",
        summary: "A named scalar or vector expression, inlined where it is used.",
        example: "let r = l*(sin(theta), -cos(theta))",
    },
    Entry {
        name: "fn",
        kind: Kind::Statement,
        usage: "fn NAME(ARG, …) = EXPR",
        summary: "A pure function, inlined at each call.",
        example: "fn polar(r, phi) = r*(cos(phi), sin(phi))",
    },
    Entry {
        name: "use",
        kind: Kind::Statement,
        usage: "use \"PATH\"",
        summary: "Reads the statements of another .mech file (the standard library, or a path relative to the file).",
        example: "use \"stdlib/coords\"",
    },
    Entry {
        name: "L",
        kind: Kind::Statement,
        usage: "L = EXPR   (or T = EXPR, V = EXPR)",
        summary: "The Lagrangian, or the kinetic and potential energies (then L = T - V). A new `L`, `T` or `V` replaces the old one.",
        example: "L = 1/2*m*l^2*theta'^2 + m*g*l*cos(theta)",
    },
    Entry {
        name: "particle",
        kind: Kind::Statement,
        usage: "particle NAME mass EXPR at POINT [in FRAME]",
        summary: "A point mass at a position given in the coordinates; adds 1/2*m*|v|^2 to T, v = r' (or, in a moving frame, its inertial velocity).",
        example: "particle bob mass m at l*(sin(theta), -cos(theta))",
    },
    Entry {
        name: "frame",
        kind: Kind::Statement,
        usage: "frame NAME rotating RATE about AXIS [at POINT] | frame NAME accelerating ORIGIN",
        summary: "A moving reference frame to place particles `in`: turning at RATE (may depend on t) about a fixed axis, or translating with its origin at ORIGIN(t). T is built in the inertial frame.",
        example: "frame spin rotating w about (0, 0, 1)",
    },
    Entry {
        name: "gravity",
        kind: Kind::Statement,
        usage: "gravity VECTOR [in FRAME]",
        summary: "A uniform field acting on every particle and body (`in FRAME`: fixed in that frame, in its coordinates).",
        example: "gravity (0, -g)",
    },
    Entry {
        name: "body",
        kind: Kind::Statement,
        usage: "body NAME mass M at C inertia I angle PHI   |   … inertia (I1, I2, I3) euler (PHI, THETA, PSI)   |   … inertia TENSOR euler (PHI, THETA, PSI) [order xyz]   |   … inertia TENSOR rotation Q   (each [in FRAME])",
        summary: "A rigid body: planar (moment of inertia and angle) or 3-D (principal moments, or a full symmetric 3×3 tensor about the centre of mass in body axes, with z-x-z Euler angles, or any of the 12 sequences with `order`: `order xyz` turns about body x, then the new y, then the newer z; or `rotation q`, a unit quaternion with no singular orientation: its components q.w, q.x, q.y, q.z become coordinates kept on |q| = 1). NAME.omega (body axes), NAME.L (angular momentum about the origin) and NAME.axis(k) (the body's k-th axis) are vectors of the state.",
        example: "body rod mass m at l/2*(sin(theta), -cos(theta)) inertia m*l^2/12 angle theta",
    },
    Entry {
        name: "constraint",
        kind: Kind::Statement,
        usage: "constraint [NAME:] EXPR = EXPR",
        summary: "A holonomic constraint, or one linear in the velocities; its multiplier is named NAME (or lambda1, …).",
        example: "constraint rod: x^2 + y^2 = l^2",
    },
    Entry {
        name: "force",
        kind: Kind::Statement,
        usage: "force on COORD EXPR   |   force at POINT VECTOR",
        summary: "A generalized force on one coordinate, or a force applied at a point; it may use a constraint's multiplier (friction -mu*|N|*sign(v)).",
        example: "force on theta -0.1*theta'",
    },
    Entry {
        name: "torque",
        kind: Kind::Statement,
        usage: "torque on BODY (TX, TY, TZ) [from OTHER]   |   torque on BODY T [from OTHER]",
        summary: "A torque on a body, in space axes (a scalar about z for a planar body); its generalized force on q is τ · ∂ω/∂q', ω the body's angular velocity in space axes. With `from OTHER`, a torque between two bodies (a motor): −τ acts on OTHER, and the force is τ · ∂(ω − ω_OTHER)/∂q'.",
        example: "torque on top (0, 0, 0.1)",
    },
    Entry {
        name: "dissipation",
        kind: Kind::Statement,
        usage: "dissipation EXPR",
        summary: "A Rayleigh dissipation function R: the force on q is -∂R/∂q'.",
        example: "dissipation 1/2*0.1*theta'^2",
    },
    Entry {
        name: "input",
        kind: Kind::Statement,
        usage: "input NAME, …",
        summary: "A specified input u: a name the forces and L may use, given as an expression of t to `simulate T with u = …`; elsewhere a constant (0 unless `set`). `linearize` gives its input matrix B.",
        example: "input u",
    },
    Entry {
        name: "along",
        kind: Kind::Statement,
        usage: "along NAME [: UNIT]",
        summary: "The model is a functional ∫L dNAME of paths, not a motion in time: NAME is the independent variable (`x`), `y'` is dy/dx, `L` is the integrand. `eom` prints the Euler–Lagrange equations, `conserved` the Beltrami integral L − y'·∂L/∂y' (when L does not depend on NAME) and ∂L/∂y' of cyclic coordinates, `simulate` integrates in NAME, and `extremize` solves the boundary-value problem between two ends. With a unit (`along x: m`), derivatives are per that unit and the value of ∫L dx is labelled.",
        example: "along x: m",
    },
    Entry {
        name: "init",
        kind: Kind::Statement,
        usage: "init NAME = VALUE, NAME' = VALUE, …   |   init BODY.omega = (W1, W2, W3), BODY.orientation = euler_zxz(PHI, THETA, PSI)",
        summary: "The initial state; values not given are 0. A `rotation` body takes its angular velocity in body axes and its orientation (`euler_zxz(φ, θ, ψ)`, `quaternion(w, x, y, z)` or `axis_angle(n, α)`; unturned when not given), in any order.",
        example: "init theta = 0.5, theta' = 0, top.omega = (0, 0, 200)",
    },
    // Commands (SPEC §4).
    Entry {
        name: "eom",
        kind: Kind::Command,
        usage: "eom",
        summary: "The equations of motion M(q) q'' = F(q, q', t), one per coordinate.",
        example: "eom",
    },
    Entry {
        name: "lagrangian",
        kind: Kind::Command,
        usage: "lagrangian",
        summary: "L(q, q', t), simplified.",
        example: "lagrangian",
    },
    Entry {
        name: "hamiltonian",
        kind: Kind::Command,
        usage: "hamiltonian",
        summary: "H(q, p, t), the Legendre transform of L.",
        example: "hamiltonian",
    },
    Entry {
        name: "momenta",
        kind: Kind::Command,
        usage: "momenta",
        summary: "The conjugate momenta p = ∂L/∂q'; those of cyclic coordinates are marked conserved.",
        example: "momenta",
    },
    Entry {
        name: "conserved",
        kind: Kind::Command,
        usage: "conserved",
        summary: "The energy function h and whether it is conserved, and the conserved momenta.",
        example: "conserved",
    },
    Entry {
        name: "fictitious",
        kind: Kind::Command,
        usage: "fictitious",
        summary: "The generalized fictitious forces of the moving frames, per coordinate: centrifugal, Coriolis, Euler and translational, on particles and on bodies (their turning's gyroscopic force listed as Coriolis).",
        example: "fictitious",
    },
    Entry {
        name: "equilibria",
        kind: Kind::Command,
        usage: "equilibria [COORD in A..B, …] [p_COORD = VALUE, …]",
        summary: "Every equilibrium found, with its stability and small-oscillation frequencies (steady motions when a momentum is held; on the constraint manifold when there are constraints).",
        example: "equilibria",
    },
    Entry {
        name: "modes",
        kind: Kind::Command,
        usage: "modes [N] [full]",
        summary: "The normal modes about equilibrium N (default: the first stable one), with the initial state in normal coordinates (amplitude and phase per mode); `full` keeps the cyclic coordinates, whose zero modes are free motion A + B t.",
        example: "modes full",
    },
    Entry {
        name: "linearize",
        kind: Kind::Command,
        usage: "linearize [N]   |   linearize at COORD = VALUE, COORD' = VALUE, …",
        summary: "The linearized equations M δq'' + (C + G) δq' + K δq = 0 about equilibrium N (default: the first stable one) or about a state named: the mass matrix M, stiffness K, damping C, gyroscopic G, the first-order A with its eigenvalues, ω², and λ = ω²/s when one scale s (k/m, g/l) carries the parameters. A state that is not balanced gets a warning with the residual.",
        example: "linearize at theta = 0.3",
    },
    Entry {
        name: "simulate",
        kind: Kind::Command,
        usage: "simulate T [dt DT] [method dop853|rk45|rk4|verlet|gauss4|taylor] [rtol R] [atol A] [with INPUT = EXPR, …] [until EXPR = C [rising|falling]]",
        summary: "Integrates from the initial state to time T, or until the first crossing named by `until`, the inputs (`input u`) given as expressions of t by `with`. Ctrl-C stops a long run and keeps what was computed.",
        example: "simulate 10 until y = 0 falling",
    },
    Entry {
        name: "events",
        kind: Kind::Command,
        usage: "events EXPR = C [rising|falling], …",
        summary: "The next `simulate` records every crossing of each expression through its level: time, direction and state.",
        example: "events x' = 0 falling",
    },
    Entry {
        name: "period",
        kind: Kind::Command,
        usage: "period [q]",
        summary: "The period of a coordinate (default: the first) along the last run, from its maxima, or the time of a full turn of an angle that turns over.",
        example: "period theta",
    },
    Entry {
        name: "poincare",
        kind: Kind::Command,
        usage: "poincare EXPR = C [rising|falling] [n N] [plot EXPR vs EXPR] [to \"FILE.csv\" | \"FILE.png\"]",
        summary: "The Poincaré section of the motion from `init`: every state where EXPR crosses C, located on the dense output, with the energy there (for a conservative system). It runs with the last `simulate`'s settings (or `simulate 100`'s); `n N` goes on until N points (up to 1000 times the final time). `plot a vs b` draws the points as dots; `to` writes the figure or, for `.csv`, the points. Ctrl-C keeps the points found. `plot poincare` overlays many orbits at one energy.",
        example: "poincare x = 0 rising n 300 plot y' vs y",
    },
    Entry {
        name: "lyapunov",
        kind: Kind::Command,
        usage: "lyapunov [T] [spectrum]",
        summary: "The largest Lyapunov exponent (with `spectrum`: all 2n) of the motion from `init` over [0, T] (default 1000), from the tangent equations derived from the equations of motion and compiled beside them; Benettin's method, re-orthonormalising every T/1000, with the last `simulate`'s method and tolerances. Prints how the estimate converged. With constraints: the exponents of the constraint manifold (as many as its dimensions).",
        example: "lyapunov 2000 spectrum",
    },
    Entry {
        name: "extremize",
        kind: Kind::Command,
        usage: "extremize from X = A, Y = YA to X = B, Y = YB | Y free   [subject to integral G = C [as NAME], …] [mesh N] [tol T]",
        summary: "The extremal of ∫L dX between two ends, with no guess asked: a boundary-value problem of the Euler–Lagrange equations, solved by Gauss collocation (order 6 at the nodes) with Newton's method on the exact Jacobian and the mesh refined until the estimated error is below `tol` (default 1e-10; `mesh` is the first mesh, 16 intervals). `Y free` puts the natural boundary condition ∂L/∂Y' = 0 at that end; `subject to integral G = C as NAME` constrains ∫G dX, NAME being its multiplier. Starts from the straight line and bent lines; prints the value, the multipliers, the first integrals and any other extremal found, and keeps the extremal as the last trajectory (`plot y vs x`, `export`). An integrand singular at an end (a brachistochrone from rest) is solved in a stretched variable.",
        example: "extremize from x = 0, y = 0 to x = 1, y = 2",
    },
    Entry {
        name: "sweep",
        kind: Kind::Command,
        usage: "sweep P in A..B [steps N] equilibria [ranges] | modes [N] | simulate T [options] [period [q]] | lyapunov [T] [spectrum]   [to \"FILE.csv\"] [plot COLUMN, … [vs P] [to \"FILE\"]]",
        summary: "Runs a command at N evenly spaced values of the parameter P (default 50, ends included), in parallel on every core, one row per value (one per equilibrium for `equilibria`); `to` writes the rows as CSV. For `equilibria` the branches are followed from value to value and their folds, pitchforks, transcritical and Hopf points located by bisection; `plot q vs P` draws the bifurcation diagram (stable solid, unstable dashed). `simulate T` gives the final state and the energy drift, `simulate T period` also the period, `lyapunov` the exponents. To sweep an initial value, give it a parameter (`param A = 0.5`, `init theta = A`). Ctrl-C keeps the rows finished.",
        example: "sweep w in 2..5 steps 61 equilibria plot theta vs w",
    },
    Entry {
        name: "plot",
        kind: Kind::Command,
        usage: "plot EXPR, … [vs EXPR] [aspect equal] [to \"FILE\"]   |   plot phase COORD [from A to B] [vs p] [grid]   |   plot potential COORD [from A to B] [, p_phi = P]   |   plot modes   |   plot lyapunov   |   plot poincare COORD = C [rising|falling] [EXPR vs EXPR] [energy E] [grid N] [n N]",
        summary: "Draws expressions of the last trajectory, a phase portrait (against q' or, with `vs p`, the momentum; with `grid`: the flow around it, level sets and separatrices, cyclic momenta held at `init`), the potential (the effective potential, cyclic momenta held, when there are cyclic coordinates), or the normal-mode shapes, or how the estimates of the last `lyapunov` converged. `plot poincare` overlays the sections of a grid of orbits at one energy (default: that of `init`): N × N starts (default 6) over the plotted coordinates or velocities (default: the first other coordinate's velocity against it), each with the surface coordinate's velocity solved from the energy, those where it cannot be reached skipped; each orbit's points in its own colour.",
        example: "plot theta vs t to \"theta.png\"",
    },
    Entry {
        name: "animate",
        kind: Kind::Command,
        usage: "animate \"FILE.gif\" [fps N] [duration S]",
        summary: "An animation of the last trajectory.",
        example: "animate \"run.gif\" fps 30",
    },
    Entry {
        name: "set",
        kind: Kind::Command,
        usage: "set NAME = VALUE, NAME' = VALUE, BODY.omega = (…), BODY.orientation = …",
        summary: "Changes a parameter or an initial value (a velocity with `'`); a `rotation` body's ω (body axes) or orientation (`euler_zxz`, `quaternion`, `axis_angle`) as `init` takes them, keeping the other.",
        example: "set g = 1.62, theta' = 0.1",
    },
    Entry {
        name: "export",
        kind: Kind::Command,
        usage: "export \"FILE.csv\" [EXPR, …]",
        summary: "Writes the last trajectory as CSV: t, every q and q', then the expressions asked for.",
        example: "export \"run.csv\" cos(theta)",
    },
    Entry {
        name: "print",
        kind: Kind::Command,
        usage: "print EXPR [at start | at end | at t = T | at equilibrium N]",
        summary: "An expression, simplified, and its value: at the end of the last run when there is one (it says so), else at the initial state; or at the state named. Along x (a functional), `at x = X` on the last extremal.",
        example: "print 1/2*m*x'^2 + 1/2*k*x^2 at t = 2.5",
    },
    Entry {
        name: "inertia",
        kind: Kind::Command,
        usage: "inertia SHAPE mass M [SIZES] [rotated R] [about P]   |   inertia of particles [(m, P), …] [about P]",
        summary: "An inertia tensor (also an expression: `let I = inertia …`), with the parallel-axis shift to P and the principal moments and axes. Shapes have their centre of mass at the origin and their axis along z: rod length l, hoop/disk/sphere/shell/hemisphere radius R, cylinder/cone radius R height h, cuboid sides (a, b, c), cube size a, plate sides (a, b). Needs no coordinates: it works from the first line.",
        example: "inertia cube mass 1 size 2 about (1, 1, 1)",
    },
    Entry {
        name: "principal",
        kind: Kind::Command,
        usage: "principal TENSOR",
        summary: "The principal moments (ascending) and axes of a symmetric 3×3 tensor; equal moments are named (axially symmetric, spherical top).",
        example: "principal [[2, -1, 0], [-1, 2, 0], [0, 0, 1]]",
    },
    Entry {
        name: "integral",
        kind: Kind::Command,
        usage: "integral EXPR",
        summary: "∫ EXPR dt along the last trajectory: the action (`integral L`), a travel time (`integral 1`), the work of a force.",
        example: "integral L",
    },
    // The REPL's own commands.
    Entry {
        name: ":load",
        kind: Kind::Repl(ReplCommand::Load),
        usage: ":load FILE",
        summary: "Starts afresh from a .mech file (its statements and commands run in order). On an error the session stays as it was.",
        example: ":load examples/pendulum.mech",
    },
    Entry {
        name: ":reload",
        kind: Kind::Repl(ReplCommand::Reload),
        usage: ":reload",
        summary: "Reads the file of the last `:load` again, forgetting what was typed since.",
        example: ":reload",
    },
    Entry {
        name: ":help",
        kind: Kind::Repl(ReplCommand::Help),
        usage: ":help [TOPIC]",
        summary: "This list, or the details of one statement, command or topic.",
        example: ":help simulate",
    },
    Entry {
        name: ":quit",
        kind: Kind::Repl(ReplCommand::Quit),
        usage: ":quit",
        summary: "Leaves the REPL (so does Ctrl-D on an empty line).",
        example: ":quit",
    },
    // Topics.
    Entry {
        name: "keys",
        kind: Kind::Topic,
        usage: ":help keys",
        summary: "Tab completes commands, keywords and the model's names; Up and Down recall earlier lines (kept across sessions); \
                  a line with an open `(` or ending in an operator or comma continues on the next; Ctrl-C cancels the line, \
                  or stops a running simulation; Ctrl-D on an empty line quits.",
        example: "let r = l*(sin(theta),\n        -cos(theta))",
    },
    Entry {
        name: "expressions",
        kind: Kind::Topic,
        usage: ":help expressions",
        summary: "`+ - * / ^`, vectors (a, b) and (a, b, c), components r.x r.y r.z (q.w of a quaternion), a body's top.omega top.L top.axis(k), dot, cross, |v|, \
                  sin cos tan asin acos atan atan2 sinh cosh tanh exp log sqrt abs, pi, time t, \
                  x' (a velocity) and e' (the time derivative of any expression).",
        example: "print dot((1, 2), (3, 4)) + sqrt(2)",
    },
];

/// The entry a `:help` topic names: `simulate`, `:load` or `load`, `T`/`V`.
pub fn find(topic: &str) -> Option<&'static Entry> {
    let topic = topic.trim();
    let topic = if topic == "T" || topic == "V" { "L" } else { topic };
    ENTRIES
        .iter()
        .find(|e| e.name == topic)
        .or_else(|| ENTRIES.iter().find(|e| matches!(e.kind, Kind::Repl(_)) && e.name[1..] == *topic))
}

/// The `:` command a word names: exact, or an unambiguous prefix (`:q`).
pub fn repl_command(word: &str) -> Option<ReplCommand> {
    let commands = || {
        ENTRIES.iter().filter_map(|e| match e.kind {
            Kind::Repl(c) => Some((e.name, c)),
            _ => None,
        })
    };
    if let Some((_, c)) = commands().find(|(name, _)| *name == word) {
        return Some(c);
    }
    let mut matching = commands().filter(|(name, _)| word.len() > 1 && name.starts_with(word));
    match (matching.next(), matching.next()) {
        (Some((_, c)), None) => Some(c),
        _ => None,
    }
}

/// The names of every `:` command, for suggestions.
pub fn repl_command_names() -> impl Iterator<Item = &'static str> {
    ENTRIES.iter().filter(|e| matches!(e.kind, Kind::Repl(_))).map(|e| e.name)
}

/// Styling for help text: headings and names in bold when colour is on.
pub struct Style {
    /// Whether to emit ANSI escapes.
    pub colour: bool,
}

impl Style {
    /// `text` in bold (or as is).
    pub fn bold(&self, text: &str) -> String {
        if self.colour { format!("\x1b[1m{text}\x1b[0m") } else { text.to_string() }
    }

    /// `text` dimmed (or as is).
    pub fn dim(&self, text: &str) -> String {
        if self.colour { format!("\x1b[2m{text}\x1b[0m") } else { text.to_string() }
    }
}

/// `:help` with no topic: every entry with its summary, grouped by kind.
pub fn overview(style: &Style) -> String {
    overview_with(style, &[], "Type `:help NAME` for the forms of one and an example.")
}

/// A group of extra lines for [`overview_with`]: a heading and (name, summary) rows.
pub type Section<'a> = (&'a str, Vec<(&'a str, &'a str)>);

/// The overview with `leading` sections before the table's own groups (the
/// command line's subcommands for `mech help`) and `footer` as the last line.
pub fn overview_with(style: &Style, leading: &[Section<'_>], footer: &str) -> String {
    let mut out = String::new();
    let groups: [(&str, fn(Kind) -> bool); 4] = [
        ("Model statements", |k| k == Kind::Statement),
        ("Commands", |k| k == Kind::Command),
        ("REPL commands", |k| matches!(k, Kind::Repl(_))),
        ("More help", |k| k == Kind::Topic),
    ];
    let leading_names = leading.iter().flat_map(|(_, rows)| rows.iter().map(|(name, _)| *name));
    let width = ENTRIES.iter().map(|e| e.name).chain(leading_names).map(|n| n.chars().count()).max().unwrap_or(0);
    let first_sentence = |summary: &'static str| summary.split(". ").next().unwrap_or(summary).trim_end_matches('.');
    let mut sections: Vec<(&str, Vec<(&str, &str)>)> = leading.to_vec();
    for (heading, wanted) in groups {
        let rows = ENTRIES.iter().filter(|e| wanted(e.kind)).map(|e| (e.name, first_sentence(e.summary))).collect();
        sections.push((heading, rows));
    }
    for (heading, rows) in sections {
        let _ = writeln!(out, "{}", style.bold(&format!("{heading}:")));
        for (name, summary) in rows {
            let _ = writeln!(out, "  {name:width$}  {summary}");
        }
    }
    let _ = writeln!(out, "{footer}");
    out
}

/// The help topics closest to an unknown `topic`, best first (at most
/// three): the table's names and `extra` ones (the command line's
/// subcommands), by edit distance or because they start with `topic`.
pub fn suggestions<'a>(topic: &str, extra: &[&'a str]) -> Vec<&'a str> {
    use crate::syntax::diagnostic::edit_distance;
    let topic = topic.trim().to_lowercase();
    if topic.is_empty() {
        return Vec::new();
    }
    let limit = (topic.chars().count() / 3).max(1);
    let mut scored: Vec<(usize, &'a str)> = ENTRIES
        .iter()
        .map(|e| e.name)
        .chain(extra.iter().copied())
        .filter_map(|name| {
            let bare = name.trim_start_matches(':').to_lowercase();
            let distance = edit_distance(&topic, &bare);
            let prefix = topic.chars().count() >= 2 && bare.starts_with(&topic);
            (distance <= limit || prefix).then_some((if prefix { 0 } else { distance }, name))
        })
        .collect();
    scored.sort();
    scored.dedup_by(|a, b| a.1 == b.1);
    scored.into_iter().take(3).map(|(_, name)| name).collect()
}

/// "`a`", "`a` or `b`", "`a`, `b` or `c`": suggestions for a hint.
pub fn or_list(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// `:help NAME`: usage, summary and example of one entry.
pub fn detail(entry: &Entry, style: &Style) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}", style.bold(entry.usage));
    let _ = writeln!(out, "  {}", entry.summary);
    let _ = writeln!(out, "{}", style.bold("example:"));
    for line in entry.example.lines() {
        let _ = writeln!(out, "  {line}");
    }
    out
}
