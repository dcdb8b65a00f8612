//! Diagnostics as data: a message, a primary span, secondary labels and hints.
//! Every stage error converts into [`Diagnostic`]; only `render.rs` turns
//! them into text.

use super::span::Span;

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The input cannot be used as it is.
    Error,
    /// The input was used, but something was changed or looks wrong.
    Warning,
}

/// A secondary source location with a short message.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Where.
    pub span: Span,
    /// What is there (lowercase, no trailing period).
    pub message: String,
}

/// A stable, machine-readable name for a kind of problem (`unknown-name`,
/// `singular-mass-matrix`): what programs (the Python package, editors,
/// the REPL deciding that a model is merely unfinished) match on, since
/// messages may be reworded. Each stage's error type names its own codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Code(pub &'static str);

impl Code {
    /// The code as text.
    pub fn as_str(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// One problem found in the input.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The kind of problem, when it has a stable code.
    pub code: Option<Code>,
    /// The main location, when the problem has one.
    pub span: Option<Span>,
    /// The message: lowercase, no trailing period, in physics words.
    pub message: String,
    /// Further locations that explain the problem.
    pub labels: Vec<Label>,
    /// Suggestions, each rendered as `hint: …`.
    pub hints: Vec<String>,
}

impl Diagnostic {
    /// An error at a span.
    pub fn error(span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code: None,
            span: Some(span),
            message: message.into(),
            labels: Vec::new(),
            hints: Vec::new(),
        }
    }

    /// An error that has no source location.
    pub fn error_unlocated(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code: None,
            span: None,
            message: message.into(),
            labels: Vec::new(),
            hints: Vec::new(),
        }
    }

    /// A warning at a span.
    pub fn warning(span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(span, message) }
    }

    /// Adds a secondary label.
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label { span, message: message.into() });
        self
    }

    /// Adds a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hints.push(hint.into());
        self
    }

    /// Sets the stable code.
    pub fn with_code(mut self, code: Code) -> Diagnostic {
        self.code = Some(code);
        self
    }

    /// Puts an unlocated diagnostic at `span` (the command that failed); a
    /// located one keeps its place.
    pub fn located_at(mut self, span: Span) -> Diagnostic {
        if self.span.is_none() {
            self.span = Some(span);
        }
        self
    }
}

/// The message (and hints), without the source location: what an error
/// shows where the sources are not at hand (`Box<dyn Error>` in an
/// embedding program). `syntax::render` shows it with the source.
impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)?;
        for hint in &self.hints {
            write!(f, " (hint: {hint})")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}

/// Many diagnostics: stages report every error they find, not just the first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// No diagnostics.
    pub fn new() -> Diagnostics {
        Diagnostics(Vec::new())
    }

    /// Appends one.
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }

    /// True when at least one is an error.
    pub fn has_errors(&self) -> bool {
        self.0.iter().any(|d| d.severity == Severity::Error)
    }

    /// True when there are none at all.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether some diagnostic has this code.
    pub fn has_code(&self, code: Code) -> bool {
        self.0.iter().any(|d| d.code == Some(code))
    }
}

/// The errors, one per line, without source locations (see [`Diagnostic`]'s `Display`).
impl std::fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            match d.severity {
                Severity::Error => write!(f, "error: {d}")?,
                Severity::Warning => write!(f, "warning: {d}")?,
            }
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Diagnostics {
        Diagnostics(vec![d])
    }
}

/// Adds a span to a span-less error from a lower stage (`symbolic`, `numeric`, `jit`).
pub trait At<T> {
    /// Turns the error into a located [`Diagnostic`].
    fn at(self, span: Span) -> Result<T, Diagnostic>;
}

impl<T, E: std::fmt::Display> At<T> for Result<T, E> {
    fn at(self, span: Span) -> Result<T, Diagnostic> {
        self.map_err(|e| Diagnostic::error(span, e.to_string()))
    }
}

/// A number as messages and tables show it: up to 6 significant digits,
/// scientific outside [1e-4, 1e6), never `-0`.
pub fn format_number(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-4) {
        format!("{x:.6e}")
    } else {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".to_string() } else { s.to_string() }
    }
}

/// Levenshtein distance between two short words, in characters: the one
/// measure behind every "did you mean" hint (keywords, names, help topics).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}
