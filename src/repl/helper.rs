//! The line editor's helper: tab completion (commands and keywords from the
//! help table, the model's own names, functions, and the options of the
//! command being typed), usage hints, a validator that keeps reading while a
//! statement is unfinished, and where the history file lives.

use std::borrow::Cow;
use std::path::PathBuf;

use rustyline::completion::{Completer, FilenameCompleter, Pair};
use rustyline::highlight::{CmdKind, Highlighter};
use rustyline::hint::{Hint, Hinter};
use rustyline::validate::{ValidationContext, ValidationResult, Validator};
use rustyline::{Context, Helper};

use super::help::{ENTRIES, Kind};

/// Completion, hints and multi-line validation for the REPL.
#[derive(Helper)]
pub struct MechHelper {
    /// The names the current model defines (coordinates, parameters, …).
    names: Vec<String>,
    /// Whether hints are dimmed with ANSI escapes.
    colour: bool,
    /// Completes the path after `:load`.
    files: FilenameCompleter,
}

/// A hint shown after the cursor: the rest of a command's usage, or the
/// rest of the only word that completes what is typed.
pub struct UsageHint {
    /// What is shown.
    display: String,
    /// What Right-arrow inserts, if anything.
    completion: Option<String>,
}

impl MechHelper {
    /// A helper with no model names yet; `colour` dims the hints.
    pub fn new(colour: bool) -> MechHelper {
        MechHelper { names: Vec::new(), colour, files: FilenameCompleter::new() }
    }

    /// Replaces the model names offered by completion (after each line).
    pub fn set_names(&mut self, names: Vec<String>) {
        self.names = names;
    }

    /// The completions of the word before `pos`: its start and the
    /// candidates, sorted (file names after `:load` are not included here).
    pub fn candidates(&self, line: &str, pos: usize) -> (usize, Vec<String>) {
        let pos = floor_char_boundary(line, pos);
        let start = word_start(line, pos);
        let prefix = &line[start..pos];
        let before = line[..start].trim_start();
        let mut words: Vec<String> = if before.is_empty() {
            first_words(prefix.starts_with(':'))
        } else if first_word(before) == ":help" {
            ENTRIES.iter().map(|e| e.name.to_string()).collect()
        } else if first_word(before).starts_with(':') {
            Vec::new()
        } else {
            self.expression_words(before)
        };
        words.retain(|w| w.starts_with(prefix));
        words.sort();
        words.dedup();
        (start, words)
    }

    /// Names that may appear inside a statement or command starting with `before`.
    fn expression_words(&self, before: &str) -> Vec<String> {
        let mut words: Vec<String> = self.names.clone();
        words.extend(crate::session::function_names().map(str::to_string));
        words.extend(["pi", "t"].map(str::to_string));
        let methods = crate::syntax::ast::Method::ALL.map(|m| m.name());
        let options: &[&str] = match first_word(before) {
            "simulate" if last_word(before) == "method" => &methods,
            "simulate" => &["dt", "method", "rtol", "atol", "canonical"],
            "plot" => &["vs", "to", "phase", "potential", "grid", "from"],
            "animate" => &["fps", "duration"],
            "equilibria" => &["in"],
            "coord" => &["angle"],
            "particle" => &["mass", "at"],
            "body" => &["mass", "at", "inertia", "angle", "euler"],
            "force" => &["on", "at"],
            _ => &[],
        };
        words.extend(options.iter().map(|w| w.to_string()));
        words
    }
}

/// What may start a line: statements, commands, `T`/`V`, or the `:` commands.
fn first_words(colon: bool) -> Vec<String> {
    let mut words: Vec<String> = ENTRIES
        .iter()
        .filter(
            |e| if colon { matches!(e.kind, Kind::Repl(_)) } else { matches!(e.kind, Kind::Statement | Kind::Command) },
        )
        .map(|e| e.name.to_string())
        .collect();
    if !colon {
        words.extend(["T", "V"].map(str::to_string));
    }
    words
}

/// The first whitespace-separated word of `text`.
fn first_word(text: &str) -> &str {
    text.split_whitespace().next().unwrap_or("")
}

/// The last whitespace-separated word of `text`.
fn last_word(text: &str) -> &str {
    text.split_whitespace().last().unwrap_or("")
}

/// Where the name ending at `pos` starts (a leading `:` belongs to it when
/// it starts the line).
fn word_start(line: &str, pos: usize) -> usize {
    let start = line[..pos].char_indices().rev().take_while(|(_, c)| c.is_alphanumeric() || *c == '_').last();
    let start = start.map_or(pos, |(i, _)| i);
    if line[..start].ends_with(':') && line[..start - 1].trim().is_empty() { start - 1 } else { start }
}

/// The largest char boundary at or below `pos`.
fn floor_char_boundary(line: &str, pos: usize) -> usize {
    let mut pos = pos.min(line.len());
    while !line.is_char_boundary(pos) {
        pos -= 1;
    }
    pos
}

impl Completer for MechHelper {
    type Candidate = Pair;

    fn complete(&self, line: &str, pos: usize, ctx: &Context<'_>) -> rustyline::Result<(usize, Vec<Pair>)> {
        if first_word(line) == ":load" && line.trim_start().len() > ":load".len() {
            return self.files.complete(line, pos, ctx);
        }
        let (start, words) = self.candidates(line, pos);
        Ok((start, words.into_iter().map(|w| Pair { display: w.clone(), replacement: w }).collect()))
    }
}

impl Hint for UsageHint {
    fn display(&self) -> &str {
        &self.display
    }

    fn completion(&self) -> Option<&str> {
        self.completion.as_deref()
    }
}

impl Hinter for MechHelper {
    type Hint = UsageHint;

    fn hint(&self, line: &str, pos: usize, _ctx: &Context<'_>) -> Option<UsageHint> {
        if pos < line.len() || line.contains('\n') {
            return None;
        }
        let trimmed = line.trim_start();
        // Only the first word is typed, completely, then a space: show the usage.
        if let Some(word) = trimmed.strip_suffix(' ').filter(|w| !w.contains(char::is_whitespace)) {
            let entry = ENTRIES.iter().find(|e| e.name == word && e.kind != Kind::Topic)?;
            let rest = entry.usage.strip_prefix(word)?.trim_start();
            let rest = rest.split("   ").next().unwrap_or(rest);
            return (!rest.is_empty()).then(|| UsageHint { display: rest.to_string(), completion: None });
        }
        // A prefix of exactly one command or statement keyword: show the rest.
        if trimmed.is_empty() || trimmed.contains(char::is_whitespace) {
            return None;
        }
        let (_, words) = self.candidates(line, pos);
        match words.as_slice() {
            [only] if trimmed.len() >= 2 && only.len() > trimmed.len() => {
                let rest = only[trimmed.len()..].to_string();
                Some(UsageHint { display: rest.clone(), completion: Some(rest) })
            }
            _ => None,
        }
    }
}

impl Highlighter for MechHelper {
    fn highlight_hint<'h>(&self, hint: &'h str) -> Cow<'h, str> {
        if self.colour { Cow::Owned(format!("\x1b[2m{hint}\x1b[0m")) } else { Cow::Borrowed(hint) }
    }

    fn highlight_char(&self, _line: &str, _pos: usize, _kind: CmdKind) -> bool {
        false
    }
}

impl Validator for MechHelper {
    fn validate(&self, ctx: &mut ValidationContext) -> rustyline::Result<ValidationResult> {
        let input = ctx.input();
        if input.trim_start().starts_with(':') || !crate::syntax::parser::ends_inside_statement(input) {
            Ok(ValidationResult::Valid(None))
        } else {
            Ok(ValidationResult::Incomplete)
        }
    }
}

/// The history file: `$MECH_HISTORY` if set, else
/// `$XDG_DATA_HOME/mech/history`, else `~/.local/share/mech/history`; `None`
/// when there is no home directory.
pub fn history_path() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(path) = var("MECH_HISTORY") {
        return Some(path);
    }
    let data = var("XDG_DATA_HOME")
        .filter(|p| p.is_absolute())
        .or_else(|| var("HOME").map(|home| home.join(".local").join("share")))?;
    Some(data.join("mech").join("history"))
}
