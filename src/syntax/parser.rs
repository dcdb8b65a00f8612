//! The parser: a text becomes an [`Ast`] with a [`Span`] on every node, or
//! [`Diagnostics`] with one located error per bad statement.
//!
//! The language itself is documented once, in `grammar/mech.pest` (and so on
//! [`Rule`]). Parsing has three steps:
//! 1. the layout pre-pass (`layout.rs`) blanks comments and continued
//!    newlines byte for byte, splits the text into statements, and rejects
//!    unbalanced or absurdly deep brackets before pest runs;
//! 2. pest parses each statement; its errors become house-style messages
//!    (`messages.rs`);
//! 3. this file lowers the pairs: one `lower_<rule>` function per grammar
//!    rule builds the typed AST. Rules that only group alternatives are
//!    lowered where they are matched, keyword-only commands (`eom`, …) in
//!    `Lower::lower_line`, and keyword and punctuation tokens are skipped.

mod expr;
mod extremize;
mod frame;
mod layout;
mod matrix;
mod messages;
mod section;
mod sweep;
mod unit;

use std::ops::Range;

use pest::Parser as _;
use pest::iterators::Pair;

use super::ast::{
    Assign, Ast, Command, CommandKind, CoordDef, CrossingDirection, Domain, Energy, EventCondition, Expr, Ident, Item,
    ItemKind, LinearizeAbout, Method, Orientation, ParamDef, PlotKind, PrintAt, SearchRange, Simulate, Stmt, StrLit,
};
use super::diagnostic::{Code, Diagnostic, Diagnostics};
use super::source::{SourceId, Sources};
use super::span::Span;
use layout::Layout;
pub use layout::ends_inside_statement;
use messages::{closest, keyword, syntax_error};

pub use generated::{MechParser, Rule};

/// The pest binding, in its own module because pest's generated
/// `Rule::all_rules` has no doc comment (every rule's doc comes from the grammar).
mod generated {
    #![allow(missing_docs)]

    /// The pest parser generated from `grammar/mech.pest`. Its [`Rule`] enum
    /// carries the grammar's documentation; use [`super::parse`] rather than this.
    #[derive(pest_derive::Parser)]
    #[grammar = "../grammar/mech.pest"]
    pub struct MechParser;
}

/// The most brackets and bars that may be open at once, and the longest run
/// of unary minuses.
pub const MAX_NESTING: usize = 256;

/// The deepest expression tree accepted (a sum of n terms is n levels deep).
pub const MAX_EXPR_DEPTH: usize = 1024;

/// Stack size of the parsing thread: the deepest input allowed needs about
/// 6 MiB in a debug build.
pub const PARSE_STACK: usize = 64 << 20;

/// The nesting limit when parsing has to run on the caller's stack.
pub const FALLBACK_NESTING: usize = 32;

/// Parses the source `id` into statements, reporting every bad statement.
///
/// Empty text (or only comments) gives an empty [`Ast`]. The result never
/// holds warnings: either the text parses, or the errors are returned.
///
/// pest and the lowering recurse once per bracket level, so the work runs on
/// a thread with a [`PARSE_STACK`]-byte stack: [`MAX_NESTING`] levels then fit
/// whatever the caller's own stack. If no thread can be started, it runs on
/// the caller's stack with the nesting limit cut to [`FALLBACK_NESTING`].
pub fn parse(sources: &Sources, id: SourceId) -> Result<Ast, Diagnostics> {
    let text = sources.get(id).text.as_str();
    let parsed = std::thread::scope(|scope| {
        let worker = std::thread::Builder::new().name("mech-parse".into()).stack_size(PARSE_STACK);
        match worker.spawn_scoped(scope, || parse_text(text, id, MAX_NESTING)) {
            Ok(handle) => handle.join().unwrap_or_else(|_| {
                let message = "internal error: the parser failed on this text";
                Err(Diagnostic::error(Span::new(id, 0, 0), message)
                    .with_hint("this is a bug in mech; please report it")
                    .into())
            }),
            Err(_) => parse_text(text, id, FALLBACK_NESTING),
        }
    });
    parsed.map_err(|errors| Diagnostics(errors.0.into_iter().map(|d| d.with_code(SYNTAX)).collect()))
}

/// The code of every error of this stage: the text is not the language.
pub const SYNTAX: Code = Code("syntax");

/// [`parse`] on the current thread, allowing `max_nesting` open brackets.
fn parse_text(text: &str, id: SourceId, max_nesting: usize) -> Result<Ast, Diagnostics> {
    let layout = Layout::new(text, id, max_nesting);
    let mut diagnostics = Diagnostics::new();
    let mut stmts = Vec::new();
    for statement in layout.statements {
        let result = match statement.problem {
            Some(problem) => Err(problem),
            None => parse_statement(&layout.text, statement.range, id),
        };
        match result {
            Ok(Some(stmt)) => stmts.push(stmt),
            Ok(None) => {}
            Err(diagnostic) => diagnostics.push(diagnostic),
        }
    }
    if diagnostics.is_empty() { Ok(Ast { stmts }) } else { Err(diagnostics) }
}

/// The statement keywords (reserved names).
pub const STATEMENT_KEYWORDS: &[&str] = &[
    "param",
    "coord",
    "let",
    "fn",
    "use",
    "particle",
    "gravity",
    "body",
    "constraint",
    "force",
    "torque",
    "dissipation",
    "init",
    "input",
    "along",
];

/// The command keywords (reserved names).
pub const COMMAND_KEYWORDS: &[&str] = &[
    "eom",
    "lagrangian",
    "hamiltonian",
    "momenta",
    "conserved",
    "equilibria",
    "modes",
    "linearize",
    "simulate",
    "plot",
    "animate",
    "set",
    "export",
    "print",
];

/// Parses one statement (a range of the blanked text) with pest and lowers it.
fn parse_statement(text: &str, range: Range<usize>, id: SourceId) -> Result<Option<Stmt>, Diagnostic> {
    let piece = &text[range.clone()];
    match MechParser::parse(Rule::line, piece) {
        Ok(mut pairs) => {
            let line = pairs.next().expect("grammar: a successful parse yields one `line`");
            Lower { id, base: range.start }.lower_line(line)
        }
        Err(error) => Err(syntax_error(&error, piece, range.start, id)),
    }
}

// ---------------------------------------------------------------- lowering

/// Lowers the pairs of one statement; `base` is the statement's offset in the text.
struct Lower {
    /// The source the statement is in.
    id: SourceId,
    /// Byte offset of the parsed piece in the whole text.
    base: usize,
}

/// Result of lowering one rule.
type Lowered<T> = Result<T, Diagnostic>;

/// Whether a rule is a keyword or punctuation token, skipped when lowering.
fn is_token(rule: Rule) -> bool {
    use Rule as R;
    keyword(rule).is_some()
        || matches!(
            rule,
            R::eq
                | R::comma
                | R::colon
                | R::lparen
                | R::rparen
                | R::lbracket
                | R::rbracket
                | R::bar
                | R::dotdot
                | R::pow_op
                | R::EOI
        )
}

/// The meaningful children of a pair (tokens skipped).
fn parts<'i>(pair: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
    pair.into_inner().filter(|child| !is_token(child.as_rule()))
}

/// The next child, which the grammar guarantees (`invariant` says why).
fn child<'i>(parts: &mut impl Iterator<Item = Pair<'i, Rule>>, invariant: &'static str) -> Pair<'i, Rule> {
    parts.next().expect(invariant)
}

/// What a reserved name is, for the error on defining it.
fn reserved_meaning(name: &str) -> Option<&'static str> {
    Some(match name {
        "t" => "is time",
        "pi" => "is the constant π",
        "T" => "is the kinetic energy",
        "V" => "is the potential energy",
        "L" => "is the Lagrangian",
        _ if STATEMENT_KEYWORDS.contains(&name) => "starts a statement",
        _ if COMMAND_KEYWORDS.contains(&name) => "is a command",
        _ => return None,
    })
}

/// Records an option of `simulate` or `animate`, refusing a second one.
fn once(seen: &mut Vec<(String, Span)>, option: &Pair<'_, Rule>, span: Span) -> Lowered<()> {
    let word = option.as_str().split_whitespace().next().unwrap_or_default().to_string();
    if let Some((_, first)) = seen.iter().find(|(seen_word, _)| *seen_word == word) {
        return Err(Diagnostic::error(span, format!("`{word}` is given twice"))
            .with_label(*first, "first given here")
            .with_hint("give each option at most once"));
    }
    seen.push((word, span));
    Ok(())
}

impl Lower {
    /// The span of a pair in the whole text, without the whitespace pest's
    /// implicit skipping may leave at its end (blanked comments and newlines
    /// are spaces by now).
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let start = self.base + pair.as_span().start();
        Span::new(self.id, start, start + pair.as_str().trim_end_matches([' ', '\t', '\r']).len())
    }

    /// An error for a pair the grammar should not have produced here.
    fn internal(&self, pair: &Pair<'_, Rule>) -> Diagnostic {
        Diagnostic::error(
            self.span(pair),
            format!("internal error: unexpected {:?} in the syntax tree", pair.as_rule()),
        )
        .with_hint("this is a bug in mech; please report it")
    }

    /// `line`: a statement, a command, or nothing.
    fn lower_line(&self, pair: Pair<'_, Rule>) -> Lowered<Option<Stmt>> {
        let Some(stmt) = parts(pair).next() else { return Ok(None) };
        let span = self.span(&stmt);
        let item = |kind| Ok(Some(Stmt::Item(Item { kind, span })));
        let command = |kind| Ok(Some(Stmt::Command(Command { kind, span })));
        match stmt.as_rule() {
            Rule::param_stmt => item(self.lower_param_stmt(stmt)?),
            Rule::coord_stmt => item(self.lower_coord_stmt(stmt)?),
            Rule::let_stmt => item(self.lower_let_stmt(stmt)?),
            Rule::fn_stmt => item(self.lower_fn_stmt(stmt)?),
            Rule::use_stmt => item(self.lower_use_stmt(stmt)),
            Rule::energy_stmt => item(self.lower_energy_stmt(stmt)?),
            Rule::particle_stmt => item(self.lower_particle_stmt(stmt)?),
            Rule::gravity_stmt => item(self.lower_gravity_stmt(stmt)?),
            Rule::frame_stmt => item(self.lower_frame_stmt(stmt)?),
            Rule::body_stmt => item(self.lower_body_stmt(stmt)?),
            Rule::constraint_stmt => item(self.lower_constraint_stmt(stmt)?),
            Rule::force_stmt => item(self.lower_force_stmt(stmt)?),
            Rule::dissipation_stmt => item(ItemKind::Dissipation(self.lower_single_expr(stmt)?)),
            Rule::torque_stmt => {
                let mut children = parts(stmt);
                let body = self.lower_ident(&child(&mut children, "grammar: torque names a body"));
                let value = self.lower_value(child(&mut children, "grammar: torque has a value"))?;
                let from = children.next().map(|other| self.lower_ident(&other));
                item(ItemKind::Torque { body, value, from })
            }
            Rule::init_stmt => item(ItemKind::Init(self.lower_assigns(stmt)?)),
            Rule::along_stmt => {
                let mut parts = parts(stmt);
                let variable = self.lower_defined_ident(child(&mut parts, "grammar: along names a variable"))?;
                let unit = parts.find(|p| p.as_rule() == Rule::unit).map(|u| self.lower_unit(u)).transpose()?;
                item(ItemKind::Along { variable, unit })
            }
            Rule::input_stmt => {
                item(ItemKind::Input(parts(stmt).map(|p| self.lower_defined_ident(p)).collect::<Lowered<_>>()?))
            }
            _ => command(self.lower_command(stmt)?),
        }
    }

    /// A command's pair (one of the `command` rule's alternatives) lowered.
    fn lower_command(&self, stmt: Pair<'_, Rule>) -> Lowered<CommandKind> {
        match stmt.as_rule() {
            Rule::eom_cmd => Ok(CommandKind::Eom),
            Rule::lagrangian_cmd => Ok(CommandKind::Lagrangian),
            Rule::hamiltonian_cmd => Ok(CommandKind::Hamiltonian),
            Rule::momenta_cmd => Ok(CommandKind::Momenta),
            Rule::conserved_cmd => Ok(CommandKind::Conserved),
            Rule::fictitious_cmd => Ok(CommandKind::Fictitious),
            Rule::equilibria_cmd => self.lower_equilibria_cmd(stmt),
            Rule::modes_cmd => self.lower_modes_cmd(stmt),
            Rule::linearize_cmd => self.lower_linearize_cmd(stmt),
            Rule::simulate_cmd => Ok(CommandKind::Simulate(self.lower_simulate_cmd(stmt)?)),
            Rule::plot_cmd => self.lower_plot_cmd(stmt),
            Rule::animate_cmd => self.lower_animate_cmd(stmt),
            Rule::set_cmd => Ok(CommandKind::Set(self.lower_assigns(stmt)?)),
            Rule::export_cmd => self.lower_export_cmd(stmt),
            Rule::print_cmd => self.lower_print_cmd(stmt),
            Rule::integral_cmd => Ok(CommandKind::Integral(self.lower_single_expr(stmt)?)),
            Rule::events_cmd => Ok(CommandKind::Events(
                parts(stmt).map(|c| self.lower_event_condition(c)).collect::<Lowered<Vec<_>>>()?,
            )),
            Rule::period_cmd => Ok(CommandKind::Period(parts(stmt).next().map(|p| self.lower_ident(&p)))),
            Rule::poincare_cmd => Ok(CommandKind::Poincare(self.lower_poincare_cmd(stmt)?)),
            Rule::lyapunov_cmd => {
                let (t_end, spectrum) = self.lower_value_and_flag(stmt, Rule::spectrum_flag)?;
                Ok(CommandKind::Lyapunov { t_end, spectrum })
            }
            Rule::sweep_cmd => Ok(CommandKind::Sweep(Box::new(self.lower_sweep_cmd(stmt)?))),
            Rule::inertia_cmd => Ok(CommandKind::Inertia(
                self.lower_inertia(child(&mut parts(stmt), "grammar: inertia_cmd is an inertia"))?,
            )),
            Rule::principal_cmd => Ok(CommandKind::Principal(self.lower_single_expr(stmt)?)),
            Rule::extremize_cmd => Ok(CommandKind::Extremize(Box::new(self.lower_extremize_cmd(stmt)?))),
            _ => Err(self.internal(&stmt)),
        }
    }

    /// `modes_cmd`: `modes [N] [full]`.
    fn lower_modes_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let (number, full) = self.lower_value_and_flag(pair, Rule::full_flag)?;
        Ok(CommandKind::Modes { number, full })
    }

    /// A command of an optional value and an optional flag (`modes [N]
    /// [full]`, `lyapunov [T] [spectrum]`): the value, and whether the flag is there.
    fn lower_value_and_flag(&self, pair: Pair<'_, Rule>, flag: Rule) -> Lowered<(Option<Expr>, bool)> {
        let (mut value, mut flagged) = (None, false);
        for part in parts(pair) {
            if part.as_rule() == flag {
                flagged = true;
            } else {
                value = Some(self.lower_value(part)?);
            }
        }
        Ok((value, flagged))
    }

    /// `linearize_cmd`: `linearize [N]` or `linearize at q = …, q' = …`.
    fn lower_linearize_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let about = match parts(pair).next() {
            None => LinearizeAbout::Equilibrium(None),
            Some(at) if at.as_rule() == Rule::linearize_at => LinearizeAbout::State(self.lower_assigns(at)?),
            Some(number) => LinearizeAbout::Equilibrium(Some(self.lower_value(number)?)),
        };
        Ok(CommandKind::Linearize(about))
    }

    /// `print_cmd`: `print expr [at start | at end | at t = T | at equilibrium N]`.
    fn lower_print_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let mut children = parts(pair);
        let expr = self.lower_value(child(&mut children, "grammar: print has an expression"))?;
        let at = match children.next() {
            None => None,
            Some(at) => {
                let place = child(&mut parts(at), "grammar: `at` names a place");
                Some(match place.as_rule() {
                    Rule::at_start => PrintAt::Start,
                    Rule::at_end => PrintAt::End,
                    Rule::at_time => {
                        let mut parts = parts(place);
                        let variable = self.lower_ident(&child(&mut parts, "grammar: `at` names a variable"));
                        let value = self.lower_value(child(&mut parts, "grammar: `at x =` has a value"))?;
                        PrintAt::Time { variable, value }
                    }
                    Rule::at_equilibrium => PrintAt::Equilibrium(self.lower_single_expr(place)?),
                    _ => return Err(self.internal(&place)),
                })
            }
        };
        Ok(CommandKind::Print { expr, at })
    }

    /// The one expression of `gravity`, `dissipation`, `print` and the like.
    fn lower_single_expr(&self, pair: Pair<'_, Rule>) -> Lowered<Expr> {
        self.lower_value(child(&mut parts(pair), "grammar: this statement has one expression"))
    }

    /// `ident` where a statement defines a name: reserved names are refused.
    fn lower_defined_ident(&self, pair: Pair<'_, Rule>) -> Lowered<Ident> {
        let ident = self.lower_ident(&pair);
        match reserved_meaning(&ident.name) {
            Some(meaning) => Err(Diagnostic::error(ident.span, format!("`{}` is a reserved name", ident.name))
                .with_hint(format!("`{}` {meaning}; choose another name", ident.name))),
            None => Ok(ident),
        }
    }

    /// `ident` (also `call_head`): a name as written.
    fn lower_ident(&self, pair: &Pair<'_, Rule>) -> Ident {
        Ident { name: pair.as_str().to_string(), span: self.span(pair) }
    }

    /// `string`: the contents without quotes.
    fn lower_string(&self, pair: Pair<'_, Rule>) -> StrLit {
        let span = self.span(&pair);
        let body = child(&mut pair.into_inner(), "grammar: a string has a body");
        StrLit { value: body.as_str().to_string(), span }
    }

    /// `param_stmt`.
    fn lower_param_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        parts(pair).map(|def| self.lower_param_def(def)).collect::<Lowered<_>>().map(ItemKind::Param)
    }

    /// `param_def`: `m = 1`.
    fn lower_param_def(&self, pair: Pair<'_, Rule>) -> Lowered<ParamDef> {
        let mut parts = parts(pair);
        let name = self.lower_defined_ident(child(&mut parts, "grammar: param_def starts with a name"))?;
        let value = self.lower_value(child(&mut parts, "grammar: param_def has a value"))?;
        let unit = parts.next().map(|u| self.lower_unit(u)).transpose()?;
        Ok(ParamDef { name, value, unit })
    }

    /// `coord_stmt`.
    fn lower_coord_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        parts(pair).map(|def| self.lower_coord_def(def)).collect::<Lowered<_>>().map(ItemKind::Coord)
    }

    /// `coord_def`: `theta`, `theta: angle`, `r in 0..inf`.
    fn lower_coord_def(&self, pair: Pair<'_, Rule>) -> Lowered<CoordDef> {
        let mut parts = parts(pair).peekable();
        let name = self.lower_defined_ident(child(&mut parts, "grammar: coord_def starts with a name"))?;
        let (angle, unit) = match parts.next_if(|p| p.as_rule() == Rule::coord_unit) {
            Some(written) => self.lower_coord_unit(written)?,
            None => (false, None),
        };
        let domain = parts.next().map(|d| self.lower_coord_domain(d)).transpose()?;
        Ok(CoordDef { name, angle, unit, domain })
    }

    /// `coord_domain`: `in LOW..HIGH`, either end possibly unbounded.
    fn lower_coord_domain(&self, pair: Pair<'_, Rule>) -> Lowered<Domain> {
        let span = self.span(&pair);
        let mut parts = parts(pair);
        let mut end = |what: &'static str, unbounded_sign: &str| -> Lowered<Option<Expr>> {
            let end = child(&mut parts, what);
            let inner = child(&mut end.into_inner(), "grammar: a domain end holds a bound");
            if inner.as_rule() != Rule::unbounded {
                return self.lower_value(inner).map(Some);
            }
            let negative = inner.as_str().trim_start().starts_with('-');
            if (unbounded_sign == "-") != negative {
                let message = if negative { "a domain cannot end at -inf" } else { "a domain cannot start at inf" };
                return Err(Diagnostic::error(self.span(&inner), message)
                    .with_hint("write the lower end first: `r in 0..inf`, `x in -inf..0`"));
            }
            Ok(None)
        };
        let lo = end("grammar: a domain has a lower end", "-")?;
        let hi = end("grammar: a domain has an upper end", "+")?;
        Ok(Domain { lo, hi, span })
    }

    /// `let_stmt`.
    fn lower_let_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let name = self.lower_defined_ident(child(&mut parts, "grammar: let names a value"))?;
        let value = self.lower_value(child(&mut parts, "grammar: let has a value"))?;
        Ok(ItemKind::Let { name, value })
    }

    /// `fn_stmt`.
    fn lower_fn_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair).peekable();
        let name = self.lower_defined_ident(child(&mut parts, "grammar: fn has a name"))?;
        let params = match parts.next_if(|p| p.as_rule() == Rule::fn_params) {
            Some(list) => self.lower_fn_params(list)?,
            None => Vec::new(),
        };
        let body = self.lower_value(child(&mut parts, "grammar: fn has a body"))?;
        Ok(ItemKind::Fn { name, params, body })
    }

    /// `fn_params`.
    fn lower_fn_params(&self, pair: Pair<'_, Rule>) -> Lowered<Vec<Ident>> {
        parts(pair).map(|param| self.lower_defined_ident(param)).collect()
    }

    /// `use_stmt`.
    fn lower_use_stmt(&self, pair: Pair<'_, Rule>) -> ItemKind {
        ItemKind::Use(self.lower_string(child(&mut parts(pair), "grammar: use has a path")))
    }

    /// `energy_stmt`.
    fn lower_energy_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let target = child(&mut parts, "grammar: energy_stmt starts with T, V or L");
        let which = self.lower_energy_target(&target)?;
        let value = self.lower_value(child(&mut parts, "grammar: energy_stmt has a value"))?;
        Ok(ItemKind::Energy { which, target_span: self.span(&target), value })
    }

    /// `energy_target`.
    fn lower_energy_target(&self, pair: &Pair<'_, Rule>) -> Lowered<Energy> {
        match pair.as_str() {
            "T" => Ok(Energy::Kinetic),
            "V" => Ok(Energy::Potential),
            "L" => Ok(Energy::Lagrangian),
            _ => Err(self.internal(pair)),
        }
    }

    /// `particle_stmt`.
    fn lower_particle_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let name = self.lower_defined_ident(child(&mut parts, "grammar: particle has a name"))?;
        let mass = self.lower_value(child(&mut parts, "grammar: particle has a mass"))?;
        let position = self.lower_value(child(&mut parts, "grammar: particle has a position"))?;
        let frame = self.lower_frame_ref(parts.next())?;
        Ok(ItemKind::Particle { name, mass, position, frame })
    }

    /// `gravity_stmt`.
    fn lower_gravity_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let field = self.lower_value(child(&mut parts, "grammar: gravity has a field"))?;
        let frame = self.lower_frame_ref(parts.next())?;
        Ok(ItemKind::Gravity { field, frame })
    }

    /// `body_stmt`.
    fn lower_body_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let name = self.lower_defined_ident(child(&mut parts, "grammar: body has a name"))?;
        let mass = self.lower_value(child(&mut parts, "grammar: body has a mass"))?;
        let position = self.lower_value(child(&mut parts, "grammar: body has a position"))?;
        let inertia = self.lower_value(child(&mut parts, "grammar: body has an inertia"))?;
        let orientation = child(&mut parts, "grammar: body ends with angle or euler");
        let orientation = match orientation.as_rule() {
            Rule::body_angle => self.lower_body_angle(orientation)?,
            Rule::body_euler => self.lower_body_euler(orientation)?,
            Rule::body_rotation => self.lower_body_rotation(orientation)?,
            _ => return Err(self.internal(&orientation)),
        };
        let frame = self.lower_frame_ref(parts.next())?;
        Ok(ItemKind::Body { name, mass, position, inertia, orientation, frame })
    }

    /// `body_angle`.
    fn lower_body_angle(&self, pair: Pair<'_, Rule>) -> Lowered<Orientation> {
        Ok(Orientation::Angle(self.lower_single_expr(pair)?))
    }

    /// `body_euler`.
    fn lower_body_euler(&self, pair: Pair<'_, Rule>) -> Lowered<Orientation> {
        let mut children = parts(pair);
        let mut angle = || self.lower_value(child(&mut children, "grammar: euler has three angles"));
        let angles = Box::new([angle()?, angle()?, angle()?]);
        let order = children.next().map(|o| self.lower_ident(&child(&mut parts(o), "grammar: order names the axes")));
        Ok(Orientation::Euler(angles, order))
    }

    /// `body_rotation`: the quaternion's name, a new name.
    fn lower_body_rotation(&self, pair: Pair<'_, Rule>) -> Lowered<Orientation> {
        let name = child(&mut parts(pair), "grammar: rotation names the quaternion");
        Ok(Orientation::Rotation(self.lower_defined_ident(name)?))
    }

    /// `constraint_stmt`: the name is the leading `ident`, if any.
    fn lower_constraint_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair).peekable();
        let name = parts.next_if(|p| p.as_rule() == Rule::ident).map(|p| self.lower_defined_ident(p)).transpose()?;
        let lhs = self.lower_value(child(&mut parts, "grammar: constraint has a left-hand side"))?;
        let rhs = self.lower_value(child(&mut parts, "grammar: constraint has a right-hand side"))?;
        Ok(ItemKind::Constraint { name, lhs, rhs })
    }

    /// `force_stmt`.
    fn lower_force_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let form = child(&mut parts(pair), "grammar: force is `on` or `at`");
        match form.as_rule() {
            Rule::force_on => self.lower_force_on(form),
            Rule::force_at => self.lower_force_at(form),
            _ => Err(self.internal(&form)),
        }
    }

    /// `force_on`.
    fn lower_force_on(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let coord = self.lower_ident(&child(&mut parts, "grammar: force on names a coordinate"));
        let value = self.lower_value(child(&mut parts, "grammar: force on has a value"))?;
        Ok(ItemKind::ForceOn { coord, value })
    }

    /// `force_at`.
    fn lower_force_at(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let point = self.lower_value(child(&mut parts, "grammar: force at has a point"))?;
        let force = self.lower_value(child(&mut parts, "grammar: force at has a force"))?;
        Ok(ItemKind::ForceAt { point, force })
    }

    /// The `assign` list of `init_stmt` and `set_cmd`.
    fn lower_assigns(&self, pair: Pair<'_, Rule>) -> Lowered<Vec<Assign>> {
        parts(pair).map(|assign| self.lower_assign(assign)).collect()
    }

    /// `assign` and `valued_assign`: `theta = 0.3`, `theta' = 0`, `x = 30 cm`;
    /// `body_assign`: `top.omega = (0, 0, 200)`.
    fn lower_assign(&self, pair: Pair<'_, Rule>) -> Lowered<Assign> {
        if pair.as_rule() == Rule::body_assign {
            let mut children = parts(pair);
            let mut target = parts(child(&mut children, "grammar: a body's value names it"));
            let name = self.lower_ident(&child(&mut target, "grammar: a body member starts with its name"));
            let member = self.lower_ident(&child(&mut target, "grammar: a body member names a quantity"));
            let value = self.lower_value(child(&mut children, "grammar: a body's value has a value"))?;
            return Ok(Assign { name, velocity: false, value, unit: None, member: Some(member) });
        }
        let mut parts = parts(pair).peekable();
        let name = self.lower_ident(&child(&mut parts, "grammar: assign starts with a name"));
        let velocity = parts.next_if(|p| p.as_rule() == Rule::velocity_mark).is_some();
        let value = self.lower_value(child(&mut parts, "grammar: assign has a value"))?;
        let unit = parts.next().map(|u| self.lower_unit(u)).transpose()?;
        Ok(Assign { name, velocity, value, unit, member: None })
    }

    /// `equilibria_cmd`.
    fn lower_equilibria_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let (mut ranges, mut momenta) = (Vec::new(), Vec::new());
        for arg in parts(pair) {
            match arg.as_rule() {
                Rule::search_range => ranges.push(self.lower_search_range(arg)?),
                Rule::fixed_momentum => momenta.push(self.lower_fixed_momentum(arg)?),
                _ => return Err(self.internal(&arg)),
            }
        }
        Ok(CommandKind::Equilibria { ranges, momenta })
    }

    /// `search_range`: `x in -5..5`.
    fn lower_search_range(&self, pair: Pair<'_, Rule>) -> Lowered<SearchRange> {
        let mut parts = parts(pair);
        let coord = self.lower_ident(&child(&mut parts, "grammar: a range names a coordinate"));
        let from = self.lower_value(child(&mut parts, "grammar: a range has a start"))?;
        let to = self.lower_value(child(&mut parts, "grammar: a range has an end"))?;
        Ok(SearchRange { coord, from, to })
    }

    /// `fixed_momentum`: `p_phi = 2`.
    fn lower_fixed_momentum(&self, pair: Pair<'_, Rule>) -> Lowered<Assign> {
        let mut parts = parts(pair);
        let name = self.lower_ident(&child(&mut parts, "grammar: a held momentum has a name"));
        let value = self.lower_value(child(&mut parts, "grammar: a held momentum has a value"))?;
        Ok(Assign { name, velocity: false, value, unit: None, member: None })
    }

    /// `simulate_cmd`, with its options in any order, each at most once.
    fn lower_simulate_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<Simulate> {
        let mut parts = parts(pair);
        let t_end = self.lower_value(child(&mut parts, "grammar: simulate has an end time"))?;
        let mut simulate = Simulate {
            t_end,
            dt: None,
            method: None,
            rtol: None,
            atol: None,
            canonical: false,
            until: None,
            inputs: Vec::new(),
        };
        let mut seen = Vec::new();
        for option in parts {
            once(&mut seen, &option, self.span(&option))?;
            match option.as_rule() {
                Rule::sim_dt => simulate.dt = Some(self.lower_single_expr(option)?),
                Rule::sim_rtol => simulate.rtol = Some(self.lower_single_expr(option)?),
                Rule::sim_atol => simulate.atol = Some(self.lower_single_expr(option)?),
                Rule::sim_method => simulate.method = Some(self.lower_sim_method(option)?),
                Rule::canonical_flag => simulate.canonical = true,
                Rule::sim_until => {
                    let mut inner = option.into_inner().filter(|c| c.as_rule() == Rule::event_condition);
                    let condition = child(&mut inner, "grammar: until has a condition");
                    simulate.until = Some(self.lower_event_condition(condition)?);
                }
                Rule::sim_inputs => simulate.inputs = self.lower_assigns(option)?,
                _ => return Err(self.internal(&option)),
            }
        }
        Ok(simulate)
    }

    /// `event_condition`: `expr = level [rising | falling]`.
    fn lower_event_condition(&self, pair: Pair<'_, Rule>) -> Lowered<EventCondition> {
        let span = self.span(&pair);
        let mut children = parts(pair);
        let expr = self.lower_value(child(&mut children, "grammar: an event has an expression"))?;
        let level = self.lower_value(child(&mut children, "grammar: an event has a level"))?;
        let direction = match children.next().and_then(|d| d.into_inner().next()).map(|w| w.as_rule()) {
            Some(Rule::kw_rising) => CrossingDirection::Rising,
            Some(Rule::kw_falling) => CrossingDirection::Falling,
            _ => CrossingDirection::Either,
        };
        Ok(EventCondition { expr, level, direction, span })
    }

    /// `sim_method`: one of the integrators.
    fn lower_sim_method(&self, pair: Pair<'_, Rule>) -> Lowered<(Method, Span)> {
        let name = child(&mut parts(pair), "grammar: method has a name");
        let span = self.span(&name);
        let Some(method) = Method::ALL.into_iter().find(|m| m.name() == name.as_str()) else {
            let methods = Method::ALL.map(Method::name);
            let mut diagnostic = Diagnostic::error(span, format!("unknown integrator `{}`", name.as_str()));
            if let Some(near) = closest(name.as_str(), &methods) {
                diagnostic = diagnostic.with_hint(format!("did you mean `{near}`?"));
            }
            let quoted: Vec<String> = methods.iter().map(|m| format!("`{m}`")).collect();
            let (last, rest) = quoted.split_last().expect("there are integrators");
            return Err(diagnostic.with_hint(format!("the methods are {} and {last}", rest.join(", "))));
        };
        Ok((method, span))
    }

    /// `plot_cmd`: what to draw, and where.
    fn lower_plot_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let mut parts = parts(pair);
        let form = child(&mut parts, "grammar: plot says what to draw");
        let kind = match form.as_rule() {
            Rule::plot_series => self.lower_plot_series(form)?,
            Rule::plot_phase => self.lower_plot_phase(form)?,
            Rule::plot_potential => self.lower_plot_potential(form)?,
            Rule::plot_modes => PlotKind::Modes,
            Rule::plot_lyapunov => PlotKind::Lyapunov,
            Rule::plot_poincare => PlotKind::Poincare(self.lower_plot_poincare(form)?),
            _ => return Err(self.internal(&form)),
        };
        let to = parts.next().map(|file| self.lower_plot_file(file));
        Ok(CommandKind::Plot { kind, to })
    }

    /// `plot_series`: expressions, then an optional `plot_against`.
    fn lower_plot_series(&self, pair: Pair<'_, Rule>) -> Lowered<PlotKind> {
        let (mut exprs, mut against, mut equal_aspect) = (Vec::new(), None, false);
        for part in parts(pair) {
            match part.as_rule() {
                Rule::expr => exprs.push(self.lower_value(part)?),
                Rule::plot_against => against = Some(self.lower_plot_against(part)?),
                Rule::aspect_equal => equal_aspect = true,
                _ => return Err(self.internal(&part)),
            }
        }
        Ok(PlotKind::Series { exprs, against, equal_aspect })
    }

    /// `plot_against`: `vs x`.
    fn lower_plot_against(&self, pair: Pair<'_, Rule>) -> Lowered<Expr> {
        self.lower_single_expr(pair)
    }

    /// `plot_phase`: `phase theta [grid]`.
    fn lower_plot_phase(&self, pair: Pair<'_, Rule>) -> Lowered<PlotKind> {
        let mut parts = parts(pair);
        let coord = self.lower_ident(&child(&mut parts, "grammar: plot phase names a coordinate"));
        let (mut range, mut grid, mut momentum) = (None, false, false);
        for part in parts {
            match part.as_rule() {
                Rule::plot_range => range = Some(self.lower_plot_range(part)?),
                Rule::grid_flag => grid = true,
                Rule::phase_momentum => {
                    let mut names = part.into_inner().filter(|c| c.as_rule() == Rule::ident);
                    let axis = self.lower_ident(&child(&mut names, "grammar: vs names an axis"));
                    if axis.name != "p" {
                        let message = format!("a phase portrait plots q' or the momentum `p`, not `{}`", axis.name);
                        return Err(Diagnostic::error(axis.span, message)
                            .with_hint(format!("write `plot phase {} vs p`", coord.name)));
                    }
                    momentum = true;
                }
                _ => return Err(self.internal(&part)),
            }
        }
        Ok(PlotKind::Phase { coord, range, grid, momentum })
    }

    /// `plot_potential`: `potential r [from a to b] [, p_phi = 2, …]`.
    fn lower_plot_potential(&self, pair: Pair<'_, Rule>) -> Lowered<PlotKind> {
        let mut parts = parts(pair);
        let coord = self.lower_ident(&child(&mut parts, "grammar: plot potential names a coordinate"));
        let (mut from, mut to, mut momenta) = (None, None, Vec::new());
        for part in parts {
            match part.as_rule() {
                Rule::plot_range => {
                    let (a, b) = self.lower_plot_range(part)?;
                    (from, to) = (Some(a), Some(b));
                }
                Rule::fixed_momentum => momenta.push(self.lower_fixed_momentum(part)?),
                _ => return Err(self.internal(&part)),
            }
        }
        Ok(PlotKind::Potential { coord, from, to, momenta })
    }

    /// `plot_range`: `from a to b`.
    fn lower_plot_range(&self, pair: Pair<'_, Rule>) -> Lowered<(Expr, Expr)> {
        let mut parts = parts(pair);
        let from = self.lower_value(child(&mut parts, "grammar: a plot range has a start"))?;
        let to = self.lower_value(child(&mut parts, "grammar: a plot range has an end"))?;
        Ok((from, to))
    }

    /// `plot_file`: `to "out.png"`.
    fn lower_plot_file(&self, pair: Pair<'_, Rule>) -> StrLit {
        self.lower_string(child(&mut parts(pair), "grammar: plot_file has a string"))
    }

    /// `animate_cmd`, with its options in any order, each at most once.
    fn lower_animate_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let mut parts = parts(pair);
        let file = self.lower_string(child(&mut parts, "grammar: animate has a file"));
        let (mut fps, mut duration, mut seen) = (None, None, Vec::new());
        for option in parts {
            once(&mut seen, &option, self.span(&option))?;
            match option.as_rule() {
                Rule::anim_fps => fps = Some(self.lower_single_expr(option)?),
                Rule::anim_duration => duration = Some(self.lower_single_expr(option)?),
                _ => return Err(self.internal(&option)),
            }
        }
        Ok(CommandKind::Animate { file, fps, duration })
    }

    /// `export_cmd`: a file, then extra columns.
    fn lower_export_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<CommandKind> {
        let mut parts = parts(pair);
        let file = self.lower_string(child(&mut parts, "grammar: export has a file"));
        let exprs = parts.map(|e| self.lower_value(e)).collect::<Lowered<_>>()?;
        Ok(CommandKind::Export { file, exprs })
    }
}
