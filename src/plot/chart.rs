//! Drawing a [`Figure`]: one Cartesian chart with a caption, labelled axes,
//! a light grid, the series (clipped to the chart), marked points with
//! labels, and a legend when more than one series is labelled.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font::{FAMILY, ensure_registered};
use super::{
    FIGURE_SIZE, Figure, Format, MarkerKind, PlotError, Series, Stroke, check_parent, draw_error, padded_range,
};

/// The colours of data curves, in order (the "tab10" palette).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The colour of [`Stroke::Faint`] curves.
pub const FAINT: RGBColor = RGBColor(170, 178, 190);
/// The colour of [`Stroke::Highlight`] curves.
pub const HIGHLIGHT: RGBColor = RGBColor(178, 24, 43);

/// Writes a figure to `path`: PNG, or SVG when the name ends in `.svg`.
pub fn write_figure(figure: &Figure, path: &Path) -> Result<(), PlotError> {
    let format = Format::for_path(path)?;
    check_parent(path)?;
    ensure_registered()?;
    let io = |e: String| PlotError::Io { path: path.display().to_string(), reason: e };
    match format {
        Format::Png => {
            // Drawn at SUPERSAMPLE times the size and averaged down: the
            // bitmap backend does not anti-alias, this does.
            let (w, h) = FIGURE_SIZE;
            let mut large = vec![0u8; (w * h * SUPERSAMPLE * SUPERSAMPLE * 3) as usize];
            {
                let size = (w * SUPERSAMPLE, h * SUPERSAMPLE);
                let root = BitMapBackend::with_buffer(&mut large, size).into_drawing_area();
                draw_figure(&root, figure, Resolution::Supersampled(SUPERSAMPLE))?;
                root.present().map_err(|e| io(e.to_string()))?;
            }
            let small = downsample(&large, (w, h), SUPERSAMPLE);
            let mut root = BitMapBackend::new(path, FIGURE_SIZE);
            root.blit_bitmap((0, 0), FIGURE_SIZE, &small).map_err(|e| io(e.to_string()))?;
            root.present().map_err(|e| io(e.to_string()))
        }
        Format::Svg => {
            let root = SVGBackend::new(path, FIGURE_SIZE).into_drawing_area();
            draw_figure(&root, figure, Resolution::Vector)?;
            root.present().map_err(|e| io(e.to_string()))
        }
    }
}

/// How many pixels per figure pixel, in each direction, a PNG is drawn at.
pub const SUPERSAMPLE: u32 = 3;

/// The RGB image of size `(w, h)` whose pixels are the averages of the
/// `factor × factor` blocks of `large` (of size `factor` times that).
pub fn downsample(large: &[u8], (w, h): (u32, u32), factor: u32) -> Vec<u8> {
    let (w, h, f) = (w as usize, h as usize, factor as usize);
    let mut small = vec![0u8; w * h * 3];
    let area = (f * f) as u32;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..f {
                    let row = (y * f + dy) * w * f;
                    for dx in 0..f {
                        sum += u32::from(large[(row + x * f + dx) * 3 + c]);
                    }
                }
                small[(y * w + x) * 3 + c] = ((sum + area / 2) / area) as u8;
            }
        }
    }
    small
}

/// The ranges a figure is drawn over: as given, or fitted to the data.
pub fn figure_ranges(figure: &Figure) -> Result<((f64, f64), (f64, f64)), PlotError> {
    let points = || figure.series.iter().flat_map(|s| s.paths.iter().flatten());
    let x = match figure.x_range {
        Some(r) => Some(r),
        None => padded_range(points().map(|p| p.0).chain(figure.markers.iter().map(|m| m.x)), 0.03),
    };
    let y = match figure.y_range {
        Some(r) => Some(r),
        None => padded_range(points().map(|p| p.1).chain(figure.markers.iter().map(|m| m.y)), 0.06),
    };
    match (x, y) {
        (Some(x), Some(y)) if x.0 < x.1 && y.0 < y.1 => {
            Ok(if figure.equal_aspect { equal_aspect(x, y) } else { (x, y) })
        }
        _ => Err(PlotError::Empty(format!("`{}` has no finite point", figure.title))),
    }
}

/// The plotting area inside the figure, in figure pixels (without the
/// caption, margins and axis label areas of `draw_figure`).
const PLOT_AREA: (f64, f64) = (
    FIGURE_SIZE.0 as f64 - 2.0 * MARGIN as f64 - Y_LABEL_AREA as f64,
    FIGURE_SIZE.1 as f64 - 2.0 * MARGIN as f64 - X_LABEL_AREA as f64 - CAPTION_HEIGHT,
);

/// Ranges widened about their centres so that a unit is as long on both axes.
fn equal_aspect(x: (f64, f64), y: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = PLOT_AREA;
    let (dx, dy) = (x.1 - x.0, y.1 - y.0);
    let widen = |r: (f64, f64), span: f64| {
        let mid = 0.5 * (r.0 + r.1);
        (mid - 0.5 * span, mid + 0.5 * span)
    };
    if dx / w > dy / h { (x, widen(y, dx * h / w)) } else { (widen(x, dy * w / h), y) }
}

/// The margin around the chart, in figure pixels.
const MARGIN: u32 = 18;
/// The height of the x-axis label area.
const X_LABEL_AREA: u32 = 50;
/// The width of the y-axis label area.
const Y_LABEL_AREA: u32 = 80;
/// The caption's font size, and the height it takes above the chart.
const CAPTION_FONT: u32 = 24;
const CAPTION_HEIGHT: f64 = 23.0;

/// What a figure is drawn onto.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolution {
    /// A vector backend (SVG), at the figure's size.
    Vector,
    /// A bitmap this many times the figure's size in each direction, to be
    /// averaged down (every length in pixels scaled alike).
    Supersampled(u32),
}

/// Draws a figure onto a drawing area of any backend.
pub fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    resolution: Resolution,
) -> Result<(), PlotError> {
    let ((x0, x1), (y0, y1)) = figure_ranges(figure)?;
    let scale = match resolution {
        Resolution::Vector => 1,
        Resolution::Supersampled(factor) => factor,
    };
    let px = |n: u32| n * scale;
    let font = |n: u32| f64::from(n * scale);
    root.fill(&WHITE).map_err(draw_error)?;
    let mut chart = ChartBuilder::on(root)
        .caption(&figure.title, (FAMILY, font(CAPTION_FONT)))
        .margin(px(MARGIN))
        .x_label_area_size(px(X_LABEL_AREA))
        .y_label_area_size(px(Y_LABEL_AREA))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_error)?;
    let x_ticks = move |v: &f64| tick_label(*v, x1 - x0);
    let y_ticks = move |v: &f64| tick_label(*v, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(figure.x_label.as_str())
        .y_desc(figure.y_label.as_str())
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .axis_desc_style((FAMILY, font(18)))
        .label_style((FAMILY, font(14)))
        .set_all_tick_mark_size(px(5))
        .max_light_lines(4)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(draw_error)?;
    let bounds = Bounds { x0, x1, y0, y1 };
    let mut next_colour = 0;
    let mut legend_entries = 0;
    for series in &figure.series {
        if series.stroke == Stroke::Dots {
            let colour = PALETTE[next_colour % PALETTE.len()];
            next_colour += 1;
            let radius = px(2) as i32;
            let inside = series.paths.iter().flatten().copied().filter(|&(x, y)| bounds.contains(x, y));
            let annotation =
                chart.draw_series(inside.map(|p| Circle::new(p, radius, colour.filled()))).map_err(draw_error)?;
            if let Some(label) = &series.label {
                legend_entries += 1;
                annotation.label(label.as_str()).legend(move |(x, y)| Circle::new((x, y), radius, colour.filled()));
            }
            continue;
        }
        let style = match series.stroke {
            Stroke::Data | Stroke::Dots => {
                let c = PALETTE[next_colour % PALETTE.len()];
                next_colour += 1;
                c.stroke_width(px(2))
            }
            Stroke::Faint => FAINT.stroke_width(px(1)),
            Stroke::Highlight => HIGHLIGHT.stroke_width(px(2)),
            Stroke::Dashed => PALETTE[(next_colour + PALETTE.len() - 1) % PALETTE.len()].stroke_width(px(2)),
        };
        let mut pieces = clipped_paths(series, &bounds);
        if series.stroke == Stroke::Dashed {
            let (on, off) = (f64::from(px(9)), f64::from(px(6)));
            let mut dashed = Vec::new();
            for piece in &pieces {
                let pixels: Vec<(i32, i32)> = piece.iter().map(|p| chart.backend_coord(p)).collect();
                dashed.extend(dashes(piece, &pixels, on, off));
            }
            pieces = dashed;
        }
        let annotation = if style.stroke_width > 1 && resolution != Resolution::Vector {
            // Plotters' wide lines leave gaps on steep segments: wide curves
            // are drawn as filled quadrilaterals with round joins instead.
            for piece in &pieces {
                let pixels: Vec<(i32, i32)> = piece.iter().map(|p| chart.backend_coord(p)).collect();
                draw_wide(root, &pixels, style).map_err(draw_error)?;
            }
            chart.draw_series(std::iter::empty::<PathElement<(f64, f64)>>()).map_err(draw_error)?
        } else {
            chart.draw_series(pieces.into_iter().map(|p| PathElement::new(p, style))).map_err(draw_error)?
        };
        if let Some(label) = &series.label {
            legend_entries += 1;
            let length = px(24) as i32;
            // A dashed series shows a gap in the middle of its legend line.
            let (first_end, second_start) = if series.stroke == Stroke::Dashed {
                (length * 3 / 8, length * 5 / 8)
            } else {
                (length / 2, length / 2)
            };
            annotation.label(label.as_str()).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (first_end, 0)], style)
                    + PathElement::new(vec![(second_start, 0), (length, 0)], style)
            });
        }
    }
    for m in &figure.markers {
        if !(bounds.contains(m.x, m.y)) {
            continue;
        }
        let colour = match m.kind {
            MarkerKind::Stable => RGBColor(20, 20, 20),
            MarkerKind::Unstable => HIGHLIGHT,
            MarkerKind::Neutral => RGBColor(90, 90, 90),
        };
        // Labels go right of the point, or left of it near the right edge.
        let text = (FAMILY, font(15)).into_font().color(&colour);
        let (dx, dy) = (px(9) as i32, px(20) as i32);
        let label = if m.x > x0 + 0.7 * (x1 - x0) {
            Text::new(m.label.clone(), (-dx, -dy), text.pos(Pos::new(HPos::Right, VPos::Top)))
        } else {
            Text::new(m.label.clone(), (dx, -dy), text)
        };
        let (r5, r6, r4) = (px(5) as i32, px(6) as i32, px(4) as i32);
        let element = EmptyElement::at((m.x, m.y));
        let drawn = match m.kind {
            MarkerKind::Stable => {
                chart.draw_series(std::iter::once(element + Circle::new((0, 0), r5, colour.filled()) + label))
            }
            MarkerKind::Unstable => chart.draw_series(std::iter::once(
                element
                    + Circle::new((0, 0), r6, WHITE.filled())
                    + Circle::new((0, 0), r6, colour.stroke_width(px(2)))
                    + label,
            )),
            MarkerKind::Neutral => chart.draw_series(std::iter::once(
                element + Rectangle::new([(-r4, -r4), (r4, r4)], colour.filled()) + label,
            )),
        };
        drawn.map_err(draw_error)?;
    }
    if legend_entries > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, font(15)))
            .legend_area_size(px(30))
            .margin(px(10))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(draw_error)?;
    }
    Ok(())
}

/// A polyline `stroke_width` pixels wide: each segment a filled
/// quadrilateral, each joint a filled disc.
fn draw_wide<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pixels: &[(i32, i32)],
    style: ShapeStyle,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let half = style.stroke_width as f64 / 2.0;
    let fill = style.color.filled();
    for w in pixels.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let (dx, dy) = (f64::from(x1 - x0), f64::from(y1 - y0));
        let length = dx.hypot(dy);
        if length == 0.0 {
            continue;
        }
        let (nx, ny) = ((-dy / length * half).round() as i32, (dx / length * half).round() as i32);
        root.draw(&Polygon::new(
            vec![(x0 + nx, y0 + ny), (x1 + nx, y1 + ny), (x1 - nx, y1 - ny), (x0 - nx, y0 - ny)],
            fill,
        ))?;
    }
    let radius = half.round() as i32;
    for &p in pixels {
        root.draw(&Circle::new(p, radius, fill))?;
    }
    Ok(())
}

/// A polyline cut into dashes `on` pixels long with gaps of `off` pixels,
/// measured along its pixel image `pixels` (the map to pixels is affine,
/// so cutting in data space at the pixel fractions is exact).
fn dashes(points: &[(f64, f64)], pixels: &[(i32, i32)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let (mut drawing, mut left) = (true, on);
    for (w, px) in points.windows(2).zip(pixels.windows(2)) {
        let (a, b) = (w[0], w[1]);
        let length = f64::from(px[1].0 - px[0].0).hypot(f64::from(px[1].1 - px[0].1));
        let at = |s: f64| (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
        if drawing && current.is_empty() {
            current.push(a);
        }
        let mut done = 0.0;
        while length - done > left {
            done += left;
            let point = at(done / length);
            if drawing {
                current.push(point);
                out.push(std::mem::take(&mut current));
            } else {
                current.push(point);
            }
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
        left -= length - done;
        if drawing {
            current.push(b);
        }
    }
    if drawing && current.len() >= 2 {
        out.push(current);
    }
    out
}

/// A tick label: six significant digits at most, trailing zeros dropped,
/// and a plain `0` for values that are zero up to rounding (no `-0.0`).
pub fn tick_label(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        return "0".into();
    }
    super::modes::significant(v, 6)
}

/// A rectangle in data coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Bounds {
    fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

/// The polylines of a series cut to the chart rectangle (plotters does not
/// clip lines to the plotting area) and broken at non-finite points.
pub(crate) fn clipped_paths(series: &Series, b: &Bounds) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    for path in &series.paths {
        let mut current: Vec<(f64, f64)> = Vec::new();
        let finish = |current: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
            if current.len() >= 2 {
                out.push(std::mem::take(current));
            } else {
                current.clear();
            }
        };
        for w in path.windows(2) {
            let (p, q) = (w[0], w[1]);
            if !(p.0.is_finite() && p.1.is_finite() && q.0.is_finite() && q.1.is_finite()) {
                finish(&mut current, &mut out);
                continue;
            }
            match clip_segment(p, q, b) {
                Some((a, c)) => {
                    if current.last() != Some(&a) {
                        finish(&mut current, &mut out);
                        current.push(a);
                    }
                    current.push(c);
                }
                None => finish(&mut current, &mut out),
            }
        }
        finish(&mut current, &mut out);
    }
    out
}

/// Liang–Barsky clipping of the segment p→q to the rectangle.
fn clip_segment(p: (f64, f64), q: (f64, f64), b: &Bounds) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (den, num) in [(-dx, p.0 - b.x0), (dx, b.x1 - p.0), (-dy, p.1 - b.y0), (dy, b.y1 - p.1)] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let r = num / den;
            if den < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}
