//! The layout pre-pass: blanks comments and continued newlines byte for
//! byte (so spans stay exact), splits the text into statements, and rejects
//! unbalanced or absurdly deep brackets before pest runs (see the header of
//! `grammar/mech.pest` for the rules).

use std::ops::Range;

use super::super::diagnostic::Diagnostic;
use super::super::source::SourceId;
use super::super::span::Span;
use super::{COMMAND_KEYWORDS, STATEMENT_KEYWORDS};

/// The text as pest sees it (comments and continued newlines blanked, same
/// length as the original) and the statements found in it.
pub(super) struct Layout {
    /// The blanked text: byte offsets are those of the original.
    pub(super) text: String,
    /// Statements in order, each a range of `text` without its newline.
    pub(super) statements: Vec<Statement>,
}

/// One top-level statement of a [`Layout`].
pub(super) struct Statement {
    /// Its bytes in the text.
    pub(super) range: Range<usize>,
    /// A problem found by the pre-pass; pest is not run on such a statement.
    pub(super) problem: Option<Diagnostic>,
}

/// Tracks the brackets, bars and minuses of the statement being scanned.
struct Nesting {
    /// Open `(` in this statement, matched or not.
    parens: usize,
    /// Open `|`, guessed from context (a bar opens where an operand may start).
    bars: usize,
    /// Unary minuses in a row.
    minus_run: usize,
    /// The last byte that was not whitespace, if any.
    last: Option<u8>,
    /// Whether a problem was already recorded for this statement.
    reported: bool,
    /// The most brackets and bars allowed open at once, and unary minuses in a row.
    limit: usize,
}

impl Layout {
    /// Runs the pre-pass over `original`.
    pub(super) fn new(original: &str, id: SourceId, max_nesting: usize) -> Layout {
        let mut bytes = original.as_bytes().to_vec();
        // A byte-order mark some editors write is blanked like whitespace.
        if bytes.starts_with("\u{feff}".as_bytes()) {
            bytes[..3].fill(b' ');
        }
        let (unclosed, mut problems) = blank_comments_and_pair(&mut bytes, id);
        let mut statements = Vec::new();
        let mut depth = 0usize;
        let mut nesting = Nesting::new(max_nesting);
        let mut in_string = false;
        let mut start = 0;
        for i in 0..bytes.len() {
            let byte = bytes[i];
            if in_string && byte != b'\n' {
                in_string = byte != b'"';
                continue;
            }
            in_string = false;
            match byte {
                b'\n' => {
                    let continues = matches!(nesting.last, Some(b'+' | b'-' | b'*' | b'/' | b'^' | b','));
                    if (depth > 0 || continues) && !starts_statement(&bytes[i + 1..]) {
                        bytes[i] = b' ';
                    } else {
                        statements.push(start..i);
                        start = i + 1;
                        nesting = Nesting::new(max_nesting);
                    }
                    continue;
                }
                b' ' | b'\t' | b'\r' => continue,
                b'"' => in_string = true,
                b'(' => {
                    depth += usize::from(unclosed.binary_search(&i).is_err());
                    nesting.parens += 1;
                }
                b')' => {
                    depth = depth.saturating_sub(1);
                    nesting.parens = nesting.parens.saturating_sub(1);
                }
                // A matrix's rows may go on several lines; an unclosed `[`
                // is the grammar's to report.
                b'[' => {
                    depth += 1;
                    nesting.parens += 1;
                }
                b']' => {
                    depth = depth.saturating_sub(1);
                    nesting.parens = nesting.parens.saturating_sub(1);
                }
                b'|' if nesting.opens_operand() => nesting.bars += 1,
                b'|' => nesting.bars = nesting.bars.saturating_sub(1),
                _ => {}
            }
            nesting.minus_run = if byte == b'-' { nesting.minus_run + 1 } else { 0 };
            if let Some(hint) = nesting.too_deep() {
                let message = "expression is nested too deeply";
                problems.push((i, Diagnostic::error(Span::new(id, i, i + 1), message).with_hint(hint)));
                nesting.reported = true;
            }
            // An opening bar is remembered as `(` so that `||x||` nests twice.
            let opening_bar = byte == b'|' && nesting.opens_operand();
            nesting.last = Some(if opening_bar { b'(' } else { byte });
        }
        statements.push(start..bytes.len());
        problems.sort_by_key(|(position, _)| *position);
        let text = String::from_utf8(bytes)
            .expect("layout: only ASCII bytes and whole comments are blanked, so the text stays UTF-8");
        let mut problems = problems.into_iter().peekable();
        let statements = statements
            .into_iter()
            .filter_map(|range| {
                let mut problem = None;
                while let Some((_, diagnostic)) = problems.next_if(|(at, _)| *at < range.end) {
                    problem.get_or_insert(diagnostic);
                }
                let blank = text[range.clone()].trim_matches([' ', '\t', '\r']).is_empty();
                (!blank || problem.is_some()).then_some(Statement { range, problem })
            })
            .collect();
        Layout { text, statements }
    }
}

/// Whether `text` stops in the middle of a statement, by the same rules
/// that join lines: a `(` is still open, or the last line ends in a binary
/// operator or a comma (comments and strings aside). A line that starts with
/// a statement or command keyword starts afresh, as when the parser lays out lines. The
/// REPL asks for another line while this holds.
pub fn ends_inside_statement(text: &str) -> bool {
    let bytes = text.as_bytes();
    let (mut open, mut last) = (0usize, None::<u8>);
    let (mut in_string, mut in_comment) = (false, false);
    for (i, &byte) in bytes.iter().enumerate() {
        if byte == b'\n' {
            let continues = open > 0 || matches!(last, Some(b'+' | b'-' | b'*' | b'/' | b'^' | b','));
            if !continues || starts_statement(&bytes[i + 1..]) {
                (open, last) = (0, None);
            }
            (in_string, in_comment) = (false, false);
            continue;
        }
        if in_comment {
            continue;
        }
        if in_string {
            in_string = byte != b'"';
            last = Some(byte);
            continue;
        }
        match byte {
            b' ' | b'\t' | b'\r' => continue,
            b'#' => {
                in_comment = true;
                continue;
            }
            b'"' => in_string = true,
            b'(' | b'[' => open += 1,
            b')' | b']' => open = open.saturating_sub(1),
            _ => {}
        }
        last = Some(byte);
    }
    !in_string && (open > 0 || matches!(last, Some(b'+' | b'-' | b'*' | b'/' | b'^' | b',')))
}

impl Nesting {
    /// The state at the start of a statement.
    fn new(limit: usize) -> Nesting {
        Nesting { parens: 0, bars: 0, minus_run: 0, last: None, reported: false, limit }
    }

    /// Whether an operand may start here, so that a `|` opens a norm.
    fn opens_operand(&self) -> bool {
        matches!(self.last, None | Some(b'+' | b'-' | b'*' | b'/' | b'^' | b',' | b'(' | b'=' | b':' | b'.'))
    }

    /// A hint if the statement has just become too deep to parse safely.
    fn too_deep(&self) -> Option<String> {
        let limit = self.limit;
        if self.reported {
            None
        } else if self.parens + self.bars > limit {
            Some(format!("more than {limit} brackets and bars are open here; name inner parts with `let`"))
        } else if self.minus_run > limit {
            Some(format!("more than {limit} minus signs in a row"))
        } else {
            None
        }
    }
}

/// First pass: blanks comments, pairs parentheses, and finds unclosed
/// strings. Returns the positions of `(` never closed (ascending) and the
/// problems found, each with its position.
fn blank_comments_and_pair(bytes: &mut [u8], id: SourceId) -> (Vec<usize>, Vec<(usize, Diagnostic)>) {
    let (mut open, mut unclosed) = (Vec::new(), Vec::new());
    let mut problems = Vec::new();
    let mut string_start = None;
    let mut in_comment = false;
    let unclosed_string = |at: usize| {
        let span = Span::new(id, at, at + 1);
        (at, Diagnostic::error(span, "unclosed string").with_hint("end the string with `\"` on the same line"))
    };
    for i in 0..bytes.len() {
        let byte = bytes[i];
        // A line that starts with a keyword starts a statement, so brackets
        // still open before it were never closed.
        if byte == b'\n' && string_start.is_none() && !open.is_empty() && starts_statement(&bytes[i + 1..]) {
            unclosed.append(&mut open);
        }
        if in_comment {
            in_comment = byte != b'\n';
            if in_comment {
                bytes[i] = b' ';
            }
        } else if let Some(at) = string_start {
            if byte == b'\n' {
                problems.push(unclosed_string(at));
            }
            if byte == b'"' || byte == b'\n' {
                string_start = None;
            }
        } else {
            match byte {
                b'#' => {
                    in_comment = true;
                    bytes[i] = b' ';
                }
                b'"' => string_start = Some(i),
                b'(' => open.push(i),
                b')' if open.pop().is_none() => {
                    let diagnostic = Diagnostic::error(Span::new(id, i, i + 1), "unmatched `)`")
                        .with_hint("remove it, or add the `(` it closes");
                    problems.push((i, diagnostic));
                }
                _ => {}
            }
        }
    }
    problems.extend(string_start.map(unclosed_string));
    unclosed.append(&mut open);
    for &at in &unclosed {
        let diagnostic = Diagnostic::error(Span::new(id, at, at + 1), "unclosed `(`")
            .with_label(Span::new(id, at, at + 1), "this `(` is never closed")
            .with_hint("add the missing `)`");
        problems.push((at, diagnostic));
    }
    (unclosed, problems)
}

/// Whether a line (the bytes after a newline) starts with a statement or
/// command keyword; such a line never continues the one before.
fn starts_statement(line: &[u8]) -> bool {
    let line = line.trim_ascii_start();
    let end = line.iter().position(|b| !(b.is_ascii_alphanumeric() || *b == b'_')).unwrap_or(line.len());
    let boundary = line.get(end).is_none_or(|b| b.is_ascii());
    let word = std::str::from_utf8(&line[..end]).unwrap_or_default();
    boundary && (STATEMENT_KEYWORDS.contains(&word) || COMMAND_KEYWORDS.contains(&word))
}
