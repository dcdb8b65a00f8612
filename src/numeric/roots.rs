//! Roots and extrema of scalar functions of one variable on a bracket:
//! bisection and golden-section search, which take a fixed number of
//! iterations, so they cost the same whatever the function does, and
//! Brent's method, which stops at a tolerance. None of them leaves the
//! bracket.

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

/// A root of `f` in [a, b] by Brent's method (inverse quadratic
/// interpolation, secant steps and bisection), where `fa = f(a)` and
/// `fb = f(b)` have opposite signs or one is zero: the point of the final
/// bracket, at most `tol` wide, where |f| is smaller. At most 200
/// evaluations; when `f` is not continuous, a point where it changes sign.
pub fn brent(f: &mut dyn FnMut(f64) -> f64, [mut a, mut b]: [f64; 2], [mut fa, mut fb]: [f64; 2], tol: f64) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol1 || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (q, r) = (fa / fc, fb / fc);
                (s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)), (q - 1.0) * (r - 1.0) * (s - 1.0))
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol1 { d } else { tol1.copysign(m) };
        fb = f(b);
    }
    b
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
    fn brent_finds_roots_to_the_tolerance_in_few_evaluations() {
        let mut calls = 0;
        let mut f = |x: f64| {
            calls += 1;
            x.cos() - x
        };
        let root = brent(&mut f, [0.0, 1.0], [1.0, 1.0f64.cos() - 1.0], 1e-14);
        assert!((root - 0.739_085_133_215_160_6).abs() < 1e-14, "{root}");
        assert!(calls < 15, "{calls} evaluations");
        // A zero at an end is that end; a jump is found where the sign changes.
        assert_eq!(brent(&mut |x| x, [0.0, 1.0], [0.0, 1.0], 1e-12), 0.0);
        let jump = brent(&mut |x| if x < 0.3 { -1.0 } else { 1.0 }, [0.0, 1.0], [-1.0, 1.0], 1e-12);
        assert!((jump - 0.3).abs() < 1e-12, "{jump}");
    }

    #[test]
    fn golden_section_finds_both_kinds_of_extremum() {
        let min = golden_section(&|x| (x - 0.3).powi(2) + 1.0, -1.0, 2.0, Extremum::Minimum);
        assert!((min - 0.3).abs() < 1e-7, "{min}");
        let max = golden_section(&|x| x * (3.0 - x), 0.0, 3.0, Extremum::Maximum);
        assert!((max - 1.5).abs() < 1e-7, "{max}");
    }
}
