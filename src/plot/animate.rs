//! Animated GIFs of a motion: every body as a disc (larger for heavier
//! bodies), rods drawn as links between bodies or from the origin, a faint
//! trail of each body's path so far, axes at equal scale, and a time stamp.
//!
//! Frames are drawn with plotters into an RGB buffer and mapped to a fixed
//! 256-colour palette (a 6×6×6 colour cube plus 40 greys; the drawing
//! colours are chosen from it), so no colour quantizer runs per frame. Each
//! frame after the first stores only the rectangle that changed.

use std::borrow::Cow;
use std::io::BufWriter;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font::{FAMILY, ensure_registered};
use super::{PlotError, check_parent, draw_error};

/// Where a link starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The origin (a fixed pivot).
    Origin,
    /// Another body, by index.
    Body(usize),
}

/// A rod drawn from an anchor to a body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    /// Where the rod starts.
    pub from: Anchor,
    /// The body it ends at (index).
    pub to: usize,
}

/// A body to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Its name (for messages).
    pub name: String,
    /// Its mass relative to the heaviest body, in (0, 1]; sets the disc size.
    pub relative_mass: f64,
}

/// The data of an animation.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// The caption (top left).
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// The bodies.
    pub bodies: Vec<Body>,
    /// The rods.
    pub links: Vec<Link>,
    /// The time of each frame.
    pub times: Vec<f64>,
    /// The position of every body in every frame: `positions[frame][body]`.
    pub positions: Vec<Vec<(f64, f64)>>,
    /// How long each frame is shown, in hundredths of a second (GIF's unit).
    pub frame_delay: u16,
}

/// The width of an animation in pixels (the height follows the motion's aspect ratio).
pub const ANIMATION_WIDTH: u32 = 600;

/// Colours of bodies: members of the palette's colour cube.
const BODY_COLOURS: [RGBColor; 6] = [
    RGBColor(0, 102, 204),
    RGBColor(255, 102, 0),
    RGBColor(0, 153, 51),
    RGBColor(204, 0, 51),
    RGBColor(102, 51, 153),
    RGBColor(153, 102, 51),
];
/// Trail colours: lighter members of the cube, one per body colour.
const TRAIL_COLOURS: [RGBColor; 6] = [
    RGBColor(153, 204, 255),
    RGBColor(255, 204, 153),
    RGBColor(153, 255, 153),
    RGBColor(255, 153, 204),
    RGBColor(204, 153, 255),
    RGBColor(204, 204, 153),
];
const ROD: RGBColor = RGBColor(51, 51, 51);

const TOP_BAND: u32 = 40;
const MARGIN: u32 = 14;
const X_LABELS: u32 = 40;
const Y_LABELS: u32 = 56;

/// Writes the animation as a looping GIF to `path` (which must end in `.gif`).
pub fn write_animation(animation: &Animation, path: &Path) -> Result<(), PlotError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("gif") {
        return Err(PlotError::UnsupportedFormat {
            kind: "animation",
            path: path.display().to_string(),
            expected: "`.gif`",
        });
    }
    let frames = animation.positions.len();
    if frames == 0 || animation.times.len() != frames {
        return Err(PlotError::Empty("the animation has no frames".into()));
    }
    if animation.positions.iter().any(|f| f.len() != animation.bodies.len()) || animation.bodies.is_empty() {
        return Err(PlotError::Empty("every frame needs the position of every body".into()));
    }
    let layout = Layout::new(animation)?;
    check_parent(path)?;
    ensure_registered()?;
    let io = |e: String| PlotError::Io { path: path.display().to_string(), reason: e };
    let file = std::fs::File::create(path).map_err(|e| io(e.to_string()))?;
    let (w, h) = layout.size;
    let palette = palette();
    let mut encoder =
        gif::Encoder::new(BufWriter::new(file), w as u16, h as u16, &palette).map_err(|e| io(e.to_string()))?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| io(e.to_string()))?;
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    let mut previous: Option<Vec<u8>> = None;
    for frame in 0..frames {
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            draw_frame(&root, animation, &layout, frame)?;
            root.present().map_err(draw_error)?;
        }
        let indexed: Vec<u8> = rgb.chunks_exact(3).map(|p| palette_index(p[0], p[1], p[2])).collect();
        let gif_frame = changed_part(&indexed, previous.as_deref(), (w as usize, h as usize), animation.frame_delay);
        encoder.write_frame(&gif_frame).map_err(|e| io(e.to_string()))?;
        previous = Some(indexed);
    }
    encoder.into_inner().map_err(|e| io(e.to_string()))?;
    Ok(())
}

/// Image size and data ranges at equal scale on both axes.
struct Layout {
    size: (u32, u32),
    x: (f64, f64),
    y: (f64, f64),
}

impl Layout {
    fn new(animation: &Animation) -> Result<Layout, PlotError> {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for frame in &animation.positions {
            for &(x, y) in frame {
                if x.is_finite() && y.is_finite() {
                    xs.push(x);
                    ys.push(y);
                }
            }
        }
        if animation.links.iter().any(|l| l.from == Anchor::Origin) {
            xs.push(0.0);
            ys.push(0.0);
        }
        let range = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let (x0, x1) = range(&xs);
        let (y0, y1) = range(&ys);
        if x0 > x1 || y0 > y1 {
            return Err(PlotError::Empty("no body has a finite position".into()));
        }
        // Pad by 12 % of the larger extent (so discs at the edge stay inside).
        let extent = (x1 - x0).max(y1 - y0);
        let pad = if extent > 0.0 { 0.12 * extent } else { 1.0 };
        let (mut x0, mut x1, mut y0, mut y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
        let plot_w = (ANIMATION_WIDTH - 2 * MARGIN - Y_LABELS) as f64;
        let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).clamp(0.4 * plot_w, 1.2 * plot_w);
        // Widen whichever range is short so one unit is as long on both axes.
        let scale = (plot_w / (x1 - x0)).min(plot_h / (y1 - y0));
        let grow = |lo: &mut f64, hi: &mut f64, pixels: f64| {
            let want = pixels / scale;
            let extra = (want - (*hi - *lo)).max(0.0) / 2.0;
            *lo -= extra;
            *hi += extra;
        };
        grow(&mut x0, &mut x1, plot_w);
        grow(&mut y0, &mut y1, plot_h);
        let height = plot_h.round() as u32 + 2 * MARGIN + X_LABELS + TOP_BAND;
        Ok(Layout { size: (ANIMATION_WIDTH, height), x: (x0, x1), y: (y0, y1) })
    }
}

fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    animation: &Animation,
    layout: &Layout,
    frame: usize,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_error)?;
    let (band, rest) = root.split_vertically(TOP_BAND);
    let left = (FAMILY, 20).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    band.draw(&Text::new(animation.title.clone(), (MARGIN as i32, (TOP_BAND / 2) as i32), left)).map_err(draw_error)?;
    let stamp = format!("t = {:.2} s", animation.times[frame]);
    let right = (FAMILY, 20).into_font().color(&BLACK).pos(Pos::new(HPos::Right, VPos::Center));
    band.draw(&Text::new(stamp, ((layout.size.0 - MARGIN) as i32, (TOP_BAND / 2) as i32), right))
        .map_err(draw_error)?;
    let mut chart = ChartBuilder::on(&rest)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(layout.x.0..layout.x.1, layout.y.0..layout.y.1)
        .map_err(draw_error)?;
    let (xr, yr) = (layout.x.1 - layout.x.0, layout.y.1 - layout.y.0);
    let x_ticks = move |v: &f64| super::chart::tick_label(*v, xr);
    let y_ticks = move |v: &f64| super::chart::tick_label(*v, yr);
    chart
        .configure_mesh()
        .x_desc(animation.x_label.as_str())
        .y_desc(animation.y_label.as_str())
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .axis_desc_style((FAMILY, 15))
        .label_style((FAMILY, 13))
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(221, 221, 221))
        .draw()
        .map_err(draw_error)?;
    let now = &animation.positions[frame];
    for (b, colour) in (0..animation.bodies.len()).zip(TRAIL_COLOURS.iter().cycle()) {
        let trail: Vec<(f64, f64)> = animation.positions[..=frame].iter().map(|f| f[b]).collect();
        chart.draw_series(std::iter::once(PathElement::new(trail, colour.stroke_width(1)))).map_err(draw_error)?;
    }
    for link in &animation.links {
        let from = match link.from {
            Anchor::Origin => (0.0, 0.0),
            Anchor::Body(i) => now[i],
        };
        chart
            .draw_series(std::iter::once(PathElement::new(vec![from, now[link.to]], ROD.stroke_width(3))))
            .map_err(draw_error)?;
    }
    if animation.links.iter().any(|l| l.from == Anchor::Origin) {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((0.0, 0.0)) + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled()),
            ))
            .map_err(draw_error)?;
    }
    for (b, (body, colour)) in animation.bodies.iter().zip(BODY_COLOURS.iter().cycle()).enumerate() {
        let radius = (6.0 + 8.0 * body.relative_mass.clamp(0.0, 1.0).sqrt()).round() as i32;
        chart.draw_series(std::iter::once(Circle::new(now[b], radius, colour.filled()))).map_err(draw_error)?;
    }
    Ok(())
}

/// The fixed palette: the 6×6×6 cube (index 36r + 6g + b over levels
/// 0, 51, …, 255), then 40 greys from black to white.
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(256 * 3);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                p.extend([r * 51, g * 51, b * 51]);
            }
        }
    }
    for k in 0..40u32 {
        let v = ((k * 255 + 19) / 39) as u8;
        p.extend([v, v, v]);
    }
    p
}

/// The palette entry for a colour: a grey for near-grey pixels (smooth
/// anti-aliased text), otherwise the nearest cube colour.
pub(crate) fn palette_index(r: u8, g: u8, b: u8) -> u8 {
    let (lo, hi) = (r.min(g).min(b), r.max(g).max(b));
    if hi - lo < 10 {
        let mean = (r as u32 + g as u32 + b as u32) / 3;
        return 216 + ((mean * 39 + 127) / 255) as u8;
    }
    let level = |c: u8| (c as u32 * 5 + 127) / 255;
    (36 * level(r) + 6 * level(g) + level(b)) as u8
}

/// The frame storing only the bounding box of pixels that differ from the
/// previous frame (all of it for the first; one pixel when nothing moved).
fn changed_part<'a>(indexed: &[u8], previous: Option<&[u8]>, (w, h): (usize, usize), delay: u16) -> gif::Frame<'a> {
    let (mut x0, mut y0, mut x1, mut y1) = (0, 0, w - 1, h - 1);
    if let Some(prev) = previous {
        let (mut a, mut b, mut c, mut d) = (w, h, 0, 0);
        for y in 0..h {
            for x in 0..w {
                if indexed[y * w + x] != prev[y * w + x] {
                    a = a.min(x);
                    b = b.min(y);
                    c = c.max(x);
                    d = d.max(y);
                }
            }
        }
        (x0, y0, x1, y1) = if a > c { (0, 0, 0, 0) } else { (a, b, c, d) };
    }
    let mut buffer = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
    for y in y0..=y1 {
        buffer.extend_from_slice(&indexed[y * w + x0..=y * w + x1]);
    }
    gif::Frame {
        delay,
        left: x0 as u16,
        top: y0 as u16,
        width: (x1 - x0 + 1) as u16,
        height: (y1 - y0 + 1) as u16,
        buffer: Cow::Owned(buffer),
        ..gif::Frame::default()
    }
}
