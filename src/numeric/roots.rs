//! Roots and extrema of scalar functions of one variable on a bracket:
//! bisection and golden-section search. Both take a fixed number of
//! iterations, so they cost the same whatever the function does, and never
//! leave the bracket.

/// A root of `f` in [a, b], where f(a) and f(b) have opposite signs (a
/// point where f changes sign, such as a pole, when `f` is not continuous).
pub fn bisect(f: &mut dyn FnMut(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Whether [`golden_section`] looks for a minimum or a maximum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extremum {
    /// The smallest value.
    Minimum,
    /// The largest value.
    Maximum,
}

/// The extremum of a unimodal `f` in [a, b] by golden-section search.
pub fn golden_section(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, which: Extremum) -> f64 {
    let g = |x: f64| if which == Extremum::Maximum { -f(x) } else { f(x) };
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut gc, mut gd) = (g(c), g(d));
    for _ in 0..100 {
        if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bisection_finds_the_root_of_a_cubic_to_rounding() {
        let root = bisect(&mut |x| x * x * x - 2.0, 0.0, 2.0);
        assert!((root - 2f64.cbrt()).abs() <= 4.0 * f64::EPSILON, "{root}");
    }

    #[test]
    fn golden_section_finds_both_kinds_of_extremum() {
        let min = golden_section(&|x| (x - 0.3).powi(2) + 1.0, -1.0, 2.0, Extremum::Minimum);
        assert!((min - 0.3).abs() < 1e-7, "{min}");
        let max = golden_section(&|x| x * (3.0 - x), 0.0, 3.0, Extremum::Maximum);
        assert!((max - 1.5).abs() < 1e-7, "{max}");
    }
}
