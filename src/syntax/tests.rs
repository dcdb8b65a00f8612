//! Tests of the syntax stage: every statement and command form, precedence,
//! layout (comments, continuation), spans, errors, rendering, and fuzzing.
//!
//! Trees are compared as compact S-expressions (see [`show`]), so each case is
//! one line of data.

use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::ast::{
    Ast, BinOp, CommandKind, Energy, Expr, ExprKind, FrameMotion, ItemKind, LinearizeAbout, Orientation, PlotKind, Stmt,
};
use super::diagnostic::{Diagnostic, Diagnostics};
use super::parse;
use super::render::{render, render_plain_location};
use super::source::{SourceId, Sources};
use super::span::Span;

// ------------------------------------------------------------------ helpers

/// Parses `text` as the file `test.mech`.
fn parse_text(text: &str) -> (Sources, SourceId, Result<Ast, Diagnostics>) {
    let mut sources = Sources::new();
    let id = sources.add("test.mech", text);
    let result = parse(&sources, id);
    (sources, id, result)
}

/// Parses `text`, which must be valid, and shows it.
fn shown(text: &str) -> String {
    match parse_text(text) {
        (_, _, Ok(ast)) => show(&ast),
        (sources, _, Err(diagnostics)) => panic!("{text:?} should parse:\n{}", render(&sources, &diagnostics, false)),
    }
}

/// Shows the expression `text` (parsed as `print text`).
fn shown_expr(text: &str) -> String {
    let statement = shown(&format!("print {text}"));
    statement.strip_prefix("(print ").and_then(|s| s.strip_suffix(')')).unwrap_or(&statement).to_string()
}

/// The errors of `text`, each as `LINE:COL-LINE:COL message`.
fn errors(text: &str) -> Vec<String> {
    let (sources, _, result) = parse_text(text);
    let Err(diagnostics) = result else { panic!("{text:?} should not parse") };
    diagnostics.0.iter().map(|d| format!("{} {}", span_text(&sources, d), d.message)).collect()
}

/// `LINE:COL-LINE:COL` of a diagnostic's span.
fn span_text(sources: &Sources, diagnostic: &Diagnostic) -> String {
    let span = diagnostic.span.expect("parser diagnostics are located");
    let (l1, c1) = sources.line_col(span.source, span.start as usize);
    let (l2, c2) = sources.line_col(span.source, span.end as usize);
    format!("{l1}:{c1}-{l2}:{c2}")
}

/// A whole AST, one statement per line.
fn show(ast: &Ast) -> String {
    ast.stmts.iter().map(show_stmt).collect::<Vec<_>>().join("\n")
}

/// A unit as ` [m s^-2]` (nothing without one).
fn show_unit(unit: Option<&super::ast::UnitExpr>) -> String {
    let Some(unit) = unit else { return String::new() };
    let factors: Vec<String> = unit
        .factors
        .iter()
        .map(|f| if f.power == 1 { f.name.name.clone() } else { format!("{}^{}", f.name.name, f.power) })
        .collect();
    format!(" [{}]", factors.join(" "))
}

/// What follows a coordinate's name: `:angle`, `:[m]` or nothing.
fn coord_suffix(angle: bool, unit: Option<&super::ast::UnitExpr>) -> String {
    match (angle, unit) {
        (true, _) => ":angle".to_string(),
        (false, Some(_)) => format!(":{}", show_unit(unit).trim_start()),
        (false, None) => String::new(),
    }
}

/// One statement as an S-expression.
fn show_stmt(stmt: &Stmt) -> String {
    let e = show_expr;
    let list = |exprs: &[Expr]| exprs.iter().map(e).collect::<Vec<_>>().join(" ");
    let assigns = |assigns: &[super::ast::Assign]| {
        let shown: Vec<_> = assigns
            .iter()
            .map(|a| {
                let unit = show_unit(a.unit.as_ref());
                let name = match &a.member {
                    Some(member) => format!("{}.{}", a.name.name, member.name),
                    None => a.name.name.clone(),
                };
                format!("({} {name} {}{unit})", if a.velocity { "='" } else { "=" }, e(&a.value))
            })
            .collect();
        shown.join(" ")
    };
    let opt = |key: &str, value: &Option<Expr>| value.as_ref().map_or(String::new(), |v| format!(" {key}={}", e(v)));
    match stmt {
        Stmt::Item(item) => match &item.kind {
            ItemKind::Param(defs) => {
                let defs: Vec<_> = defs
                    .iter()
                    .map(|d| format!("(= {} {}{})", d.name.name, e(&d.value), show_unit(d.unit.as_ref())))
                    .collect();
                format!("(param {})", defs.join(" "))
            }
            ItemKind::Coord(defs) => {
                let defs: Vec<_> =
                    defs.iter().map(|d| format!("{}{}", d.name.name, coord_suffix(d.angle, d.unit.as_ref()))).collect();
                format!("(coord {})", defs.join(" "))
            }
            ItemKind::Let { name, value } => format!("(let {} {})", name.name, e(value)),
            ItemKind::Fn { name, params, body } => {
                let params: Vec<_> = params.iter().map(|p| p.name.as_str()).collect();
                format!("(fn {} ({}) {})", name.name, params.join(" "), e(body))
            }
            ItemKind::Use(path) => format!("(use {:?})", path.value),
            ItemKind::Energy { which, value, .. } => {
                let which = match which {
                    Energy::Kinetic => "T",
                    Energy::Potential => "V",
                    Energy::Lagrangian => "L",
                };
                format!("({which} {})", e(value))
            }
            ItemKind::Particle { name, mass, position, frame } => {
                let frame = frame.as_ref().map_or_else(String::new, |f| format!(" (in {})", f.name));
                format!("(particle {} {} {}{frame})", name.name, e(mass), e(position))
            }
            ItemKind::Gravity { field, frame } => {
                let frame = frame.as_ref().map_or_else(String::new, |f| format!(" (in {})", f.name));
                format!("(gravity {}{frame})", e(field))
            }
            ItemKind::Frame { name, motion } => match motion {
                FrameMotion::Rotating { rate, axis, at } => {
                    let at = at.as_ref().map_or_else(String::new, |p| format!(" (at {})", e(p)));
                    format!("(frame {} (rotating {} {}{at}))", name.name, e(rate), e(axis))
                }
                FrameMotion::Accelerating(r) => format!("(frame {} (accelerating {}))", name.name, e(r)),
            },
            ItemKind::Body { name, mass, position, inertia, orientation, frame } => {
                let orientation = match orientation {
                    Orientation::Angle(a) => format!("(angle {})", e(a)),
                    Orientation::Euler(angles, None) => format!("(euler {})", list(&angles[..])),
                    Orientation::Euler(angles, Some(order)) => {
                        format!("(euler {} order={})", list(&angles[..]), order.name)
                    }
                    Orientation::Rotation(q) => format!("(rotation {})", q.name),
                };
                let frame = frame.as_ref().map_or_else(String::new, |f| format!(" (in {})", f.name));
                format!("(body {} {} {} {} {orientation}{frame})", name.name, e(mass), e(position), e(inertia))
            }
            ItemKind::Constraint { name, lhs, rhs } => {
                let name = name.as_ref().map_or("_", |n| n.name.as_str());
                format!("(constraint {name} {} {})", e(lhs), e(rhs))
            }
            ItemKind::ForceOn { coord, value } => format!("(force-on {} {})", coord.name, e(value)),
            ItemKind::ForceAt { point, force } => format!("(force-at {} {})", e(point), e(force)),
            ItemKind::Dissipation(r) => format!("(dissipation {})", e(r)),
            ItemKind::Torque { body, value, from: None } => format!("(torque {} {})", body.name, e(value)),
            ItemKind::Torque { body, value, from: Some(other) } => {
                format!("(torque {} {} from {})", body.name, e(value), other.name)
            }
            ItemKind::Init(values) => format!("(init {})", assigns(values)),
            ItemKind::Input(names) => {
                format!("(input {})", names.iter().map(|n| n.name.as_str()).collect::<Vec<_>>().join(" "))
            }
            ItemKind::Along { variable, unit } => format!("(along {}{})", variable.name, show_unit(unit.as_ref())),
        },
        Stmt::Command(command) => match &command.kind {
            CommandKind::Eom => "(eom)".into(),
            CommandKind::Lagrangian => "(lagrangian)".into(),
            CommandKind::Hamiltonian => "(hamiltonian)".into(),
            CommandKind::Momenta => "(momenta)".into(),
            CommandKind::Conserved => "(conserved)".into(),
            CommandKind::Fictitious => "(fictitious)".into(),
            CommandKind::Equilibria { ranges, momenta } => {
                let mut parts: Vec<_> =
                    ranges.iter().map(|r| format!("(in {} {} {})", r.coord.name, e(&r.from), e(&r.to))).collect();
                if !momenta.is_empty() {
                    parts.push(assigns(momenta));
                }
                format!("(equilibria{})", parts.iter().map(|p| format!(" {p}")).collect::<String>())
            }
            CommandKind::Modes { number, full } => format!(
                "(modes{}{})",
                number.as_ref().map_or(String::new(), |n| format!(" {}", e(n))),
                if *full { " full" } else { "" }
            ),
            CommandKind::Linearize(LinearizeAbout::Equilibrium(n)) => {
                format!("(linearize{})", n.as_ref().map_or(String::new(), |n| format!(" {}", e(n))))
            }
            CommandKind::Linearize(LinearizeAbout::State(values)) => format!("(linearize at {})", assigns(values)),
            CommandKind::Simulate(s) => {
                let method = s.method.map_or(String::new(), |(m, _)| format!(" method={m:?}"));
                let canonical = if s.canonical { " canonical" } else { "" };
                let canonical = if s.inputs.is_empty() {
                    canonical.to_string()
                } else {
                    format!("{canonical} with {}", assigns(&s.inputs))
                };
                let until = s.until.as_ref().map_or(String::new(), |c| format!(" until={}", show_event(c)));
                format!(
                    "(simulate {}{}{method}{}{}{canonical}{until})",
                    e(&s.t_end),
                    opt("dt", &s.dt),
                    opt("rtol", &s.rtol),
                    opt("atol", &s.atol)
                )
            }
            CommandKind::Plot { kind, to } => {
                let kind = match kind {
                    PlotKind::Series { exprs, against, equal_aspect } => format!(
                        "(series {}{}{})",
                        list(exprs),
                        opt("vs", against),
                        if *equal_aspect { " aspect=equal" } else { "" }
                    ),
                    PlotKind::Phase { coord, grid, momentum, .. } => format!(
                        "(phase {}{}{})",
                        coord.name,
                        if *momentum { " vs=p" } else { "" },
                        if *grid { " grid" } else { "" }
                    ),
                    PlotKind::Potential { coord, from, to, momenta } => {
                        let held = if momenta.is_empty() { String::new() } else { format!(" {}", assigns(momenta)) };
                        format!("(potential {}{}{}{held})", coord.name, opt("from", from), opt("to", to))
                    }
                    PlotKind::Modes => "modes".into(),
                    PlotKind::Lyapunov => "lyapunov".into(),
                    PlotKind::Poincare(o) => {
                        let axes = o.axes.as_ref().map_or(String::new(), |(y, x)| format!(" ({} vs {})", e(y), e(x)));
                        format!(
                            "(poincare {}{axes}{}{}{})",
                            show_event(&o.condition),
                            opt("energy", &o.energy),
                            opt("grid", &o.grid),
                            opt("n", &o.count)
                        )
                    }
                };
                let to = to.as_ref().map_or(String::new(), |f| format!(" to={:?}", f.value));
                format!("(plot {kind}{to})")
            }
            CommandKind::Animate { file, fps, duration } => {
                format!("(animate {:?}{}{})", file.value, opt("fps", fps), opt("duration", duration))
            }
            CommandKind::Set(values) => format!("(set {})", assigns(values)),
            CommandKind::Export { file, exprs } => {
                format!("(export {:?}{})", file.value, exprs.iter().map(|x| format!(" {}", e(x))).collect::<String>())
            }
            CommandKind::Print { expr: x, .. } => format!("(print {})", e(x)),
            CommandKind::Integral(x) => format!("(integral {})", e(x)),
            CommandKind::Events(conditions) => {
                format!("(events {})", conditions.iter().map(show_event).collect::<Vec<_>>().join(" "))
            }
            CommandKind::Period(q) => {
                format!("(period{})", q.as_ref().map_or(String::new(), |q| format!(" {}", q.name)))
            }
            CommandKind::Lyapunov { t_end, spectrum } => {
                format!("(lyapunov{}{})", opt("t", t_end), if *spectrum { " spectrum" } else { "" })
            }
            CommandKind::Poincare(s) => {
                let plot = s.plot.as_ref().map_or(String::new(), |(y, x)| format!(" plot=({} vs {})", e(y), e(x)));
                let to = s.to.as_ref().map_or(String::new(), |f| format!(" to={:?}", f.value));
                format!("(poincare {}{}{plot}{to})", show_event(&s.condition), opt("n", &s.count))
            }
            CommandKind::Extremize(x) => {
                let end = |p: &super::ast::PathEnd| {
                    let values: Vec<String> = p
                        .values
                        .iter()
                        .map(|v| match &v.value {
                            Some(value) => format!("(= {} {})", v.coord.name, e(value)),
                            None => format!("(free {})", v.coord.name),
                        })
                        .collect();
                    format!("({} {} {})", p.variable.name, e(&p.at), values.join(" "))
                };
                let constraints: String = x
                    .constraints
                    .iter()
                    .map(|c| {
                        let name = c.name.as_ref().map_or(String::new(), |n| format!(" as={}", n.name));
                        format!(" (integral {} {}{name})", e(&c.integrand), e(&c.value))
                    })
                    .collect();
                format!(
                    "(extremize {} {}{constraints}{}{})",
                    end(&x.from),
                    end(&x.to),
                    opt("mesh", &x.mesh),
                    opt("tol", &x.tol)
                )
            }
            CommandKind::Sweep(sweep) => {
                let command = |c: &super::ast::Command| show_stmt(&Stmt::Command(c.clone()));
                let mut out = format!("(sweep {} {} {}", sweep.parameter.name, e(&sweep.from), e(&sweep.to));
                if let Some(steps) = &sweep.steps {
                    out.push_str(&format!(" steps={}", e(steps)));
                }
                out.push_str(&format!(" {}", command(&sweep.command)));
                if let Some(then) = &sweep.then {
                    out.push_str(&format!(" {}", command(then)));
                }
                if let Some(csv) = &sweep.csv {
                    out.push_str(&format!(" to={:?}", csv.value));
                }
                if let Some(plot) = &sweep.plot {
                    let columns: Vec<&str> = plot.columns.iter().map(|c| c.name.as_str()).collect();
                    out.push_str(&format!(" (plot {}", columns.join(" ")));
                    if let Some(x) = &plot.against {
                        out.push_str(&format!(" vs={}", x.name));
                    }
                    if let Some(to) = &plot.to {
                        out.push_str(&format!(" to={:?}", to.value));
                    }
                    out.push(')');
                }
                out + ")"
            }
            CommandKind::Inertia(inertia) => show_inertia(inertia),
            CommandKind::Principal(x) => format!("(principal {})", e(x)),
        },
    }
}

/// An event condition as an S-expression: `(= y 0 falling)`.
fn show_event(c: &super::ast::EventCondition) -> String {
    let direction = match c.direction {
        super::ast::CrossingDirection::Rising => " rising",
        super::ast::CrossingDirection::Falling => " falling",
        super::ast::CrossingDirection::Either => "",
    };
    format!("(= {} {}{direction})", show_expr(&c.expr), show_expr(&c.level))
}

/// One expression as an S-expression.
fn show_expr(expr: &Expr) -> String {
    match &expr.kind {
        ExprKind::Number { text, .. } => text.clone(),
        ExprKind::Name(name) => name.clone(),
        ExprKind::Neg(inner) => format!("(neg {})", show_expr(inner)),
        ExprKind::Binary(op, lhs, rhs) => {
            let op = match op {
                BinOp::Add => "+",
                BinOp::Sub => "-",
                BinOp::Mul => "*",
                BinOp::Div => "/",
                BinOp::Pow => "^",
            };
            format!("({op} {} {})", show_expr(lhs), show_expr(rhs))
        }
        ExprKind::Call { func, args } => {
            format!("({}{})", func.name, args.iter().map(|a| format!(" {}", show_expr(a))).collect::<String>())
        }
        ExprKind::Vector(items) => {
            format!("(vec{})", items.iter().map(|a| format!(" {}", show_expr(a))).collect::<String>())
        }
        ExprKind::Component(inner, axis) => format!("(. {} {})", show_expr(inner), format!("{axis:?}").to_lowercase()),
        ExprKind::Abs(inner) => format!("(abs {})", show_expr(inner)),
        ExprKind::Prime(inner, order) => format!("({} {})", "'".repeat(*order as usize), show_expr(inner)),
        ExprKind::Matrix(rows) => {
            let rows: Vec<String> = rows
                .iter()
                .map(|r| format!("(row{})", r.iter().map(|a| format!(" {}", show_expr(a))).collect::<String>()))
                .collect();
            format!("(matrix {})", rows.join(" "))
        }
        ExprKind::Index(inner, index) => format!("([] {} {})", show_expr(inner), show_expr(index)),
        ExprKind::Inertia(inertia) => show_inertia(inertia),
        ExprKind::BodyQuantity { body, quantity } => match quantity {
            super::ast::BodyQuantity::Omega => format!("(omega {})", body.name),
            super::ast::BodyQuantity::AngularMomentum => format!("(L {})", body.name),
            super::ast::BodyQuantity::Axis(k) => format!("(axis {} {})", body.name, show_expr(k)),
        },
    }
}

/// An `inertia` expression as an S-expression.
fn show_inertia(inertia: &super::ast::Inertia) -> String {
    let source = match &inertia.source {
        super::ast::InertiaSource::Shape { shape, mass, sizes } => {
            let sizes: String = sizes.iter().map(|(w, e)| format!(" {}={}", w.name, show_expr(e))).collect();
            format!("{} mass={}{sizes}", shape.name, show_expr(mass))
        }
        super::ast::InertiaSource::Particles(points) => {
            let points: Vec<String> =
                points.iter().map(|(m, p)| format!("({} {})", show_expr(m), show_expr(p))).collect();
            format!("particles {}", points.join(" "))
        }
    };
    let rotated = inertia.rotated.as_ref().map_or(String::new(), |r| format!(" rotated={}", show_expr(r)));
    let about = inertia.about.as_ref().map_or(String::new(), |p| format!(" about={}", show_expr(p)));
    format!("(inertia {source}{rotated}{about})")
}

/// Every expression node directly in a statement.
fn stmt_exprs(stmt: &Stmt) -> Vec<&Expr> {
    let mut out = Vec::new();
    match stmt {
        Stmt::Item(item) => match &item.kind {
            ItemKind::Param(defs) => out.extend(defs.iter().map(|d| &d.value)),
            ItemKind::Let { value, .. } | ItemKind::Energy { value, .. } | ItemKind::ForceOn { value, .. } => {
                out.push(value)
            }
            ItemKind::Fn { body, .. } => out.push(body),
            ItemKind::Particle { mass, position, .. } => out.extend([mass, position]),
            ItemKind::Gravity { field: x, .. } | ItemKind::Dissipation(x) | ItemKind::Torque { value: x, .. } => {
                out.push(x)
            }
            ItemKind::Frame { motion: FrameMotion::Rotating { rate, axis, at }, .. } => {
                out.extend([rate, axis]);
                out.extend(at);
            }
            ItemKind::Frame { motion: FrameMotion::Accelerating(r), .. } => out.push(r),
            ItemKind::Body { mass, position, inertia, orientation, .. } => {
                out.extend([mass, position, inertia]);
                match orientation {
                    Orientation::Angle(a) => out.push(a),
                    Orientation::Euler(angles, _) => out.extend(angles.iter()),
                    Orientation::Rotation(_) => {}
                }
            }
            ItemKind::Constraint { lhs, rhs, .. } => out.extend([lhs, rhs]),
            ItemKind::ForceAt { point, force } => out.extend([point, force]),
            ItemKind::Init(values) => out.extend(values.iter().map(|a| &a.value)),
            ItemKind::Coord(defs) => {
                out.extend(defs.iter().filter_map(|d| d.domain.as_ref()).flat_map(|d| d.lo.iter().chain(&d.hi)))
            }
            ItemKind::Use(_) | ItemKind::Input(_) | ItemKind::Along { .. } => {}
        },
        Stmt::Command(command) => match &command.kind {
            CommandKind::Print { expr: x, .. } => out.push(x),
            CommandKind::Integral(x) | CommandKind::Principal(x) => out.push(x),
            CommandKind::Inertia(inertia) => out.extend(inertia.exprs()),
            CommandKind::Plot { kind: PlotKind::Series { exprs, against, .. }, .. } => {
                out.extend(exprs.iter().chain(against.iter()))
            }
            CommandKind::Set(values) => out.extend(values.iter().map(|a| &a.value)),
            CommandKind::Simulate(s) => {
                out.extend([Some(&s.t_end), s.dt.as_ref(), s.rtol.as_ref()].into_iter().flatten())
            }
            _ => {}
        },
    }
    out
}

/// A model using every statement and command form, for span and fuzz tests.
const CORPUS: &str = r#"# A double pendulum and friends.
param m = 1, l = 2.5, g = 9.81   # constants
coord theta: angle, x, θ: angle
let r = l*(sin(theta), -cos(theta))
fn polar(r, phi) = r*(cos(phi), sin(phi))
use "stdlib/bodies"
T = 1/2*m*|r'|^2 +
    1/2*x'^2
V = -m*g*r.y + 1/2*(x -
    1)^2
particle bob mass m at r
gravity (0, -g)
body rod mass m at (x, 0) inertia m*l^2/12 angle θ
body top mass m at (0, 0, x) inertia (1, 2, 3) euler (theta, θ, x)
constraint rod: x^2 + θ^2 = l^2
constraint x' = l*θ'
force on theta -0.1*theta'
force at r (0, -2*r.y')
dissipation 1/2*0.3*x'^2
init theta = pi/4, theta' = 0,
     x = 1e-3
input u
eom
lagrangian
hamiltonian
momenta
conserved
equilibria x in -5..5, θ in 0..2
equilibria p_phi = 2
modes 2
modes 1 full
linearize 2
linearize at theta = 0.1, x' = 2
simulate 10 dt 0.01 method dop853 rtol 1e-9 atol 1e-9 canonical
plot theta, x'' vs t to "out.png"
plot phase theta grid
plot potential x from 0 to 3 to "v.png"
plot modes
animate "f.gif" fps 30 duration 5
set g = 1.62, theta' = 0
export "run.csv" theta, |r|
print (sin(theta)^2 + cos(theta)^2)'
"#;

// ------------------------------------------------------------- statements

#[test]
fn statement_forms() {
    let cases = [
        ("param m = 1, l = 2.5, g = 9.81", "(param (= m 1) (= l 2.5) (= g 9.81))"),
        ("param g = pi^2", "(param (= g (^ pi 2)))"),
        ("coord theta: angle, x", "(coord theta:angle x)"),
        ("coord x", "(coord x)"),
        ("param m = 2 kg, g = 9.81 m/s^2, k = 40 N/m", "(param (= m 2 [kg]) (= g 9.81 [m s^-2]) (= k 40 [N m^-1]))"),
        ("param c = 1 (kg*m)/s^2, e = 3 N·m", "(param (= c 1 [kg m s^-2]) (= e 3 [N m]))"),
        ("param r = 2*l cm", "(param (= r (* 2 l) [cm]))"),
        ("coord x: m, theta: angle, phi: deg in 0..90", "(coord x:[m] theta:angle phi:[deg])"),
        ("along x: cm", "(along x [cm])"),
        ("along s", "(along s)"),
        ("init x = 30 cm, x' = 0.5 m/s, theta = 0.3", "(init (= x 30 [cm]) (=' x 0.5 [m s^-1]) (= theta 0.3))"),
        ("set g = 1.62 m/s^2", "(set (= g 1.62 [m s^-2]))"),
        ("let r = l*(sin(theta), -cos(theta))", "(let r (* l (vec (sin theta) (neg (cos theta)))))"),
        ("let phi = omega*t", "(let phi (* omega t))"),
        ("fn polar(r, phi) = r*(cos(phi), sin(phi))", "(fn polar (r phi) (* r (vec (cos phi) (sin phi))))"),
        ("fn one() = 1", "(fn one () 1)"),
        ("use \"stdlib/bodies\"", "(use \"stdlib/bodies\")"),
        ("T = 1/2*m*|r'|^2", "(T (* (* (/ 1 2) m) (^ (abs (' r)) 2)))"),
        ("V = 1/2*k*x^2", "(V (* (* (/ 1 2) k) (^ x 2)))"),
        ("L = T - V", "(L (- T V))"),
        ("particle bob mass m at r", "(particle bob m r)"),
        ("particle p mass m1 + m2 at (x, y)", "(particle p (+ m1 m2) (vec x y))"),
        ("gravity (0, -g)", "(gravity (vec 0 (neg g)))"),
        ("body rod mass M at c inertia I angle phi", "(body rod M c I (angle phi))"),
        (
            "body top mass M at c inertia (I1, I2, I3) euler (phi, theta, psi)",
            "(body top M c (vec I1 I2 I3) (euler phi theta psi))",
        ),
        ("constraint rod: x^2 + y^2 = l^2", "(constraint rod (+ (^ x 2) (^ y 2)) (^ l 2))"),
        ("constraint x' = a*phi'", "(constraint _ (' x) (* a (' phi)))"),
        ("constraint roll: x' = a*phi'", "(constraint roll (' x) (* a (' phi)))"),
        ("force on theta -b*theta'", "(force-on theta (* (neg b) (' theta)))"),
        ("force at r (0, -k*r.y')", "(force-at r (vec 0 (* (neg k) (' (. r y)))))"),
        ("dissipation 1/2*c*x'^2", "(dissipation (* (* (/ 1 2) c) (^ (' x) 2)))"),
        ("init theta = 0.3, theta' = 0", "(init (= theta 0.3) (=' theta 0))"),
        ("init theta = pi/4", "(init (= theta (/ pi 4)))"),
        ("body top mass M at c inertia I rotation q", "(body top M c I (rotation q))"),
        ("body top mass M at c inertia I rotation q in spin", "(body top M c I (rotation q) (in spin))"),
        (
            "init top.omega = (0, 0, 200), top.orientation = euler_zxz(0, 0.1, 0)",
            "(init (= top.omega (vec 0 0 200)) (= top.orientation (euler_zxz 0 0.1 0)))",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(shown(text), expected, "{text}");
    }
}

#[test]
fn command_forms() {
    let cases = [
        ("eom", "(eom)"),
        ("lagrangian", "(lagrangian)"),
        ("hamiltonian", "(hamiltonian)"),
        ("momenta", "(momenta)"),
        ("conserved", "(conserved)"),
        ("equilibria", "(equilibria)"),
        ("equilibria x in -5..5, y in 0..2", "(equilibria (in x (neg 5) 5) (in y 0 2))"),
        ("equilibria x in 0.5..1.5", "(equilibria (in x 0.5 1.5))"),
        ("equilibria p_phi = 2", "(equilibria (= p_phi 2))"),
        ("equilibria r in 0..a, p_phi = 2", "(equilibria (in r 0 a) (= p_phi 2))"),
        ("modes", "(modes)"),
        ("modes 2", "(modes 2)"),
        ("modes full", "(modes full)"),
        ("input u", "(input u)"),
        ("input u, v2", "(input u v2)"),
        ("simulate 10 with u = sin(t), v = 0", "(simulate 10 with (= u (sin t)) (= v 0))"),
        ("modes 2 full", "(modes 2 full)"),
        ("modes fullness", "(modes fullness)"),
        ("linearize", "(linearize)"),
        ("linearize 3", "(linearize 3)"),
        ("linearize at theta = 0.1, phi' = 2*w", "(linearize at (= theta 0.1) (=' phi (* 2 w)))"),
        ("simulate 10", "(simulate 10)"),
        (
            "simulate 10 dt 0.01 method dop853 rtol 1e-9 atol 1e-9 canonical",
            "(simulate 10 dt=0.01 method=Dop853 rtol=1e-9 atol=1e-9 canonical)",
        ),
        ("simulate 2*pi canonical method gauss4 dt 0.1", "(simulate (* 2 pi) dt=0.1 method=Gauss4 canonical)"),
        ("simulate 1 method rk45", "(simulate 1 method=Rk45)"),
        ("simulate 1 method rk4", "(simulate 1 method=Rk4)"),
        ("simulate 1 method verlet", "(simulate 1 method=Verlet)"),
        ("simulate 100 until y = 0", "(simulate 100 until=(= y 0))"),
        ("simulate 100 until y = 0 falling dt 0.1", "(simulate 100 dt=0.1 until=(= y 0 falling))"),
        (
            "simulate 5 rtol 1e-12 until r.x' = -1 rising",
            "(simulate 5 rtol=1e-12 until=(= (' (. r x)) (neg 1) rising))",
        ),
        ("events y = 0", "(events (= y 0))"),
        ("events x' = 0 falling, y = h rising", "(events (= (' x) 0 falling) (= y h rising))"),
        ("period", "(period)"),
        ("period theta", "(period theta)"),
        ("poincare x = 0 rising", "(poincare (= x 0 rising))"),
        ("lyapunov", "(lyapunov)"),
        ("plot lyapunov to \"l.png\"", "(plot lyapunov to=\"l.png\")"),
        ("lyapunov 500", "(lyapunov t=500)"),
        ("lyapunov spectrum", "(lyapunov spectrum)"),
        ("lyapunov 2*T0 spectrum", "(lyapunov t=(* 2 T0) spectrum)"),
        ("poincare x = 0 n 300", "(poincare (= x 0) n=300)"),
        (
            "poincare q2 = 0 rising n 500 plot q1 vs q1' to \"p.png\"",
            "(poincare (= q2 0 rising) n=500 plot=(q1 vs (' q1)) to=\"p.png\")",
        ),
        ("poincare x = 0 to \"p.csv\" n 2*k", "(poincare (= x 0) n=(* 2 k) to=\"p.csv\")"),
        ("plot poincare x = 0", "(plot (poincare (= x 0)))"),
        (
            "plot poincare x = 0 rising y' vs y energy 1/12 grid 6 n 200 to \"h.png\"",
            "(plot (poincare (= x 0 rising) ((' y) vs y) energy=(/ 1 12) grid=6 n=200) to=\"h.png\")",
        ),
        ("plot poincare x = 0 n 5 grid 2 y vs y'", "(plot (poincare (= x 0) (y vs (' y)) grid=2 n=5))"),
        ("plot poincare", "(plot (series poincare))"),
        ("sweep w in 0..10 equilibria", "(sweep w 0 10 (equilibria))"),
        (
            "sweep w in 0..10 steps 200 equilibria theta in -1..1 plot theta vs w to \"b.png\"",
            "(sweep w 0 10 steps=200 (equilibria (in theta (neg 1) 1)) (plot theta vs=w to=\"b.png\"))",
        ),
        ("sweep E in 0.01..0.2 steps 50 simulate 100 period", "(sweep E 0.01 0.2 steps=50 (simulate 100) (period))"),
        ("sweep k in 1..2 modes to \"m.csv\"", "(sweep k 1 2 (modes) to=\"m.csv\")"),
        ("sweep k in 1..2 modes 2 plot omega_1", "(sweep k 1 2 (modes 2) (plot omega_1))"),
        ("plot theta", "(plot (series theta))"),
        ("plot theta, x vs t to \"out.png\"", "(plot (series theta x vs=t) to=\"out.png\")"),
        ("plot x'' vs x", "(plot (series ('' x) vs=x))"),
        ("plot theta to \"a.svg\"", "(plot (series theta) to=\"a.svg\")"),
        ("plot phase theta", "(plot (phase theta))"),
        ("plot theta2 vs theta1 aspect equal", "(plot (series theta2 vs=theta1 aspect=equal))"),
        ("plot phase theta grid to \"p.png\"", "(plot (phase theta grid) to=\"p.png\")"),
        ("plot phase r from 0.5 to 3 vs p grid", "(plot (phase r vs=p grid))"),
        ("plot potential r", "(plot (potential r))"),
        ("plot potential r from 0 to 3", "(plot (potential r from=0 to=3))"),
        ("plot potential r from 0 to 3 to \"f.png\"", "(plot (potential r from=0 to=3) to=\"f.png\")"),
        ("plot potential r to \"f.png\"", "(plot (potential r) to=\"f.png\")"),
        ("plot potential r, p_phi = 2", "(plot (potential r (= p_phi 2)))"),
        (
            "plot potential r from 0.2 to 5, p_phi = 2*a, p_psi = 0 to \"f.png\"",
            "(plot (potential r from=0.2 to=5 (= p_phi (* 2 a)) (= p_psi 0)) to=\"f.png\")",
        ),
        ("plot modes", "(plot modes)"),
        ("plot modes to \"m.png\"", "(plot modes to=\"m.png\")"),
        ("animate \"f.gif\"", "(animate \"f.gif\")"),
        ("animate \"f.gif\" fps 30 duration 5", "(animate \"f.gif\" fps=30 duration=5)"),
        ("animate \"f.gif\" duration 5 fps 30", "(animate \"f.gif\" fps=30 duration=5)"),
        ("set g = 1.62", "(set (= g 1.62))"),
        ("set g = 1.62, theta' = 0", "(set (= g 1.62) (=' theta 0))"),
        ("export \"run.csv\"", "(export \"run.csv\")"),
        ("export \"run.csv\" e1, e2", "(export \"run.csv\" e1 e2)"),
        ("print |v|", "(print (abs v))"),
    ];
    for (text, expected) in cases {
        assert_eq!(shown(text), expected, "{text}");
    }
}

#[test]
fn contextual_words_are_not_swallowed() {
    let cases = [
        ("param at = 1, mass = 2, to = 3", "(param (= at 1) (= mass 2) (= to 3))"),
        ("particle p mass mass at at", "(particle p mass at)"),
        ("simulate dt dt dt", "(simulate dt dt=dt)"),
        ("plot to vs vs to \"f.png\"", "(plot (series to vs=vs) to=\"f.png\")"),
        ("plot potential r from from to to to \"f\"", "(plot (potential r from=from to=to) to=\"f\")"),
    ];
    for (text, expected) in cases {
        assert_eq!(shown(text), expected, "{text}");
    }
}

// ------------------------------------------------------------ expressions

#[test]
fn matrices_indices_and_inertia() {
    let cases = [
        ("[[a, b], [c, d]]", "(matrix (row a b) (row c d))"),
        ("[[1, -F], [-F, 2]] * (1, 0)", "(* (matrix (row 1 (neg F)) (row (neg F) 2)) (vec 1 0))"),
        ("I[1][2]", "([] ([] I 1) 2)"),
        ("I[1]'", "(' ([] I 1))"),
        ("2*I[k+1]^2", "(* 2 (^ ([] I (+ k 1)) 2))"),
        ("inertia cube mass M size a", "(inertia cube mass=M size=a)"),
        (
            "inertia cube mass M size a about (a/2, a/2, a/2)",
            "(inertia cube mass=M size=a about=(vec (/ a 2) (/ a 2) (/ a 2)))",
        ),
        (
            "inertia cylinder mass m radius r height h rotated R about p",
            "(inertia cylinder mass=m radius=r height=h rotated=R about=p)",
        ),
        ("inertia of particles [(m, (0, 0)), (2*m, (a, 0))]", "(inertia particles (m (vec 0 0)) ((* 2 m) (vec a 0)))"),
        ("(inertia rod mass m length l) + J", "(+ (inertia rod mass=m length=l) J)"),
        ("inertia rod mass m length l + J", "(inertia rod mass=m length=(+ l J))"),
        ("inertia*2", "(* inertia 2)"),
    ];
    for (text, expected) in cases {
        assert_eq!(shown_expr(text), expected, "{text}");
    }
    assert_eq!(shown("principal I"), "(principal I)");
    assert_eq!(shown("torque on top (0, 0, tau)"), "(torque top (vec 0 0 tau))");
    assert_eq!(shown("torque on rotor k*(a - b) from stator"), "(torque rotor (* k (- a b)) from stator)");
    assert_eq!(
        shown("set top.omega = (0, 0, 3), g = 1, top.orientation = euler_zxz(0, 0.1, 0)"),
        "(set (= top.omega (vec 0 0 3)) (= g 1) (= top.orientation (euler_zxz 0 0.1 0)))"
    );
    assert_eq!(
        shown("body b mass m at c inertia (1, 2, 3) euler (p, q, s) order xyz"),
        "(body b m c (vec 1 2 3) (euler p q s order=xyz))"
    );
    assert_eq!(shown("inertia sphere mass M radius R"), "(inertia sphere mass=M radius=R)");
    assert_eq!(
        shown("body b mass m at c inertia inertia disk mass m radius r euler (p, q, s)"),
        "(body b m c (inertia disk mass=m radius=r) (euler p q s))"
    );
    let multi = shown("let I = [\n  [1, 0],\n  [0, 1]\n]");
    assert_eq!(multi, "(let I (matrix (row 1 0) (row 0 1)))");
}

#[test]
fn bad_matrices_and_inertia_are_located() {
    let cases = [
        ("let I = [[1, 2], [3]]", "1:18-1:21 this row has 1 entries, the first row has 2"),
        ("let I = inertia cube mass M size a about p about q", "1:44-1:51 `about` is given twice"),
        ("let I = [1, 2]", "1:10-1:11 expected `[`, found `1`"),
    ];
    for (text, expected) in cases {
        assert_eq!(errors(text), [expected], "{text:?}");
    }
}

#[test]
fn precedence_and_associativity() {
    let cases = [
        ("-x^2", "(neg (^ x 2))"),
        ("a^b^c", "(^ a (^ b c))"),
        ("2^-x", "(^ 2 (neg x))"),
        ("2^-x^2", "(^ 2 (neg (^ x 2)))"),
        ("-2^-x^2", "(neg (^ 2 (neg (^ x 2))))"),
        ("a-b-c", "(- (- a b) c)"),
        ("a/b*c", "(* (/ a b) c)"),
        ("a+b*c", "(+ a (* b c))"),
        ("a*b^c", "(* a (^ b c))"),
        ("a - -b", "(- a (neg b))"),
        ("a*-b", "(* a (neg b))"),
        ("--x", "(neg (neg x))"),
        ("(a+b)*c", "(* (+ a b) c)"),
        ("(a)", "a"),
        ("((a))", "a"),
        ("(a, b)", "(vec a b)"),
        ("(a,b,c)", "(vec a b c)"),
        ("-(a, b)", "(neg (vec a b))"),
        ("r.x", "(. r x)"),
        ("r.y'", "(' (. r y))"),
        ("r2.x'", "(' (. r2 x))"),
        ("r'.x", "(. (' r) x)"),
        ("q.w'", "(' (. q w))"),
        ("top.omega", "(omega top)"),
        ("top.L.z", "(. (L top) z)"),
        ("top.axis(3)", "(axis top 3)"),
        ("top.axis(k + 1)'", "(' (axis top (+ k 1)))"),
        ("x'", "(' x)"),
        ("x''", "('' x)"),
        ("x'^2", "(^ (' x) 2)"),
        ("(a+b)'", "(' (+ a b))"),
        ("|v|", "(abs v)"),
        ("|v|'", "(' (abs v))"),
        ("|a| + |b|", "(+ (abs a) (abs b))"),
        ("||a| - |b||", "(abs (- (abs a) (abs b)))"),
        ("|-x|^2", "(^ (abs (neg x)) 2)"),
        ("f(a, b)", "(f a b)"),
        ("atan2(y, x)", "(atan2 y x)"),
        ("dot(u, cross(v, w))", "(dot u (cross v w))"),
        ("sin(x)^2", "(^ (sin x) 2)"),
        ("θ + φ*ω'", "(+ θ (* φ (' ω)))"),
        ("_x1", "_x1"),
        ("6.674e-11", "6.674e-11"),
        ("1E+3", "1E+3"),
        ("2*pi*t", "(* (* 2 pi) t)"),
    ];
    for (text, expected) in cases {
        assert_eq!(shown_expr(text), expected, "{text}");
    }
}

#[test]
fn numbers_keep_their_text_and_value() {
    let (_, _, result) = parse_text("print 6.674e-11");
    let ast = result.expect("parses");
    let Stmt::Command(command) = &ast.stmts[0] else { panic!("a command") };
    let CommandKind::Print { expr, .. } = &command.kind else { panic!("print") };
    assert_eq!(expr.kind, ExprKind::Number { text: "6.674e-11".into(), value: 6.674e-11 });
    assert_eq!(shown("equilibria x in -5..5"), "(equilibria (in x (neg 5) 5))");
    assert_eq!(shown("print 1e-999"), "(print 1e-999)");
}

#[test]
fn spans_are_exact_source_text() {
    let (sources, id, result) = parse_text(CORPUS);
    let ast = result.expect("the corpus parses");
    let text = &sources.get(id).text;
    let mut checked = 0;
    for stmt in &ast.stmts {
        let mut pending = stmt_exprs(stmt);
        while let Some(expr) = pending.pop() {
            let written = &text[expr.span.range()];
            assert_eq!(written, written.trim(), "span of {} has surrounding whitespace", show_expr(expr));
            let again = shown_expr(written);
            assert_eq!(again, show_expr(expr), "span text {written:?} does not reparse to its node");
            pending.extend(expr.children());
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} nodes checked");
    let first = &ast.stmts[0];
    let Stmt::Item(item) = first else { panic!("param is an item") };
    assert_eq!(&text[item.span.range()], "param m = 1, l = 2.5, g = 9.81");
}

#[test]
fn ident_string_and_target_spans() {
    let text = "T = x\nuse \"a b\"\nlet θ = 1";
    let (sources, _, result) = parse_text(text);
    let ast = result.expect("parses");
    let Stmt::Item(item) = &ast.stmts[0] else { panic!() };
    let ItemKind::Energy { target_span, .. } = &item.kind else { panic!() };
    assert_eq!(&text[target_span.range()], "T");
    let Stmt::Item(item) = &ast.stmts[1] else { panic!() };
    let ItemKind::Use(path) = &item.kind else { panic!() };
    assert_eq!((&text[path.span.range()], path.value.as_str()), ("\"a b\"", "a b"));
    let Stmt::Item(item) = &ast.stmts[2] else { panic!() };
    let ItemKind::Let { name, .. } = &item.kind else { panic!() };
    assert_eq!(&text[name.span.range()], "θ");
    assert_eq!(render_plain_location(&sources, name.span), "test.mech:3:5");
}

// ----------------------------------------------------------------- layout

#[test]
fn layout_comments_and_continuation() {
    let cases = [
        ("", ""),
        ("\n\n   \n", ""),
        ("# only a comment\n  # another", ""),
        ("eom # trailing comment", "(eom)"),
        ("eom\r\nmodes\r\n", "(eom)\n(modes)"),
        ("\u{feff}eom\n", "(eom)"),
        ("let r = (a,\n  b)", "(let r (vec a b))"),
        ("let r = (a, # first\n  # a comment line\n\n  b)", "(let r (vec a b))"),
        ("let s = a +\n  b", "(let s (+ a b))"),
        ("let s = a -   # minus\n  b", "(let s (- a b))"),
        ("let s = a *\n\n b", "(let s (* a b))"),
        ("let s = a ^\n b", "(let s (^ a b))"),
        ("let s = a /\n b", "(let s (/ a b))"),
        ("param a = 1,\n  b = 2", "(param (= a 1) (= b 2))"),
        ("plot theta,\n x", "(plot (series theta x))"),
        ("let f = sin(\n x)", "(let f (sin x))"),
        ("let s = a\nlet u = b", "(let s a)\n(let u b)"),
        ("use \"#not a comment\"", "(use \"#not a comment\")"),
        ("use \"(\"\neom", "(use \"(\")\n(eom)"),
    ];
    for (text, expected) in cases {
        assert_eq!(shown(text), expected, "{text:?}");
    }
}

#[test]
fn bars_do_not_continue_a_line() {
    assert_eq!(
        errors("let n = |v\n| + 1"),
        ["1:11-1:11 expected an operator or `|` after `v`", "2:1-2:2 expected a statement or a command, found `|`"]
    );
}

#[test]
fn a_keyword_line_ends_an_unclosed_bracket_or_operator() {
    assert_eq!(errors("let r = (a,\nlet s = 1"), ["1:9-1:10 unclosed `(`"]);
    assert_eq!(errors("let r = a +\nprint r"), ["1:12-1:12 expected an expression after `+`"]);
}

// ----------------------------------------------------------------- errors

#[test]
fn every_bad_statement_gets_its_own_error() {
    let text = "param m =\ncoord x\nlet = 3\neom\nsimulate\nplot x vs";
    assert_eq!(
        errors(text),
        [
            "1:10-1:10 expected an expression after `=`",
            "3:5-3:6 expected a name, found `=`",
            "5:9-5:9 expected an expression after `simulate`",
            "6:10-6:10 expected an expression after `vs`",
        ]
    );
}

#[test]
fn error_messages_and_spans() {
    let cases = [
        ("let y = x +", "1:12-1:12 expected an expression after `+`"),
        ("x = 3", "1:1-1:2 expected a statement or a command, found `x`"),
        ("paramm m = 1", "1:1-1:7 expected a statement or a command, found `paramm`"),
        ("particle bob mas m at r", "1:14-1:17 expected `mass`, found `mas`"),
        ("let r = (1, 2", "1:9-1:10 unclosed `(`"),
        ("let q = 1)", "1:10-1:11 unmatched `)`"),
        ("use \"abc", "1:5-1:6 unclosed string"),
        ("use abc", "1:5-1:8 expected a string in double quotes, found `abc`"),
        ("simulate 10 method rk5", "1:20-1:23 unknown integrator `rk5`"),
        ("simulate 10 dt 1 dt 2", "1:18-1:22 `dt` is given twice"),
        ("animate \"a.gif\" fps 1 fps 2", "1:23-1:28 `fps` is given twice"),
        ("let y = 2x", "1:10-1:11 expected an operator or end of line, found `x`"),
        ("let z = .5", "1:9-1:10 expected an expression, found `.`"),
        ("coord x: m/", "1:12-1:12 expected a unit after `/`"),
        ("param m = 2 kg^99", "1:13-1:18 the power of this unit is too large"),
        ("let w = 1e999", "1:9-1:14 number `1e999` is too large"),
        ("let v = r.q", "1:10-1:12 unknown component `.q`"),
        ("let v = x'''", "1:10-1:13 too many primes: 3 time derivatives"),
        ("let a = (1, 2, 3, 4)", "1:9-1:21 a vector has 2 or 3 components, found 4"),
        ("plot phase", "1:11-1:11 expected a name after `phase`"),
        ("eom x", "1:5-1:6 expected end of line, found `x`"),
        ("fn f x = 1", "1:6-1:7 expected `(`, found `x`"),
        ("body b mass m at c inertia I", "1:29-1:29 expected an operator, `angle`, `euler` or `rotation` after `I`"),
        ("body b mass m at c inertia I euler (a, b)", "1:41-1:42 expected an operator or `,`, found `)`"),
        ("init x'' = 0", "1:8-1:9 expected `=`, found `'`"),
        ("let r = x '", "1:11-1:12 expected an operator or end of line, found `'`"),
        ("let r = r .x", "1:11-1:12 expected an operator or end of line, found `.`"),
        ("print \u{c}", "1:7-1:8 expected an expression, found `\\u{c}`"),
        ("print \u{a0}x", "1:7-1:8 expected an expression, found `\\u{a0}`"),
        ("equilibria x in 0...5", "1:20-1:21 expected an expression, found `.`"),
        ("simulate 1 method", "1:18-1:18 expected a name after `method`"),
        ("plot potential r from 0 to \"f.png\"", "1:28-1:35 expected an expression, found a string"),
    ];
    for (text, expected) in cases {
        assert_eq!(errors(text), [expected], "{text:?}");
    }
}

#[test]
fn errors_carry_hints() {
    let cases = [
        ("x = 3", "to define `x`, write `let x = …` or `param x = …`"),
        ("paramm m = 1", "did you mean `param`?"),
        ("particle bob mas m at r", "did you mean `mass`?"),
        ("let y = 2x", "there is no implicit multiplication: write `*` between factors"),
        ("let z = .5", "write a digit before the point: `0.5`, not `.5`"),
        ("simulate 10 method rk5", "the methods are `dop853`, `rk45`, `rk4`, `verlet`, `gauss4` and `taylor`"),
        ("param L = 1", "`L` is the Lagrangian; choose another name"),
        ("let r = (1, 2", "add the missing `)`"),
        ("print f (x)", "to call `f`, write `(` right after the name"),
        (
            "force at r -(0, 1)",
            "`force at` reads a point, then a force; a force that starts with `-` needs parentheses",
        ),
    ];
    for (text, hint) in cases {
        let (_, _, result) = parse_text(text);
        let diagnostics = result.expect_err("does not parse");
        assert!(diagnostics.0[0].hints.iter().any(|h| h == hint), "{text:?}: {:?}", diagnostics.0[0].hints);
    }
}

#[test]
fn reserved_names_cannot_be_defined() {
    let cases = [
        ("param L = 1", "1:7-1:8 `L` is a reserved name"),
        ("coord t", "1:7-1:8 `t` is a reserved name"),
        ("let pi = 3", "1:5-1:7 `pi` is a reserved name"),
        ("fn f(T) = T", "1:6-1:7 `T` is a reserved name"),
        ("fn V(x) = x", "1:4-1:5 `V` is a reserved name"),
        ("particle plot mass m at r", "1:10-1:14 `plot` is a reserved name"),
        ("body let mass m at r inertia 1 angle a", "1:6-1:9 `let` is a reserved name"),
        ("constraint eom: x = 1", "1:12-1:15 `eom` is a reserved name"),
    ];
    for (text, expected) in cases {
        assert_eq!(errors(text), [expected], "{text:?}");
    }
    assert_eq!(shown("let V1 = T + V + L + pi + t"), "(let V1 (+ (+ (+ (+ T V) L) pi) t))");
}

#[test]
fn absurd_nesting_is_rejected_quickly_without_overflow() {
    let n = 100_000;
    let cases = [
        ("(".repeat(n), "1:9-1:10 unclosed `(`"),
        (format!("{}x{}", "(".repeat(n), ")".repeat(n)), "1:265-1:266 expression is nested too deeply"),
        (format!("{}x", "-".repeat(n)), "1:265-1:266 expression is nested too deeply"),
        ("|".repeat(n), "1:265-1:266 expression is nested too deeply"),
        (format!("{}x{}", "|(".repeat(n), ")|".repeat(n)), "1:265-1:266 expression is nested too deeply"),
        (format!("{}1", "1+".repeat(n)), "1:9-1:2058 expression is nested too deeply"),
        (format!("x{}", ".x".repeat(n)), "1:9-1:2058 expression is nested too deeply"),
    ];
    for (body, expected) in cases {
        let start = Instant::now();
        let found = errors(&format!("let a = {body}"));
        assert_eq!(found, [expected]);
        assert!(start.elapsed() < Duration::from_secs(5), "took {:?}", start.elapsed());
    }
    let power = errors(&format!("let a = {}2", "x^".repeat(n)));
    assert!(power[0].ends_with("expression is nested too deeply"), "{power:?}");
}

#[test]
fn nesting_up_to_the_limit_parses() {
    let deep = format!("print {}x{}", "(".repeat(256), ")".repeat(256));
    assert_eq!(shown(&deep), "(print x)");
    // Parsing runs on its own big stack, so even a tiny caller stack is enough.
    let mixed = format!("print {}x{}", "|f((".repeat(85), "))|".repeat(85));
    let on_small_stack = std::thread::Builder::new().stack_size(64 << 10).spawn(move || parse_text(&mixed).2.is_ok());
    assert!(on_small_stack.expect("spawns").join().expect("no panic"));
    let calls = format!("print {}x{}", "f(".repeat(200), ")".repeat(200));
    assert!(shown(&calls).starts_with("(print (f (f"));
    let bars = format!("print {}x{}", "|".repeat(200), "|".repeat(200));
    assert!(shown(&bars).starts_with("(print (abs (abs"));
    let minuses = format!("print {}x", "- ".repeat(256));
    assert!(shown(&minuses).starts_with("(print (neg (neg"));
    let sum = format!("print {}1", "1+".repeat(1000));
    assert!(shown(&sum).starts_with("(print (+ (+"));
}

// -------------------------------------------------------------- rendering

#[test]
fn render_shows_location_underline_labels_and_hints() {
    let (sources, _, result) = parse_text("param m = 1\nsimulate 10 dt 1 dt 2\n");
    let diagnostics = result.expect_err("does not parse");
    let plain = render(&sources, &diagnostics, false);
    assert!(plain.starts_with("error: `dt` is given twice\n"), "{plain}");
    assert!(plain.contains("test.mech:2:18"), "{plain}");
    assert!(plain.contains("simulate 10 dt 1 dt 2"), "{plain}");
    assert!(plain.contains("first given here"), "{plain}");
    assert!(plain.contains('─') && plain.contains('┬'), "no underline: {plain}");
    assert!(plain.contains("\nhint: give each option at most once\n"), "{plain}");
    assert!(!plain.contains('\u{1b}'), "colour escapes without colour: {plain:?}");
    assert!(render(&sources, &diagnostics, true).contains('\u{1b}'));
}

#[test]
fn render_columns_count_characters() {
    let (sources, _, result) = parse_text("let θφ = 1 +\n");
    let diagnostics = result.expect_err("does not parse");
    let plain = render(&sources, &diagnostics, false);
    let span = diagnostics.0[0].span.expect("located");
    assert_eq!(render_plain_location(&sources, span), "test.mech:1:13");
    assert!(plain.contains("test.mech:1:13"), "{plain}");
}

#[test]
fn render_warnings_unlocated_and_other_sources() {
    let mut sources = Sources::new();
    let a = sources.add("a.mech", "let x = 1\n");
    let b = sources.add("stdlib/b.mech", "let x = 2\u{2028}let y = 3\n");
    let warning = Diagnostic::warning(Span::new(a, 4, 5), "`x` is never used")
        .with_label(Span::new(b, 4, 5), "also defined here")
        .with_hint("remove it");
    let unlocated = Diagnostic::error_unlocated("no coordinate").with_hint("add `coord x`");
    let at_end = Diagnostic::error(Span::new(b, 22, 22), "at the end");
    let text = render(&sources, &Diagnostics(vec![warning, unlocated, at_end]), false);
    assert!(text.starts_with("warning: `x` is never used\n"), "{text}");
    assert!(text.contains("a.mech:1:5") && text.contains("stdlib/b.mech:1:5"), "{text}");
    assert!(text.contains("error: no coordinate\nhint: add `coord x`\n"), "{text}");
    assert!(text.contains("stdlib/b.mech:1:20"), "{text}");
}

// ---------------------------------------------------------------- fuzzing

/// Parses and renders arbitrary text, checking it neither panics nor dawdles
/// and that every diagnostic points inside the text.
fn survives(text: &str) -> Result<(), TestCaseError> {
    let start = Instant::now();
    let (sources, _, result) = parse_text(text);
    if let Err(diagnostics) = &result {
        prop_assert!(!diagnostics.is_empty());
        for diagnostic in &diagnostics.0 {
            let span = diagnostic.span.expect("parser diagnostics are located");
            prop_assert!(span.start <= span.end && span.end as usize <= text.len());
            prop_assert!(text.is_char_boundary(span.start as usize) && text.is_char_boundary(span.end as usize));
        }
        render(&sources, diagnostics, false);
    }
    prop_assert!(start.elapsed() < Duration::from_secs(2), "took {:?}", start.elapsed());
    Ok(())
}

/// Fragments that make random texts look like `mech`.
const TOKENS: &[&str] = &[
    "param ",
    "coord ",
    "let ",
    "fn ",
    "use ",
    "T = ",
    "particle ",
    "body ",
    "constraint ",
    "force on ",
    "force at ",
    "init ",
    "simulate ",
    "plot ",
    "equilibria ",
    "set ",
    "export ",
    "print ",
    "mass ",
    "at ",
    "inertia ",
    "angle ",
    "euler ",
    "in ",
    "vs ",
    "to ",
    "from ",
    "dt ",
    "method ",
    "phase ",
    "potential ",
    "x",
    "θ",
    "r",
    "1",
    "2.5",
    "1e-3",
    "1e999",
    "(",
    ")",
    "|",
    ",",
    "+",
    "-",
    "*",
    "/",
    "^",
    "'",
    ".x",
    "..",
    "=",
    ":",
    "\"f.png\"",
    "\"",
    "#",
    "\n",
    " ",
    "\t",
    "\r",
    "f(",
    "sin(",
    "é",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        survives(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn random_token_soup_never_panics(picks in proptest::collection::vec(0..TOKENS.len(), 0..60)) {
        let text: String = picks.iter().map(|&i| TOKENS[i]).collect();
        survives(&text)?;
    }

    #[test]
    fn mutated_programs_never_panic(
        edits in proptest::collection::vec((0..CORPUS.len(), 0..TOKENS.len(), 0..3usize), 1..8)
    ) {
        let mut text = CORPUS.to_string();
        for (at, token, kind) in edits {
            let at = text.floor_char_boundary(at.min(text.len()));
            match kind {
                0 => text.insert_str(at, TOKENS[token]),
                1 => {
                    let end = text.ceil_char_boundary((at + token % 5 + 1).min(text.len()));
                    text.replace_range(at..end, "");
                }
                _ => {
                    let end = text.ceil_char_boundary((at + 1).min(text.len()));
                    text.replace_range(at..end, TOKENS[token]);
                }
            }
        }
        survives(&text)?;
    }
}
