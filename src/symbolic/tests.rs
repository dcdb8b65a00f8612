//! Unit and property tests of the symbolic core: canonical forms,
//! derivatives against finite differences, simplification preserving value,
//! and printing.

use proptest::prelude::*;

use super::identity::{Rng, is_identically_zero};
use super::*;

mod reference;
mod series;

fn setup() -> (ExprArena, ExprId, ExprId, SymbolId, SymbolId) {
    let mut a = ExprArena::new();
    let sx = a.symbol("x");
    let sy = a.symbol("y");
    let x = a.sym(sx);
    let y = a.sym(sy);
    (a, x, y, sx, sy)
}

fn at(a: &ExprArena, e: ExprId, vals: &[(SymbolId, f64)]) -> f64 {
    eval::eval(a, e, &mut |s| vals.iter().find(|v| v.0 == s).map_or(0.0, |v| v.1))
}

#[test]
fn like_terms_collect_and_cancel() {
    let (mut a, x, y, ..) = setup();
    let xy = a.mul(&[x, y]);
    let yx = a.mul(&[y, x]);
    assert_eq!(xy, yx, "products are sorted");
    let two = a.int(2);
    let s = a.add(&[xy, yx]);
    let two_xy = a.mul(&[two, x, y]);
    assert_eq!(s, two_xy, "x*y + y*x = 2*x*y");
    let d = a.sub(s, two_xy);
    assert!(a.is_zero(d));
    let xx = a.mul(&[x, x]);
    assert_eq!(xx, a.powi(x, 2));
    let back = a.div(xx, x);
    assert_eq!(back, x);
}

#[test]
fn exact_rationals() {
    let (mut a, x, ..) = setup();
    let half = a.num(Number::ratio(1, 2));
    let third = a.num(Number::ratio(1, 3));
    let s = a.add(&[half, third]);
    assert_eq!(a.as_number(s), Some(Number::ratio(5, 6)));
    let hx = a.mul(&[half, x]);
    let tx = a.mul(&[third, x]);
    let sum = a.add(&[hx, tx]);
    assert_eq!(a.to_text(sum), "5*x/6");
}

#[test]
fn odd_and_even_functions_are_canonical() {
    let (mut a, x, y, ..) = setup();
    let d1 = a.sub(x, y);
    let d2 = a.sub(y, x);
    let c1 = a.call(Func::Cos, &[d1]);
    let c2 = a.call(Func::Cos, &[d2]);
    assert_eq!(c1, c2);
    let s1 = a.call(Func::Sin, &[d1]);
    let s2 = a.call(Func::Sin, &[d2]);
    let sum = a.add(&[s1, s2]);
    assert!(a.is_zero(sum));
}

#[test]
fn derivatives_of_elementary_functions() {
    let (mut a, x, _, sx, _) = setup();
    let s = a.call(Func::Sin, &[x]);
    let ds = a.diff(s, sx);
    assert_eq!(ds, a.call(Func::Cos, &[x]));
    let x3 = a.powi(x, 3);
    let d = a.diff(x3, sx);
    assert_eq!(a.to_text(d), "3*x^2");
    let r = a.sqrt(x);
    let dr = a.diff(r, sx);
    assert_eq!(a.to_text(dr), "1/(2*sqrt(x))");
}

#[test]
fn pythagoras_over_any_argument() {
    let (mut a, x, y, ..) = setup();
    let arg = a.mul(&[x, y]);
    let s = a.call(Func::Sin, &[arg]);
    let c = a.call(Func::Cos, &[arg]);
    let s2 = a.powi(s, 2);
    let c2 = a.powi(c, 2);
    let m = a.symbol("m");
    let m = a.sym(m);
    let t1 = a.mul(&[m, s2]);
    let t2 = a.mul(&[m, c2]);
    let e = a.add(&[t1, t2, x]);
    let simple = a.simplify(e);
    let expected = a.add2(m, x);
    assert_eq!(simple, expected);
}

#[test]
fn cosine_of_difference() {
    let (mut a, x, y, ..) = setup();
    let cx = a.call(Func::Cos, &[x]);
    let cy = a.call(Func::Cos, &[y]);
    let sx_ = a.call(Func::Sin, &[x]);
    let sy_ = a.call(Func::Sin, &[y]);
    let p = a.mul(&[cx, cy]);
    let q = a.mul(&[sx_, sy_]);
    let e = a.add(&[p, q]);
    let simple = a.simplify(e);
    let d = a.sub(x, y);
    assert_eq!(simple, a.call(Func::Cos, &[d]));
}

#[test]
fn identity_test_sees_through_cancellation() {
    let (mut a, x, _, sx, _) = setup();
    let s = a.call(Func::Sin, &[x]);
    let c = a.call(Func::Cos, &[x]);
    let s2 = a.powi(s, 2);
    let c2 = a.powi(c, 2);
    let one = a.one();
    let e = a.add(&[s2, c2]);
    let z = a.sub(e, one);
    let mut rng = Rng::new(1);
    assert!(is_identically_zero(&a, z, &mut |_, r| r.uniform(-3.0, 3.0), &mut rng));
    let nz = a.sub(s2, c2);
    assert!(!is_identically_zero(&a, nz, &mut |_, r| r.uniform(-3.0, 3.0), &mut rng));
    let _ = sx;
}

#[test]
fn sign_min_max_and_abs_values_at_zero_nan_and_infinities() {
    use super::func::{max, min, sign};
    let bits = |x: f64| x.to_bits();
    assert_eq!((sign(2.5), sign(-1e-300), sign(f64::INFINITY), sign(f64::NEG_INFINITY)), (1.0, -1.0, 1.0, -1.0));
    // sign(±0) is +0 (not −0), sign(NaN) is NaN.
    assert_eq!((bits(sign(0.0)), bits(sign(-0.0))), (bits(0.0), bits(0.0)));
    assert!(sign(f64::NAN).is_nan());
    assert_eq!((min(1.0, 2.0), min(2.0, -3.0), max(1.0, 2.0), max(2.0, -3.0)), (1.0, -3.0, 2.0, 2.0));
    // −0 below +0, in either order; NaN from either argument.
    assert_eq!((bits(min(0.0, -0.0)), bits(min(-0.0, 0.0))), (bits(-0.0), bits(-0.0)));
    assert_eq!((bits(max(0.0, -0.0)), bits(max(-0.0, 0.0))), (bits(0.0), bits(0.0)));
    assert!(min(f64::NAN, 1.0).is_nan() && min(1.0, f64::NAN).is_nan());
    assert!(max(f64::NAN, 1.0).is_nan() && max(1.0, f64::NAN).is_nan());
    assert_eq!((min(f64::NEG_INFINITY, 0.0), max(f64::INFINITY, 0.0)), (f64::NEG_INFINITY, f64::INFINITY));
    // The table's entries are these functions.
    assert_eq!(Func::Min.apply(&[3.0, -1.0]), -1.0);
    assert_eq!(Func::Max.apply(&[3.0, -1.0]), 3.0);
    assert_eq!(Func::Sign.apply(&[-4.0]), -1.0);
    assert_eq!((Func::Min.info().arity(), Func::Max.info().arity()), (2, 2));
}

#[test]
fn sign_min_max_and_abs_are_canonical_and_differentiate_piecewise() {
    let (mut a, x, y, sx, sy) = setup();
    // Symmetric in their arguments, min(a, a) = a, abs and sign odd/even.
    let m1 = a.call(Func::Min, &[x, y]);
    let m2 = a.call(Func::Min, &[y, x]);
    assert_eq!(m1, m2);
    let same = a.call(Func::Max, &[x, x]);
    assert_eq!(same, x);
    let minus_x = a.neg(x);
    let (abs_minus, abs_plus) = (a.call(Func::Abs, &[minus_x]), a.call(Func::Abs, &[x]));
    assert_eq!(abs_minus, abs_plus);
    let s = a.call(Func::Sign, &[minus_x]);
    let sx_call = a.call(Func::Sign, &[x]);
    let minus_sign = a.neg(sx_call);
    assert_eq!(s, minus_sign);
    // d|x| = sign(x) dx, d sign(x) = 0 (away from 0).
    let abs = a.call(Func::Abs, &[x]);
    assert_eq!(a.diff(abs, sx), sx_call);
    let d_sign = a.diff(sx_call, sx);
    assert!(a.is_zero(d_sign));
    // min and max: the derivative follows the smaller (larger) argument, 1/2 each at a tie.
    let x2 = a.powi(x, 2);
    let mx = a.call(Func::Max, &[x2, y]);
    let mn = a.call(Func::Min, &[x2, y]);
    let (dmx_x, dmx_y, dmn_x, dmn_y) = (a.diff(mx, sx), a.diff(mx, sy), a.diff(mn, sx), a.diff(mn, sy));
    for (px, py) in [(1.5, 0.5), (0.5, 1.5), (-2.0, 4.0), (0.3, -1.0)] {
        let vals = [(sx, px), (sy, py)];
        let x_larger = px * px > py;
        let tie = px * px == py;
        let (wx, wy) = if tie {
            (0.5, 0.5)
        } else if x_larger {
            (1.0, 0.0)
        } else {
            (0.0, 1.0)
        };
        assert_eq!(at(&a, dmx_x, &vals), wx * 2.0 * px, "d max/dx at {vals:?}");
        assert_eq!(at(&a, dmx_y, &vals), wy, "d max/dy at {vals:?}");
        assert_eq!(at(&a, dmn_x, &vals), (1.0 - wx) * 2.0 * px, "d min/dx at {vals:?}");
        assert_eq!(at(&a, dmn_y, &vals), 1.0 - wy, "d min/dy at {vals:?}");
    }
    // Identities through them are still decided by random evaluation.
    let total = a.add(&[mx, mn]);
    let sum = a.add(&[x2, y]);
    let difference = a.sub(total, sum);
    let mut rng = Rng::new(5);
    assert!(is_identically_zero(&a, difference, &mut |_, rng| rng.uniform(-2.0, 2.0), &mut rng));
    let not_zero = a.sub(mx, x2);
    assert!(!is_identically_zero(&a, not_zero, &mut |_, rng| rng.uniform(-2.0, 2.0), &mut rng));
    // Printing.
    assert_eq!(a.to_text(mx), "max(y, x^2)");
    assert_eq!(a.to_latex(mn), "\\min\\left(y, x^{2}\\right)");
    assert_eq!(a.to_latex(sx_call), "\\operatorname{sign}\\left(x\\right)");
    assert_eq!(a.to_latex(abs), "\\left|x\\right|");
    assert_eq!(a.to_text(abs), "abs(x)");
}

#[test]
fn latex_names() {
    assert_eq!(print::latex_symbol("theta1'"), "\\dot{\\theta}_{1}");
    assert_eq!(print::latex_symbol("x''"), "\\ddot{x}");
}

/// A random expression over x and y, built through the canonical builders.
#[derive(Debug, Clone)]
enum Gen {
    X,
    Y,
    Const(i32, u8),
    Add(Box<Gen>, Box<Gen>),
    Mul(Box<Gen>, Box<Gen>),
    Sub(Box<Gen>, Box<Gen>),
    Div(Box<Gen>, Box<Gen>),
    Pow(Box<Gen>, i8),
    Half(Box<Gen>),
    Call(u8, Box<Gen>),
}

fn gen_expr() -> impl Strategy<Value = Gen> {
    let leaf = prop_oneof![Just(Gen::X), Just(Gen::Y), (-5i32..6, 1u8..4).prop_map(|(n, d)| Gen::Const(n, d))];
    leaf.prop_recursive(4, 32, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Gen::Add(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Gen::Mul(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Gen::Sub(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Gen::Div(a.into(), b.into())),
            (inner.clone(), -3i8..4).prop_map(|(a, k)| Gen::Pow(a.into(), k)),
            inner.clone().prop_map(|a| Gen::Half(a.into())),
            (0u8..8, inner).prop_map(|(f, a)| Gen::Call(f, a.into())),
        ]
    })
}

fn build(a: &mut ExprArena, g: &Gen, x: ExprId, y: ExprId) -> ExprId {
    match g {
        Gen::X => x,
        Gen::Y => y,
        Gen::Const(n, d) => a.num(Number::ratio(*n as i64, *d as i64)),
        Gen::Add(p, q) => {
            let (p, q) = (build(a, p, x, y), build(a, q, x, y));
            a.add2(p, q)
        }
        Gen::Mul(p, q) => {
            let (p, q) = (build(a, p, x, y), build(a, q, x, y));
            a.mul2(p, q)
        }
        Gen::Sub(p, q) => {
            let (p, q) = (build(a, p, x, y), build(a, q, x, y));
            a.sub(p, q)
        }
        Gen::Div(p, q) => {
            let (p, q) = (build(a, p, x, y), build(a, q, x, y));
            a.div(p, q)
        }
        Gen::Pow(p, k) => {
            let p = build(a, p, x, y);
            a.powi(p, *k as i64)
        }
        Gen::Half(p) => {
            let p = build(a, p, x, y);
            let sq = a.mul2(p, p);
            let one = a.one();
            let pos = a.add2(sq, one);
            a.sqrt(pos)
        }
        Gen::Call(f, p) => {
            let p = build(a, p, x, y);
            let f = [Func::Sin, Func::Cos, Func::Atan, Func::Exp, Func::Tanh, Func::Sinh, Func::Sin, Func::Cos]
                [*f as usize];
            // Keep exp and sinh bounded so values stay finite.
            let p = if matches!(f, Func::Exp | Func::Sinh) { a.call(Func::Sin, &[p]) } else { p };
            a.call(f, &[p])
        }
    }
}

/// Relative closeness that tolerates rounding in large intermediate values.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn derivative_matches_central_difference(g in gen_expr(), px in -2.0f64..2.0, py in -2.0f64..2.0) {
        let (mut a, x, y, sx, sy) = setup();
        let e = build(&mut a, &g, x, y);
        let d = a.diff(e, sx);
        let f = |xv: f64| at(&a, e, &[(sx, xv), (sy, py)]);
        let h = 1e-5;
        let (fp, fm, f0) = (f(px + h), f(px - h), f(px));
        let fd = (fp - fm) / (2.0 * h);
        let second = (fp - 2.0 * f0 + fm) / (h * h);
        let exact = at(&a, d, &[(sx, px), (sy, py)]);
        prop_assume!(fp.is_finite() && fm.is_finite() && exact.is_finite());
        // Skip points next to a pole or a kink, where differences are meaningless.
        prop_assume!(second.abs() < 1e4 && exact.abs() < 1e4);
        prop_assert!(close(fd, exact, 1e-4), "fd {} vs exact {} for {}", fd, exact, a.to_text(e));
    }

    #[test]
    fn simplification_preserves_value(g in gen_expr(), px in -2.0f64..2.0, py in -2.0f64..2.0) {
        let (mut a, x, y, sx, sy) = setup();
        let e = build(&mut a, &g, x, y);
        let s = a.simplify(e);
        let v = at(&a, e, &[(sx, px), (sy, py)]);
        let w = at(&a, s, &[(sx, px), (sy, py)]);
        prop_assume!(v.is_finite() && v.abs() < 1e6);
        prop_assert!(close(v, w, 1e-8), "{} = {} but {} = {}", a.to_text(e), v, a.to_text(s), w);
    }
}

#[test]
fn a_scratch_arena_over_a_frozen_base_shares_its_nodes_and_leaves_it_unchanged() {
    let (mut a, x, y, sx, sy) = setup();
    let s = a.call(Func::Sin, &[x]);
    let e = a.mul(&[s, y]);
    let de = a.diff(e, sx);
    a.freeze();
    let (nodes, symbols) = (a.len(), a.n_symbols());
    let mut scratch = a.scratch();
    // What the base holds is found, not stored again.
    let s2 = scratch.call(Func::Sin, &[x]);
    assert_eq!(scratch.mul(&[y, s2]), e);
    assert_eq!(scratch.diff(e, sx), de);
    assert_eq!(scratch.len(), nodes, "nothing new was stored");
    // New nodes and symbols go into the scratch only, after the base's ids.
    let sz = scratch.symbol("z");
    assert_eq!(sz.index(), symbols);
    assert_eq!(scratch.find_symbol("y"), Some(sy));
    let z = scratch.sym(sz);
    let f = scratch.add(&[e, z]);
    assert!(f.index() >= nodes);
    assert!(scratch.depends_on(f, sx) && scratch.depends_on(f, sz) && !scratch.depends_on(e, sz));
    let df = scratch.diff(f, sy);
    assert_eq!(at(&scratch, df, &[(sx, 0.3)]), 0.3f64.sin());
    assert_eq!((a.len(), a.n_symbols()), (nodes, symbols), "the base is unchanged");
    assert_eq!(a.find_symbol("z"), None);
    // A scratch over a scratch sees both layers.
    scratch.freeze();
    let mut deeper = scratch.scratch();
    let z2 = deeper.sym(sz);
    assert_eq!(deeper.add(&[z2, e]), f);
    assert_eq!(deeper.symbol_name(sz), "z");
    assert_eq!(deeper.topological_order(&[f]).last(), Some(&f));
}

#[test]
fn simplified_forms_found_in_a_frozen_base_are_reused_and_new_ones_stay_in_the_scratch() {
    let (mut a, x, y, _, _) = setup();
    // y sin²x + y cos²x = y, simplified before the base is frozen.
    let (s, c) = (a.call(Func::Sin, &[x]), a.call(Func::Cos, &[x]));
    let (s2, c2) = (a.powi(s, 2), a.powi(c, 2));
    let (t1, t2) = (a.mul(&[y, s2]), a.mul(&[y, c2]));
    let e = a.add(&[t1, t2]);
    assert_eq!(a.simplify(e), y);
    a.freeze();
    let nodes = a.len();
    let mut scratch = a.scratch();
    assert_eq!(scratch.simplify(e), y);
    assert_eq!(scratch.len(), nodes, "the base's forms are read, nothing is rebuilt");
    // A form found in one scratch lives there: the base and a second scratch
    // over it do not hold it, and the second finds the same form itself.
    let sz = scratch.symbol("z");
    let z = scratch.sym(sz);
    let u = scratch.add(&[x, z]);
    let (su, cu) = (scratch.call(Func::Sin, &[u]), scratch.call(Func::Cos, &[u]));
    let (su2, cu2) = (scratch.powi(su, 2), scratch.powi(cu, 2));
    let g = scratch.add(&[su2, cu2]);
    let one = scratch.one();
    assert_eq!(scratch.simplify(g), one);
    assert_eq!(a.len(), nodes, "the base is unchanged");
    let mut other = a.scratch();
    assert_eq!(other.len(), nodes);
    let sz = other.symbol("z");
    let z = other.sym(sz);
    let u = other.add(&[x, z]);
    let (su, cu) = (other.call(Func::Sin, &[u]), other.call(Func::Cos, &[u]));
    let (su2, cu2) = (other.powi(su, 2), other.powi(cu, 2));
    let g2 = other.add(&[su2, cu2]);
    assert_eq!(other.to_text(g2), scratch.to_text(g));
    let one = other.one();
    assert_eq!(other.simplify(g2), one);
}

#[test]
fn terms_over_a_common_square_root_are_combined() {
    // The brachistochrone's Beltrami integral, L − y' ∂L/∂y' with
    // L = √Q, Q = (1 + v²)/x: √Q − v²/(x √Q) = 1/(x √Q).
    let (mut a, x, v, sx, sv) = setup();
    let (one, v2) = (a.one(), a.powi(v, 2));
    let numerator = a.add(&[one, v2]);
    let q = a.div(numerator, x);
    let root = a.sqrt(q);
    let below = a.mul(&[x, root]);
    let second = a.div(v2, below);
    let e = a.sub(root, second);
    let s = a.simplify(e);
    assert_eq!(a.to_text(s), "1/(x*sqrt((y^2 + 1)/x))", "{}", a.to_text(s));
    for (px, pv) in [(0.3, -1.2), (2.0, 0.5), (7.5, 3.0)] {
        let (got, want) = (at(&a, s, &[(sx, px), (sv, pv)]), at(&a, e, &[(sx, px), (sv, pv)]));
        assert!(close(got, want, 1e-14), "{got} vs {want}");
    }
}
