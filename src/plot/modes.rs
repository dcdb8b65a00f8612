//! Normal-mode shapes: one panel per mode, titled with its angular
//! frequency, showing the amplitude of each coordinate as a bar (the mode
//! shape is max-abs normalized, so bars reach ±1).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{HIGHLIGHT, PALETTE};
use super::font::{FAMILY, ensure_registered};
use super::{Format, PlotError, check_parent, draw_error};

/// One mode to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct ModePanel {
    /// The angular frequency ω (rad/s); 0 for a zero-frequency mode.
    pub omega: f64,
    /// The amplitude of each coordinate (any normalization; drawn scaled to max |a| = 1).
    pub shape: Vec<f64>,
}

/// The size of one panel in pixels.
pub const PANEL_SIZE: (u32, u32) = (420, 340);

/// Writes the mode shapes to `path` (PNG, or SVG for `.svg`): a grid of
/// panels, at most three per row, under a title.
pub fn write_modes(title: &str, coords: &[String], panels: &[ModePanel], path: &Path) -> Result<(), PlotError> {
    let format = Format::for_path(path)?;
    if coords.is_empty() {
        return Err(PlotError::Empty("a mode shape needs at least one coordinate".into()));
    }
    if panels.is_empty() {
        return Err(PlotError::Empty("there is no mode to draw".into()));
    }
    if let Some(p) = panels.iter().find(|p| p.shape.len() != coords.len() || p.shape.iter().any(|a| !a.is_finite())) {
        return Err(PlotError::Empty(format!(
            "a mode shape has {} finite amplitudes for {} coordinates",
            p.shape.iter().filter(|a| a.is_finite()).count(),
            coords.len()
        )));
    }
    check_parent(path)?;
    ensure_registered()?;
    let cols = panels.len().min(3);
    let rows = panels.len().div_ceil(cols);
    // Wide enough for the title too (about 14 px a character at its 24 px size).
    let title_width = 14 * title.chars().count() as u32 + 40;
    let size = ((PANEL_SIZE.0 * cols as u32).max(title_width), PANEL_SIZE.1 * rows as u32 + 50);
    let io = |e: String| PlotError::Io { path: path.display().to_string(), reason: e };
    match format {
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw_modes(&root, title, coords, panels, (rows, cols))?;
            root.present().map_err(|e| io(e.to_string()))
        }
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw_modes(&root, title, coords, panels, (rows, cols))?;
            root.present().map_err(|e| io(e.to_string()))
        }
    }
}

/// A frequency as the panel title shows it.
pub fn mode_title(k: usize, omega: f64) -> String {
    if omega == 0.0 {
        format!("mode {k}: ω = 0 (free motion)")
    } else {
        format!("mode {k}: ω = {} rad/s", significant(omega, 4))
    }
}

/// `x` with `digits` significant digits, without trailing zeros; in
/// scientific notation (`1.5e-7`) below 1e-4 and from 1e6 on.
pub fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        let s = format!("{x:.prec$e}", prec = digits.saturating_sub(1));
        return match s.split_once('e') {
            Some((mantissa, exponent)) if mantissa.contains('.') => {
                format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        };
    }
    let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

fn draw_modes<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    coords: &[String],
    panels: &[ModePanel],
    grid: (usize, usize),
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_error)?;
    let body = root.titled(title, (FAMILY, 24)).map_err(draw_error)?;
    let n = coords.len();
    for (k, (area, panel)) in body.split_evenly(grid).iter().zip(panels).enumerate() {
        let scale = panel.shape.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let mut chart = ChartBuilder::on(area)
            .caption(mode_title(k + 1, panel.omega), (FAMILY, 19))
            .margin(12)
            .x_label_area_size(34)
            .y_label_area_size(48)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), -1.2..1.2)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_labels(5)
            .y_desc("amplitude")
            .y_label_formatter(&|v: &f64| super::chart::tick_label(*v, 2.4))
            .axis_desc_style((FAMILY, 15))
            .label_style((FAMILY, 13))
            .max_light_lines(4)
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(220, 220, 220))
            .draw()
            .map_err(draw_error)?;
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(-0.5, 0.0), (n as f64 - 0.5, 0.0)], BLACK)))
            .map_err(draw_error)?;
        let colour = PALETTE[0];
        chart
            .draw_series(panel.shape.iter().enumerate().map(|(i, &a)| {
                let a = a / scale;
                let fill = if a >= 0.0 { colour.filled() } else { HIGHLIGHT.filled() };
                Rectangle::new([(i as f64 - 0.3, 0.0), (i as f64 + 0.3, a)], fill)
            }))
            .map_err(draw_error)?;
        let name_style = (FAMILY, 15).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
        chart
            .draw_series(coords.iter().enumerate().map(|(i, name)| {
                EmptyElement::at((i as f64, -1.2)) + Text::new(name.clone(), (0, 6), name_style.clone())
            }))
            .map_err(draw_error)?;
    }
    Ok(())
}
