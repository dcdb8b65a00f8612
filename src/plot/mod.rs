//! Figures and animations written with plotters: PNG by default, SVG when
//! the file name ends in `.svg`, animated GIF for [`write_animation`].
//!
//! This stage knows nothing of models or sessions. It takes typed figure
//! data — polylines with labels and strokes, axis labels, a title, marked
//! points ([`Figure`]); mode shapes ([`ModePanel`]); particle positions per
//! frame ([`Animation`]) — and a path that the caller chose, and writes one
//! file. [`contour::level_sets`] turns a sampled function of two variables
//! into polylines for level-set portraits.
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (the
//! `dejavu` crate) and rasterized by `ab_glyph`, so plots render on a
//! machine with no font packages installed; nothing is read or downloaded
//! at run time.

pub mod animate;
pub mod chart;
pub mod contour;
pub mod font;
pub mod modes;

#[cfg(test)]
mod tests;

use std::path::Path;

pub use animate::{Anchor, Animation, Body, Link, write_animation};
pub use chart::write_figure;
pub use modes::{ModePanel, write_modes};

/// Why a figure could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// The file name does not end in an extension this kind of output can write.
    #[error("cannot write a {kind} to `{path}`: the file name must end in {expected}")]
    UnsupportedFormat {
        /// What was to be written ("plot", "animation").
        kind: &'static str,
        /// The file name given.
        path: String,
        /// The extensions accepted, for the message.
        expected: &'static str,
    },
    /// There is nothing finite to draw.
    #[error("nothing to draw: {0}")]
    Empty(String),
    /// The file could not be created or written.
    #[error("cannot write `{path}`: {reason}")]
    Io {
        /// The file name.
        path: String,
        /// What the operating system said.
        reason: String,
    },
    /// Drawing failed inside plotters (a font or backend problem: always a bug in mech).
    #[error("drawing failed (a bug in mech): {0}")]
    Draw(String),
}

/// The file formats of figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A PNG bitmap.
    Png,
    /// An SVG vector image.
    Svg,
}

impl Format {
    /// The format a figure file name asks for: `.svg` → SVG, `.png` → PNG
    /// (case-insensitive); anything else is an error.
    pub fn for_path(path: &Path) -> Result<Format, PlotError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::UnsupportedFormat {
                kind: "plot",
                path: path.display().to_string(),
                expected: "`.png` or `.svg`",
            }),
        }
    }
}

/// How a series is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// A data curve: the next colour of the palette, 2 px.
    Data,
    /// A background curve (level sets, a family of trajectories): thin and light.
    Faint,
    /// An emphasized curve (a separatrix): dark red, 2 px.
    Highlight,
    /// Points, not a curve (a Poincaré section): a dot of the next colour
    /// of the palette at every point, nothing between them.
    Dots,
    /// The colour of the data curve before it, 2 px, dashed (an unstable branch beside a stable one).
    Dashed,
}

/// One series: polylines sharing a label and a stroke. Non-finite points
/// break a polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend entry; `None` keeps the series out of the legend.
    pub label: Option<String>,
    /// The polylines, each a list of (x, y) points.
    pub paths: Vec<Vec<(f64, f64)>>,
    /// How the series is drawn.
    pub stroke: Stroke,
}

impl Series {
    /// A labelled data curve of one polyline.
    pub fn data(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { label: Some(label.into()), paths: vec![points], stroke: Stroke::Data }
    }
}

/// What a marked point stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerKind {
    /// A stable equilibrium (minimum of a potential, centre of a portrait): a filled dot.
    Stable,
    /// An unstable equilibrium (maximum, saddle): a hollow ring.
    Unstable,
    /// Neither (a flat stationary point): a small square.
    Neutral,
}

/// A marked point with a text label beside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// The label drawn beside the point.
    pub label: String,
    /// The symbol.
    pub kind: MarkerKind,
}

/// A 2-D figure: curves, markers, axis labels and a title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The caption above the chart.
    pub title: String,
    /// The horizontal axis label.
    pub x_label: String,
    /// The vertical axis label.
    pub y_label: String,
    /// The curves, drawn in order (later on top).
    pub series: Vec<Series>,
    /// Marked points, drawn on top of the curves.
    pub markers: Vec<Marker>,
    /// The horizontal range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// The vertical range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// One unit on both axes is the same length on the page (a path in
    /// space): the shorter range is widened about its centre to make it so.
    pub equal_aspect: bool,
}

impl Figure {
    /// An empty figure with a title and axis labels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Figure {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            markers: Vec::new(),
            x_range: None,
            y_range: None,
            equal_aspect: false,
        }
    }
}

/// The size of a figure in pixels (SVG user units).
pub const FIGURE_SIZE: (u32, u32) = (800, 560);

/// Turns any plotters error into [`PlotError::Draw`].
pub(crate) fn draw_error<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Checks that the directory a file is to be written in exists, so the
/// error names the file rather than a backend detail.
pub(crate) fn check_parent(path: &Path) -> Result<(), PlotError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.is_dir() => Err(PlotError::Io {
            path: path.display().to_string(),
            reason: format!("the folder `{}` does not exist", dir.display()),
        }),
        _ => Ok(()),
    }
}

/// The range [lo, hi] of finite values, padded by `pad` of its width; a
/// single value gets a unit-sized (or 10 %) range around it.
pub fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> Option<(f64, f64)> {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return None;
    }
    let width = hi - lo;
    if width <= 1e-12 * lo.abs().max(hi.abs()) || width == 0.0 {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return Some((lo - half, hi + half));
    }
    Some((lo - pad * width, hi + pad * width))
}

/// The vertical range of a curve that may blow up (−1/r or a centrifugal
/// barrier near 0): the full range, unless the extreme 2 % of the values
/// stretch it tenfold; then the middle half of the values widened by 75 %
/// of its height each way (within the full range), and the marked points.
pub fn robust_range(values: &[f64], markers: &[Marker]) -> Option<(f64, f64)> {
    let mut finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    finite.sort_by(f64::total_cmp);
    let full = padded_range(finite.iter().copied().chain(markers.iter().map(|m| m.y)), 0.08)?;
    if finite.is_empty() {
        return Some(full);
    }
    let len = finite.len();
    let k = len / 50;
    let (p_lo, p_hi) = (finite[k], finite[len - 1 - k]);
    if (full.1 - full.0) <= 10.0 * (p_hi - p_lo) || p_hi <= p_lo {
        return Some(full);
    }
    let (q1, q3) = (finite[len / 4], finite[(3 * len) / 4]);
    let widen = 0.75 * (q3 - q1).max(1e-9 * q1.abs().max(q3.abs())).max(f64::MIN_POSITIVE);
    let lo = (q1 - widen).max(finite[0]);
    let hi = (q3 + widen).min(finite[len - 1]);
    padded_range([lo, hi].into_iter().chain(markers.iter().map(|m| m.y)), 0.08)
}

/// A curve of flagged points (a branch and its stability) cut where the
/// flag changes, each piece running to the midpoint between the last point
/// of one kind and the first of the next, so that the pieces join.
pub fn pieces_by_flag(points: &[(f64, f64, bool)]) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut pieces: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    for (i, &(x, y, stable)) in points.iter().enumerate() {
        match pieces.last_mut() {
            Some((kind, piece)) if *kind == stable => piece.push((x, y)),
            _ => {
                let mut piece = Vec::new();
                if i > 0 {
                    let (x0, y0, _) = points[i - 1];
                    let middle = (0.5 * (x0 + x), 0.5 * (y0 + y));
                    if let Some((_, previous)) = pieces.last_mut() {
                        previous.push(middle);
                    }
                    piece.push(middle);
                }
                piece.push((x, y));
                pieces.push((stable, piece));
            }
        }
    }
    pieces
}
