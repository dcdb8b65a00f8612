//! Diagnostics as text: the only user of ariadne.
//!
//! Each diagnostic renders as a header (`error: …` or `warning: …`), the
//! location `NAME:LINE:COL` (1-based, columns in characters), the source line
//! with the offending bytes underlined, its secondary labels, and one
//! `hint: …` line per hint. Spans are byte ranges (`IndexType::Byte`).

use std::collections::HashMap;
use std::fmt;
use std::ops::Range;

use ariadne::{Cache, Color, Config, Fmt, IndexType, Label, Report, ReportKind, Source};

use super::diagnostic::{Diagnostic, Diagnostics, Severity};
use super::source::{SourceId, Sources};
use super::span::Span;

/// Renders every diagnostic, in order, separated by blank lines. `colour`
/// adds terminal colours (pass `true` only when writing to a terminal).
pub fn render(sources: &Sources, diagnostics: &Diagnostics, colour: bool) -> String {
    let mut cache = SourceCache { sources, loaded: HashMap::new() };
    let rendered: Vec<String> =
        diagnostics.0.iter().map(|diagnostic| render_one(&mut cache, diagnostic, colour)).collect();
    rendered.join("\n")
}

/// `NAME:LINE:COL` of the start of a span (1-based; the column counts characters).
pub fn render_plain_location(sources: &Sources, span: Span) -> String {
    let (line, column) = sources.line_col(span.source, span.start as usize);
    format!("{}:{line}:{column}", sources.get(span.source).name)
}

/// Serves source texts to ariadne, prepared so that its idea of lines agrees
/// with [`Sources::line_col`].
struct SourceCache<'a> {
    /// Where the texts come from.
    sources: &'a Sources,
    /// Texts already prepared for ariadne.
    loaded: HashMap<SourceId, Source<String>>,
}

impl Cache<SourceId> for SourceCache<'_> {
    type Storage = String;

    fn fetch(&mut self, id: &SourceId) -> Result<&Source<String>, impl fmt::Debug> {
        let sources = self.sources;
        let source =
            self.loaded.entry(*id).or_insert_with(|| Source::from(only_newlines_break(&sources.get(*id).text)));
        Ok::<_, std::convert::Infallible>(source)
    }

    fn display<'b>(&self, id: &'b SourceId) -> Option<impl fmt::Display + 'b> {
        Some(self.sources.get(*id).name.clone())
    }
}

/// Replaces the characters ariadne treats as line breaks, other than `\n`
/// (and the `\r` of `\r\n`), by characters of the same byte length that do
/// not break lines. Byte offsets and character counts are unchanged.
fn only_newlines_break(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        out.push(match c {
            '\r' if chars.peek() == Some(&'\n') => '\r',
            '\r' | '\x0B' | '\x0C' => ' ',
            '\u{85}' => '\u{A0}',
            '\u{2028}' | '\u{2029}' => '\u{2027}',
            c => c,
        });
    }
    out
}

/// A span as ariadne wants it, clamped to the text and to character
/// boundaries, and at least one character wide where the text allows.
fn ariadne_span(sources: &Sources, span: Span) -> (SourceId, Range<usize>) {
    let text = &sources.get(span.source).text;
    // Ariadne shows the very end of a text that ends in a newline on its last
    // line; so does this, by pointing at that newline.
    let last = if text.ends_with('\n') { text.len() - 1 } else { text.len() };
    let start = text.floor_char_boundary((span.start as usize).min(last));
    let mut end = text.floor_char_boundary((span.end as usize).max(start));
    if end == start {
        end = text[start..].chars().next().map_or(start, |c| start + c.len_utf8());
    }
    (span.source, start..end)
}

/// Renders one diagnostic.
fn render_one(cache: &mut SourceCache<'_>, diagnostic: &Diagnostic, colour: bool) -> String {
    let (word, tint) = match diagnostic.severity {
        Severity::Error => ("error", Color::Red),
        Severity::Warning => ("warning", Color::Yellow),
    };
    let mut out = match diagnostic.span {
        Some(span) => render_located(cache, diagnostic, span, (word, tint), colour),
        None if colour => format!("{}: {}\n", word.fg(tint), diagnostic.message),
        None => format!("{word}: {}\n", diagnostic.message),
    };
    for hint in &diagnostic.hints {
        let prefix = if colour { format!("{}", "hint".fg(Color::Cyan)) } else { "hint".to_string() };
        out.push_str(&format!("{prefix}: {hint}\n"));
    }
    out
}

/// Renders a diagnostic that has a location, through ariadne.
fn render_located(
    cache: &mut SourceCache<'_>,
    diagnostic: &Diagnostic,
    span: Span,
    (word, tint): (&str, Color),
    colour: bool,
) -> String {
    let sources = cache.sources;
    let config = Config::default().with_index_type(IndexType::Byte).with_color(colour);
    let paint = |label: Label<(SourceId, Range<usize>)>, wanted| if colour { label.with_color(wanted) } else { label };
    let primary = ariadne_span(sources, span);
    // Ariadne underlines only labels with a message: the primary label says
    // what the diagnostic says, unless a label at the same place says more.
    let same_place = diagnostic.labels.iter().find(|label| ariadne_span(sources, label.span) == primary);
    let primary_message = same_place.map_or(diagnostic.message.as_str(), |label| label.message.as_str());
    let mut report = Report::build(ReportKind::Custom(word, tint), primary.clone())
        .with_config(config)
        .with_message(&diagnostic.message)
        .with_label(paint(Label::new(primary.clone()).with_message(primary_message), tint).with_order(0));
    for (order, label) in (1..).zip(&diagnostic.labels) {
        let label_span = ariadne_span(sources, label.span);
        if label_span != primary {
            let label = paint(Label::new(label_span).with_message(&label.message), Color::Blue);
            report.add_label(label.with_order(order));
        }
    }
    let mut bytes = Vec::new();
    // Writing into a Vec cannot fail, and the cache always finds its sources.
    if report.finish().write(&mut *cache, &mut bytes).is_err() {
        return format!("{word}: {}\n --> {}\n", diagnostic.message, render_plain_location(sources, span));
    }
    let text = String::from_utf8_lossy(&bytes);
    // Ariadne colours a custom report kind even with colour off; drop those escapes.
    if colour { text.into_owned() } else { strip_colour(&text) }
}

/// Removes terminal colour sequences (`ESC [ … m`).
fn strip_colour(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("\x1b[") {
        out.push_str(&rest[..start]);
        let sequence = &rest[start + 2..];
        rest = match sequence.find(|c: char| !(c.is_ascii_digit() || c == ';')) {
            Some(end) if sequence[end..].starts_with('m') => &sequence[end + 1..],
            _ => sequence,
        };
    }
    out.push_str(rest);
    out
}
