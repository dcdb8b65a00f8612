//! States of one energy: the velocity that gives a state a required value
//! of a function quadratic in it (the energy function h is quadratic in
//! the velocities), and the window of a plane that holds the region where
//! that value can be reached — what a grid of starts of a Poincaré section
//! at fixed energy needs.
//!
//! The region is {(u, v) : m(u, v) ≤ level}, m being the least value over
//! the solved velocity. It is explored along lines parallel to the axes
//! from a point inside, with steps growing geometrically; between two
//! points inside, the largest m is looked for (golden section), so that a
//! gap as thin as a saddle point (Hénon–Heiles at its escape energy) ends a
//! line instead of being stepped over (a maximum within 10⁻¹² of the level
//! counts as a gap).

use super::roots::{Extremum, golden_section};

/// The coefficients (a, b, c) of the quadratic a s² + b s + c through
/// g(−σ), g(0) and g(σ), with σ = max(1, √|g(0)|) so that a σ² is not lost
/// beside a large g(0).
pub fn quadratic_through(g: &dyn Fn(f64) -> f64) -> (f64, f64, f64) {
    let zero = g(0.0);
    let sigma = zero.abs().sqrt().max(1.0);
    let (minus, plus) = (g(-sigma), g(sigma));
    ((0.5 * (plus + minus) - zero) / (sigma * sigma), 0.5 * (plus - minus) / sigma, zero)
}

/// The least value of g, taken as the quadratic through g(−1), g(0),
/// g(1): c − b²/(4a); +∞ when it has no least value (a ≤ 0, or not finite).
pub fn quadratic_minimum(g: &dyn Fn(f64) -> f64) -> f64 {
    let (a, b, c) = quadratic_through(g);
    let least = c - b * b / (4.0 * a);
    if a > 0.0 && least.is_finite() { least } else { f64::INFINITY }
}

/// The s on the side of `sign` (s > 0 for a positive sign, s < 0 for a
/// negative one) where g(s) = level, g being quadratic in s: the root of
/// the quadratic through three values ([`quadratic_through`]), polished by Newton's steps on g
/// itself. `None` when there is no such root, or when g is not quadratic
/// enough for the polished root to reach the level to `tol`.
pub fn quadratic_level(g: &dyn Fn(f64) -> f64, level: f64, sign: f64, tol: f64) -> Option<f64> {
    let (a, b, c) = quadratic_through(g);
    if !(a > 0.0) || !(b.is_finite() && c.is_finite()) {
        return None;
    }
    let constant = c - level;
    let discriminant = b * b - 4.0 * a * constant;
    if !(discriminant >= 0.0) {
        return None;
    }
    // The roots without cancellation: q/a and constant/q.
    let q = -0.5 * (b + b.signum() * discriminant.sqrt());
    if q == 0.0 {
        return None;
    }
    let (r1, r2) = (q / a, constant / q);
    let mut s = if sign >= 0.0 { r1.max(r2) } else { r1.min(r2) };
    for _ in 0..3 {
        let slope = 2.0 * a * s + b;
        let step = (g(s) - level) / slope;
        if !step.is_finite() {
            break;
        }
        s -= step;
    }
    let on_side = if sign >= 0.0 { s > 0.0 } else { s < 0.0 };
    (on_side && (g(s) - level).abs() <= tol).then_some(s)
}

/// The region's window reaches past every line that was tried.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unbounded {
    /// The axis (0: u, 1: v) along which it does not end.
    pub axis: usize,
}

/// The window [u_lo, u_hi] × [v_lo, v_hi] holding the region m ≤ level
/// around `seed` (which must be inside), found along lines parallel to the
/// axes: the u-line through the seed, v-lines through points of it, then
/// u-lines through points of those. A line ends at the first point outside
/// (located by bisection) or at a maximum of m above the level between two
/// points inside.
///
/// # Errors
///
/// [`Unbounded`] when a line is still inside 10¹⁸ away.
pub fn sublevel_window(m: &dyn Fn(f64, f64) -> f64, level: f64, seed: [f64; 2]) -> Result<[(f64, f64); 2], Unbounded> {
    const LINES: usize = 9;
    let inside = |u: f64, v: f64| m(u, v) <= level;
    let [u0, v0] = seed;
    let along_u = |v: f64, from: f64| line_extent(&|u| m(u, v), level, from).ok_or(Unbounded { axis: 0 });
    let along_v = |u: f64, from: f64| line_extent(&|v| m(u, v), level, from).ok_or(Unbounded { axis: 1 });
    let (mut u_lo, mut u_hi) = along_u(v0, u0)?;
    // The v-lines through points of the u-line, each with its extent.
    let mut v_lines = vec![(u0, along_v(u0, v0)?)];
    for j in 1..=LINES {
        let u = u_lo + (u_hi - u_lo) * j as f64 / (LINES + 1) as f64;
        if inside(u, v0) {
            v_lines.push((u, along_v(u, v0)?));
        }
    }
    let v_lo = v_lines.iter().map(|(_, (lo, _))| *lo).fold(f64::INFINITY, f64::min);
    let v_hi = v_lines.iter().map(|(_, (_, hi))| *hi).fold(f64::NEG_INFINITY, f64::max);
    for j in 1..=LINES {
        let v = v_lo + (v_hi - v_lo) * j as f64 / (LINES + 1) as f64;
        let through = v_lines.iter().find(|(u, (lo, hi))| *lo < v && v < *hi && inside(*u, v));
        if let Some(&(u, _)) = through {
            let (lo, hi) = along_u(v, u)?;
            u_lo = u_lo.min(lo);
            u_hi = u_hi.max(hi);
        }
    }
    Ok([(u_lo, u_hi), (v_lo, v_hi)])
}

/// The interval of x around `x0` (inside) where f(x) ≤ level, walking out
/// both ways; `None` when a side is still inside 10¹⁸ away.
fn line_extent(f: &dyn Fn(f64) -> f64, level: f64, x0: f64) -> Option<(f64, f64)> {
    let lo = line_end(f, level, x0, -1.0)?;
    let hi = line_end(f, level, x0, 1.0)?;
    Some((lo, hi))
}

/// Where the region ends walking from `x0` in `direction` (±1).
fn line_end(f: &dyn Fn(f64) -> f64, level: f64, x0: f64, direction: f64) -> Option<f64> {
    let inside = |x: f64| f(x) <= level;
    let mut step = 1e-3 * x0.abs().max(1.0);
    let mut last = x0;
    while step < 1e18 {
        let next = x0 + direction * step;
        if !inside(next) {
            return Some(boundary(&inside, last, next));
        }
        // A maximum of f at the level (to rounding) or above it between two
        // points inside is a gap.
        let (a, b) = if last < next { (last, next) } else { (next, last) };
        let peak = golden_section(f, a, b, Extremum::Maximum);
        if !(f(peak) < level - 1e-12 * level.abs().max(1.0)) {
            return Some(boundary(&inside, last, peak));
        }
        last = next;
        step *= 1.5;
    }
    None
}

/// The point between `a` (inside) and `b` (outside) where the region ends, by bisection.
fn boundary(inside: &dyn Fn(f64) -> bool, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if inside(m) { a = m } else { b = m }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_velocity_of_a_quadratic_is_found_on_the_asked_side() {
        // g(s) = 2 s² + 0.5 s + 1: g = 3 at s = (−0.5 ± √16.25)/4.
        let g = |s: f64| 2.0 * s * s + 0.5 * s + 1.0;
        let plus = quadratic_level(&g, 3.0, 1.0, 1e-14).expect("a positive root");
        let minus = quadratic_level(&g, 3.0, -1.0, 1e-14).expect("a negative root");
        assert!((plus - (-0.5 + 16.25f64.sqrt()) / 4.0).abs() < 1e-15, "{plus}");
        assert!((minus - (-0.5 - 16.25f64.sqrt()) / 4.0).abs() < 1e-15, "{minus}");
        assert_eq!(quadratic_level(&g, 0.5, 1.0, 1e-14), None, "below the least value");
        assert!((quadratic_minimum(&g) - (1.0 - 0.25 / 8.0)).abs() < 1e-15);
    }

    #[test]
    fn the_window_of_an_ellipse_is_its_bounding_box() {
        // m = u²/4 + v² ≤ 1: the box [−2, 2] × [−1, 1].
        let m = |u: f64, v: f64| u * u / 4.0 + v * v;
        let [(u_lo, u_hi), (v_lo, v_hi)] = sublevel_window(&m, 1.0, [0.3, 0.2]).expect("bounded");
        for (got, want) in [(u_lo, -2.0), (u_hi, 2.0), (v_lo, -1.0), (v_hi, 1.0)] {
            assert!((got - want).abs() < 1e-9, "{got} against {want}");
        }
    }

    #[test]
    fn a_line_ends_at_a_saddle_point_gap() {
        // m = v²/2 + u²/2 − u³/3 at its saddle level 1/6: the region around 0
        // ends at u = 1, although u > 1.5 is below the level again.
        let m = |u: f64, v: f64| v * v / 2.0 + u * u / 2.0 - u * u * u / 3.0;
        let [(u_lo, u_hi), _] = sublevel_window(&m, 1.0 / 6.0, [0.1, 0.0]).expect("bounded");
        assert!((u_hi - 1.0).abs() < 1e-6, "{u_hi}");
        assert!((u_lo + 0.5).abs() < 1e-9, "{u_lo}");
        assert!(sublevel_window(&|u, _| -u * u, 1.0, [0.0, 0.0]).is_err());
    }
}
