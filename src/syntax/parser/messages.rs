//! pest's errors as house-style messages: "expected an expression after
//! `+`", with the found token, a precise span, and a hint where a fix is
//! likely. Rule names never reach the user.

use pest::error::{ErrorVariant, InputLocation};

use super::super::diagnostic::{Diagnostic, edit_distance};
use super::super::source::SourceId;
use super::super::span::Span;
use super::{COMMAND_KEYWORDS, Rule, STATEMENT_KEYWORDS};

/// Turns a pest error into a house-style diagnostic.
pub(super) fn syntax_error(error: &pest::error::Error<Rule>, piece: &str, base: usize, id: SourceId) -> Diagnostic {
    let at = match error.location {
        InputLocation::Pos(at) | InputLocation::Span((at, _)) => at.min(piece.len()),
    };
    let found = Found::at(piece, at);
    // At the end of a (possibly continued) statement, point just after its last token.
    let at = if found.len == 0 { piece[..at].trim_end_matches([' ', '\t', '\r']).len() } else { at };
    let span = Span::new(id, base + at, base + at + found.len);
    let positives = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => positives,
        ErrorVariant::CustomError { .. } => {
            return Diagnostic::error(span, "expression is nested too deeply").with_hint("name inner parts with `let`");
        }
    };
    let at_start = piece[..at].trim_matches([' ', '\t', '\r']).is_empty();
    if at_start {
        return unknown_statement(span, &found, &piece[at..]);
    }
    let mut phrases: Vec<(u8, String)> = positives.iter().filter_map(|&rule| expectation(rule)).collect();
    phrases.sort();
    phrases.dedup();
    if phrases.iter().any(|(rank, _)| *rank == EXPRESSION) {
        phrases.retain(|(_, phrase)| !["a name", "`(`", "`|`"].contains(&phrase.as_str()));
    }
    let words: Vec<String> = phrases.into_iter().map(|(_, phrase)| phrase).collect();
    let message = match (words.is_empty(), found.word.is_none() && found.len == 0) {
        (true, _) => format!("unexpected {}", found.description),
        (false, true) => match previous_token(&piece[..at]) {
            Some(previous) => format!("expected {} after `{previous}`", join_or(&words)),
            None => format!("expected {}", join_or(&words)),
        },
        (false, false) => format!("expected {}, found {}", join_or(&words), found.description),
    };
    let mut diagnostic = Diagnostic::error(span, message);
    let keywords: Vec<&str> = words.iter().filter_map(|w| w.strip_prefix('`')?.strip_suffix('`')).collect();
    let rest = &piece[at..];
    let previous = previous_token(&piece[..at]).unwrap_or_default();
    let after_name = previous.starts_with(|c: char| c.is_alphabetic() || c == '_');
    let force_at = piece.split_whitespace().take(2).eq(["force", "at"]);
    if let Some(suggestion) = found.word.as_deref().and_then(|word| closest(word, &keywords)) {
        diagnostic = diagnostic.with_hint(format!("did you mean `{suggestion}`?"));
    } else if force_at && found.len == 0 && words.iter().any(|w| w == "an expression") {
        diagnostic = diagnostic
            .with_hint("`force at` reads a point, then a force; a force that starts with `-` needs parentheses");
    } else if rest.starts_with('(') && after_name {
        diagnostic = diagnostic.with_hint(format!("to call `{previous}`, write `(` right after the name"));
    } else if words.iter().all(|w| ["an operator", "`,`", "`)`", "`|`", "end of line"].contains(&w.as_str()))
        && words.iter().any(|w| w == "an operator")
        && rest.starts_with(|c: char| c.is_alphanumeric() || c == '_' || c == '(')
    {
        diagnostic = diagnostic.with_hint("there is no implicit multiplication: write `*` between factors");
    } else if words.iter().any(|w| w == "an expression")
        && rest.starts_with('.')
        && rest[1..].starts_with(|c: char| c.is_ascii_digit())
    {
        diagnostic = diagnostic.with_hint("write a digit before the point: `0.5`, not `.5`");
    }
    diagnostic
}

/// The error for a line that does not start with a statement or command.
fn unknown_statement(span: Span, found: &Found, rest: &str) -> Diagnostic {
    let message = format!("expected a statement or a command, found {}", found.description);
    let diagnostic = Diagnostic::error(span, message);
    let word = found.word.as_deref().unwrap_or("");
    let after = rest[word.len()..].trim_start_matches([' ', '\t', '\r', '\'']);
    if let Some(keyword) = closest(word, &[STATEMENT_KEYWORDS, COMMAND_KEYWORDS].concat()) {
        diagnostic.with_hint(format!("did you mean `{keyword}`?"))
    } else if !word.is_empty() && after.starts_with('=') {
        diagnostic.with_hint(format!("to define `{word}`, write `let {word} = …` or `param {word} = …`"))
    } else {
        diagnostic.with_hint(
            "a line starts with a statement (`param`, `coord`, `let`, …) or a command (`simulate`, `plot`, …)",
        )
    }
}

/// Rank of "an expression" among expectations (it covers "a name", `(` and `|`).
const EXPRESSION: u8 = 1;

/// What a rule that pest expected means in words, with a rank for ordering.
fn expectation(rule: Rule) -> Option<(u8, String)> {
    use Rule as R;
    let (rank, phrase) = match rule {
        R::expr
        | R::term
        | R::unary
        | R::power
        | R::exponent
        | R::postfix
        | R::primary
        | R::number
        | R::call
        | R::call_head
        | R::paren
        | R::abs
        | R::matrix
        | R::inertia_expr
        | R::neg => (EXPRESSION, "an expression"),
        R::ident | R::coord_name => (2, "a name"),
        R::add_op | R::mul_op | R::pow_op | R::primes | R::component | R::index => (3, "an operator"),
        R::string | R::string_body => (4, "a string in double quotes"),
        R::coord_unit | R::unit | R::unit_power | R::unit_name => (4, "a unit"),
        R::EOI => (6, "end of line"),
        _ => (5, token_phrase(rule)?),
    };
    Some((rank, phrase.to_string()))
}

/// The words for a token rule: `` `mass` ``, `` `=` ``, "a name".
fn token_phrase(rule: Rule) -> Option<&'static str> {
    use Rule as R;
    Some(match rule {
        R::ident => "a name",
        R::eq | R::fixed_momentum => "`=`",
        R::comma => "`,`",
        R::colon => "`:`",
        R::lparen => "`(`",
        R::rparen => "`)`",
        R::lbracket => "`[`",
        R::rbracket => "`]`",
        R::inertia_rotated => "`rotated`",
        R::inertia_about => "`about`",
        R::shape_size | R::shape_word => "a size (`length`, `radius`, `height`, `sides`, `size`)",
        R::point_mass => "`(mass, position)`",
        R::bar => "`|`",
        R::dotdot => "`..`",
        R::velocity_mark => "`'`",
        R::sim_dt => "`dt`",
        R::sim_method => "`method`",
        R::sim_rtol => "`rtol`",
        R::sim_atol => "`atol`",
        R::canonical_flag => "`canonical`",
        R::full_flag => "`full`",
        R::sim_inputs => "`with`",
        R::input_stmt => "`input`",
        R::linearize_at => "`at`",
        R::grid_flag => "`grid`",
        R::plot_against => "`vs`",
        R::plot_range => "`from`",
        R::section_count => "`n`",
        R::section_plot => "`plot`",
        R::overlay_energy => "`energy`",
        R::overlay_grid => "`grid`",
        R::overlay_axes => "`vs`",
        R::spectrum_flag => "`spectrum`",
        R::plot_lyapunov => "`lyapunov`",
        R::plot_file | R::sweep_csv => "`to`",
        R::sweep_steps => "`steps`",
        R::subject_to => "`subject`",
        R::extremize_mesh => "`mesh`",
        R::extremize_tol => "`tol`",
        R::free_end => "`free`",
        R::sweep_plot => "`plot`",
        R::anim_fps => "`fps`",
        R::anim_duration => "`duration`",
        R::body_angle => "`angle`",
        R::body_euler => "`euler`",
        R::body_rotation => "`rotation`",
        R::body_assign => "a body's initial value",
        R::member_argument => "`(`",
        R::euler_order => "`order`",
        _ => return keyword(rule).map(|(_, quoted)| quoted),
    })
}

/// A keyword rule's word, bare and quoted.
pub(super) fn keyword(rule: Rule) -> Option<(&'static str, &'static str)> {
    use Rule as R;
    Some(match rule {
        R::kw_param => ("param", "`param`"),
        R::kw_coord => ("coord", "`coord`"),
        R::kw_let => ("let", "`let`"),
        R::kw_fn => ("fn", "`fn`"),
        R::kw_use => ("use", "`use`"),
        R::kw_particle => ("particle", "`particle`"),
        R::kw_gravity => ("gravity", "`gravity`"),
        R::kw_body => ("body", "`body`"),
        R::kw_constraint => ("constraint", "`constraint`"),
        R::kw_force => ("force", "`force`"),
        R::kw_dissipation => ("dissipation", "`dissipation`"),
        R::kw_torque => ("torque", "`torque`"),
        R::kw_init => ("init", "`init`"),
        R::kw_along => ("along", "`along`"),
        R::kw_extremize => ("extremize", "`extremize`"),
        R::kw_free => ("free", "`free`"),
        R::kw_subject => ("subject", "`subject`"),
        R::kw_as => ("as", "`as`"),
        R::kw_mesh => ("mesh", "`mesh`"),
        R::kw_tol => ("tol", "`tol`"),
        R::kw_eom => ("eom", "`eom`"),
        R::kw_lagrangian => ("lagrangian", "`lagrangian`"),
        R::kw_hamiltonian => ("hamiltonian", "`hamiltonian`"),
        R::kw_momenta => ("momenta", "`momenta`"),
        R::kw_conserved => ("conserved", "`conserved`"),
        R::kw_equilibria => ("equilibria", "`equilibria`"),
        R::kw_modes => ("modes", "`modes`"),
        R::kw_linearize => ("linearize", "`linearize`"),
        R::kw_full => ("full", "`full`"),
        R::kw_input => ("input", "`input`"),
        R::kw_with => ("with", "`with`"),
        R::kw_simulate => ("simulate", "`simulate`"),
        R::kw_plot => ("plot", "`plot`"),
        R::kw_animate => ("animate", "`animate`"),
        R::kw_set => ("set", "`set`"),
        R::kw_export => ("export", "`export`"),
        R::kw_print => ("print", "`print`"),
        R::kw_mass => ("mass", "`mass`"),
        R::kw_at => ("at", "`at`"),
        R::kw_inertia => ("inertia", "`inertia`"),
        R::kw_angle => ("angle", "`angle`"),
        R::kw_euler => ("euler", "`euler`"),
        R::kw_order => ("order", "`order`"),
        R::kw_principal => ("principal", "`principal`"),
        R::kw_of => ("of", "`of`"),
        R::kw_particles => ("particles", "`particles`"),
        R::kw_rotated => ("rotated", "`rotated`"),
        R::kw_rotation => ("rotation", "`rotation`"),
        R::kw_about => ("about", "`about`"),
        R::kw_on => ("on", "`on`"),
        R::kw_in => ("in", "`in`"),
        R::kw_inf => ("inf", "`inf`"),
        R::kw_start => ("start", "`start`"),
        R::kw_integral => ("integral", "`integral`"),
        R::kw_events => ("events", "`events`"),
        R::kw_period => ("period", "`period`"),
        R::kw_poincare => ("poincare", "`poincare`"),
        R::kw_n => ("n", "`n`"),
        R::kw_energy => ("energy", "`energy`"),
        R::kw_lyapunov => ("lyapunov", "`lyapunov`"),
        R::kw_spectrum => ("spectrum", "`spectrum`"),
        R::kw_sweep => ("sweep", "`sweep`"),
        R::kw_steps => ("steps", "`steps`"),
        R::kw_until => ("until", "`until`"),
        R::kw_rising => ("rising", "`rising`"),
        R::kw_falling => ("falling", "`falling`"),
        R::kw_end => ("end", "`end`"),
        R::kw_t => ("t", "`t`"),
        R::kw_equilibrium => ("equilibrium", "`equilibrium`"),
        R::kw_dt => ("dt", "`dt`"),
        R::kw_method => ("method", "`method`"),
        R::kw_rtol => ("rtol", "`rtol`"),
        R::kw_atol => ("atol", "`atol`"),
        R::kw_canonical => ("canonical", "`canonical`"),
        R::kw_vs => ("vs", "`vs`"),
        R::kw_to => ("to", "`to`"),
        R::kw_from => ("from", "`from`"),
        R::kw_phase => ("phase", "`phase`"),
        R::kw_grid => ("grid", "`grid`"),
        R::kw_aspect => ("aspect", "`aspect`"),
        R::kw_equal => ("equal", "`equal`"),
        R::kw_potential => ("potential", "`potential`"),
        R::kw_fps => ("fps", "`fps`"),
        R::kw_duration => ("duration", "`duration`"),
        R::kw_frame => ("frame", "`frame`"),
        R::kw_rotating => ("rotating", "`rotating`"),
        R::kw_accelerating => ("accelerating", "`accelerating`"),
        R::kw_fictitious => ("fictitious", "`fictitious`"),
        _ => return None,
    })
}

/// What stands at an error position.
struct Found {
    /// How it is described: "end of line", "`x`", "a string".
    description: String,
    /// Its length in bytes (0 at the end of the line).
    len: usize,
    /// The word there, if it is a name.
    word: Option<String>,
}

impl Found {
    /// Describes the token starting at byte `at` of `piece`.
    fn at(piece: &str, at: usize) -> Found {
        let rest = &piece[at..];
        let Some(first) = rest.trim_end_matches([' ', '\t', '\r']).chars().next() else {
            return Found { description: "end of line".into(), len: 0, word: None };
        };
        let name_char = |c: char| c.is_alphanumeric() || c == '_';
        if first.is_alphabetic() || first == '_' || first.is_ascii_digit() {
            let len = rest.find(|c: char| !name_char(c)).unwrap_or(rest.len());
            let word = &rest[..len];
            let is_name = !first.is_ascii_digit();
            Found { description: format!("`{word}`"), len, word: is_name.then(|| word.to_string()) }
        } else if first == '"' {
            let len = rest[1..].find('"').map_or(1, |end| end + 2);
            Found { description: "a string".into(), len, word: None }
        } else {
            let invisible = first.is_control() || first.is_whitespace() || first == '\u{feff}';
            let shown = if invisible { first.escape_unicode().to_string() } else { first.to_string() };
            Found { description: format!("`{shown}`"), len: first.len_utf8(), word: None }
        }
    }
}

/// The token just before an error at the end of a line, for "after `…`".
fn previous_token(before: &str) -> Option<&str> {
    let before = before.trim_end_matches([' ', '\t', '\r']);
    let last = before.chars().next_back()?;
    let word_char = |c: char| c.is_alphanumeric() || c == '_' || c == '.';
    let start = if word_char(last) {
        before.rfind(|c: char| !word_char(c)).map_or(0, |i| i + before[i..].chars().next().map_or(1, char::len_utf8))
    } else {
        before.len() - last.len_utf8()
    };
    Some(&before[start..])
}

/// "a", "a or b", "a, b or c".
fn join_or(words: &[String]) -> String {
    match words {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// The candidate closest to `word` by edit distance, if it is a likely typo.
pub(super) fn closest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    if word.len() < 2 || word.len() > 24 {
        return None;
    }
    let limit = if word.chars().count() <= 3 { 1 } else { 2 };
    candidates
        .iter()
        .map(|&candidate| (edit_distance(word, candidate), candidate))
        .filter(|&(distance, _)| distance > 0 && distance <= limit)
        .min()
        .map(|(_, candidate)| candidate)
}
