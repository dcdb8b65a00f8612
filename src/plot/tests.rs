//! Unit tests of the geometry behind the figures: level sets, clipping,
//! ranges, the GIF palette and number formatting.

use std::f64::consts::PI;

use super::chart::{Bounds, clipped_paths};
use super::contour::{Grid, level_sets};
use super::modes::significant;
use super::{Format, Series, Stroke, padded_range};

#[test]
fn level_set_of_a_paraboloid_is_one_closed_circle() {
    let grid = Grid::sample((-2.0, 2.0), (-2.0, 2.0), (81, 81), &mut |x, y| x * x + y * y);
    let sets = level_sets(&grid, 1.0);
    assert_eq!(sets.len(), 1, "one loop");
    let ring = &sets[0];
    assert_eq!(ring.first(), ring.last(), "the loop is closed");
    for &(x, y) in ring {
        // Linear interpolation on a grid of spacing 0.05 is within h²/8 / r of the circle.
        assert!(((x * x + y * y).sqrt() - 1.0).abs() < 2e-3, "({x}, {y}) is on the unit circle");
    }
    // The polygon encloses area π (shoelace), to discretization accuracy.
    let area: f64 = ring.windows(2).map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1).sum::<f64>() / 2.0;
    assert!((area.abs() - PI).abs() < 5e-3, "area {area}");
}

#[test]
fn pendulum_separatrix_passes_through_the_saddles() {
    // h = v²/2 − cos q; the separatrix is h = 1 through (±π, 0).
    let grid = Grid::sample((-4.0, 4.0), (-3.0, 3.0), (161, 121), &mut |q, v| 0.5 * v * v - q.cos());
    let sets = level_sets(&grid, 1.0);
    let points: Vec<(f64, f64)> = sets.iter().flatten().copied().collect();
    for saddle in [-PI, PI] {
        let nearest = points.iter().map(|&(q, v)| ((q - saddle).powi(2) + v * v).sqrt()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 0.06, "the separatrix comes within {nearest} of the saddle at q = {saddle}");
    }
    // Away from the saddles, its points satisfy v = ±2 cos(q/2).
    for &(q, v) in &points {
        if (q.abs() - PI).abs() > 0.3 && q.abs() < PI {
            assert!((v.abs() - 2.0 * (q / 2.0).cos()).abs() < 0.01, "({q}, {v})");
        }
    }
}

#[test]
fn non_finite_cells_are_skipped() {
    let grid = Grid::sample((-1.0, 1.0), (-1.0, 1.0), (21, 21), &mut |x, y| if x > 0.0 { f64::NAN } else { x + y });
    for &(x, y) in level_sets(&grid, 0.0).iter().flatten() {
        assert!(x <= 0.0 && (x + y).abs() < 1e-12, "({x}, {y})");
    }
}

#[test]
fn clipping_cuts_segments_at_the_rectangle() {
    let b = Bounds { x0: 0.0, x1: 1.0, y0: 0.0, y1: 1.0 };
    let s = Series { label: None, paths: vec![vec![(-1.0, 0.5), (0.5, 0.5), (2.0, 0.5)]], stroke: Stroke::Data };
    assert_eq!(clipped_paths(&s, &b), vec![vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)]]);
    // Leaving and re-entering gives two pieces; a NaN breaks the line.
    let s = Series {
        label: None,
        paths: vec![vec![(0.2, 0.2), (0.2, 3.0), (0.8, 0.2), (0.9, 0.2), (f64::NAN, 0.0), (0.5, 0.5), (0.6, 0.6)]],
        stroke: Stroke::Data,
    };
    let pieces = clipped_paths(&s, &b);
    assert_eq!(pieces.len(), 3, "{pieces:?}");
    assert_eq!(pieces[0], vec![(0.2, 0.2), (0.2, 1.0)]);
    let (x, y) = pieces[1][0];
    assert!((y - 1.0).abs() < 1e-12 && (x - (0.2 + 0.6 * 2.0 / 2.8)).abs() < 1e-12, "({x}, {y})");
    assert_eq!(pieces[2], vec![(0.5, 0.5), (0.6, 0.6)]);
}

#[test]
fn ranges_are_padded_and_never_empty() {
    assert_eq!(padded_range([0.0, 2.0, f64::NAN].into_iter(), 0.05), Some((-0.1, 2.1)));
    assert_eq!(padded_range([3.0, 3.0].into_iter(), 0.05), Some((2.7, 3.3)));
    assert_eq!(padded_range([0.0].into_iter(), 0.05), Some((-1.0, 1.0)));
    assert_eq!(padded_range([f64::NAN].into_iter(), 0.05), None);
}

#[test]
fn file_names_choose_the_format() {
    use std::path::Path;
    assert_eq!(Format::for_path(Path::new("a/b.PNG")), Ok(Format::Png));
    assert_eq!(Format::for_path(Path::new("b.svg")), Ok(Format::Svg));
    assert!(Format::for_path(Path::new("b.jpg")).is_err());
    assert!(Format::for_path(Path::new("b")).is_err());
}

#[test]
fn drawing_colours_are_exact_palette_entries() {
    use super::animate::palette_index;
    // Cube colours map to themselves; white and black to the grey ramp ends.
    assert_eq!(palette_index(0, 102, 204), 6 * 2 + 4);
    assert_eq!(palette_index(255, 102, 0), 36 * 5 + 6 * 2);
    assert_eq!(palette_index(255, 255, 255), 255);
    assert_eq!(palette_index(0, 0, 0), 216);
    assert_eq!(palette_index(51, 51, 51), 216 + 8);
}

#[test]
fn numbers_keep_significant_digits() {
    assert_eq!(significant(2.3971993, 4), "2.397");
    assert_eq!(significant(3.0, 4), "3");
    assert_eq!(significant(1234.7, 3), "1235");
    assert_eq!(significant(0.00123456, 3), "0.00123");
    assert_eq!(significant(-1.5e300, 6), "-1.5e300");
    assert_eq!(significant(2.0e-7, 4), "2e-7");
}
