//! Taylor series of expressions: closed-form coefficients, and every
//! function's series summed against the evaluator.

use super::super::series::{SeriesOutput, SeriesTape};
use super::super::*;

/// The order of every tape here.
const ORDER: usize = 24;

/// The series of `root` along x = x0 + τ, y = y0 − τ/2 + τ²/3 (t = τ: the
/// variable t is x's τ itself), its constant `c` = 0.7.
fn series(a: &ExprArena, root: ExprId, vars: [SymbolId; 3], c: SymbolId, x0: f64, y0: f64) -> Vec<f64> {
    let constant = |s: SymbolId| (s == c).then_some(0.7);
    let mut tape = SeriesTape::new(a, &[root], &vars, &constant).expect("tape");
    tape.set_order(ORDER);
    tape.variable_mut(0)[..2].copy_from_slice(&[x0, 1.0]);
    tape.variable_mut(1)[..3].copy_from_slice(&[y0, -0.5, 1.0 / 3.0]);
    tape.variable_mut(2)[1] = 1.0;
    for k in 0..=ORDER {
        tape.compute(k);
    }
    match tape.output(0) {
        SeriesOutput::Constant(value) => {
            let mut c = vec![0.0; ORDER + 1];
            c[0] = value;
            c
        }
        SeriesOutput::Slot(slot) => tape.coefficients(slot).to_vec(),
    }
}

/// Builds the arena with x, y, t and c.
fn setup() -> (ExprArena, [SymbolId; 3], SymbolId) {
    let mut a = ExprArena::new();
    let vars = [a.symbol("x"), a.symbol("y"), a.symbol("t")];
    let c = a.symbol("c");
    (a, vars, c)
}

#[test]
fn coefficients_of_elementary_functions_are_their_closed_forms() {
    let (mut a, vars, c) = setup();
    let x = a.sym(vars[0]);
    let x0: f64 = 0.6;
    let factorial = |k: usize| (1..=k).fold(1.0, |acc, j| acc * j as f64);
    let binomial = |alpha: f64, k: usize| (0..k).fold(1.0, |acc, j| acc * (alpha - j as f64) / (j + 1) as f64);
    type Coefficient = Box<dyn Fn(usize) -> f64>;
    let cases: Vec<(ExprId, Coefficient)> = vec![
        (a.call(func::Func::Exp, &[x]), Box::new(move |k| x0.exp() / factorial(k))),
        (
            a.call(func::Func::Log, &[x]),
            Box::new(
                move |k| if k == 0 { x0.ln() } else { (-1f64).powi(k as i32 + 1) / (k as f64 * x0.powi(k as i32)) },
            ),
        ),
        (a.sqrt(x), Box::new(move |k| binomial(0.5, k) * x0.powf(0.5 - k as f64))),
        (a.powi(x, -1), Box::new(move |k| (-1f64).powi(k as i32) / x0.powi(k as i32 + 1))),
        (a.powi(x, 5), Box::new(move |k| binomial(5.0, k) * x0.powf(5.0 - k as f64))),
        (
            {
                let e = a.num(rational::Number::Float(0.3));
                a.pow(x, e)
            },
            Box::new(move |k| binomial(0.3, k) * x0.powf(0.3 - k as f64)),
        ),
        (
            a.call(func::Func::Sin, &[x]),
            Box::new(move |k| {
                let d = [x0.sin(), x0.cos(), -x0.sin(), -x0.cos()][k % 4];
                d / factorial(k)
            }),
        ),
        (
            a.call(func::Func::Cosh, &[x]),
            Box::new(move |k| {
                let d = if k % 2 == 0 { x0.cosh() } else { x0.sinh() };
                d / factorial(k)
            }),
        ),
    ];
    for (i, (e, closed)) in cases.iter().enumerate() {
        let got = series(&a, *e, vars, c, x0, 0.0);
        for (k, &g) in got.iter().enumerate().take(ORDER + 1) {
            let want = closed(k);
            let scale = want.abs().max(1e-300);
            assert!((g - want).abs() <= 1e-12 * scale + 1e-300, "case {i}, order {k}: {g} vs {want}");
        }
    }
}

#[test]
fn every_function_s_series_sums_to_its_value() {
    let (mut a, vars, c) = setup();
    let [x, y, t] = vars.map(|s| a.sym(s));
    let cc = a.sym(c);
    use func::Func::*;
    let two = a.int(2);
    let half = a.div(x, two);
    let xy = a.mul(&[x, y]);
    let sum = a.add(&[x, y, cc]);
    let cases = vec![
        a.call(Tan, &[half]),
        a.call(Tanh, &[xy]),
        a.call(Atan, &[sum]),
        a.call(Asin, &[half]),
        a.call(Acos, &[half]),
        a.call(Atan2, &[y, x]),
        a.call(Atan2, &[x, y]),
        a.call(Sinh, &[y]),
        a.call(Abs, &[y]),
        a.call(Min, &[x, y]),
        a.call(Max, &[x, cc]),
        a.pow(x, y),
        a.pow(cc, xy),
        a.div(sum, y),
        {
            let s = a.call(Sin, &[t]);
            let e = a.call(Exp, &[s]);
            let l = a.call(Log, &[sum]);
            a.mul(&[e, l, cc])
        },
        {
            let cos = a.call(Cos, &[sum]);
            let r = a.sqrt(sum);
            let p = a.powi(r, 3);
            a.add(&[cos, p, t])
        },
    ];
    let (x0, y0) = (0.4, 1.3);
    for (i, &e) in cases.iter().enumerate() {
        let coefficients = series(&a, e, vars, c, x0, y0);
        for tau in [0.05, 0.1, -0.08] {
            let summed = coefficients.iter().rev().fold(0.0, |acc, &ck| acc * tau + ck);
            let values = [(vars[0], x0 + tau), (vars[1], y0 - tau / 2.0 + tau * tau / 3.0), (vars[2], tau), (c, 0.7)];
            let direct = eval::eval(&a, e, &mut |s| values.iter().find(|v| v.0 == s).map_or(f64::NAN, |v| v.1));
            assert!(
                (summed - direct).abs() <= 1e-14 * direct.abs().max(1.0),
                "case {i} at τ = {tau}: series {summed} vs value {direct}"
            );
        }
    }
}

#[test]
fn constants_fold_and_unknown_symbols_are_refused() {
    let (mut a, vars, c) = setup();
    let cc = a.sym(c);
    let s = a.call(func::Func::Sin, &[cc]);
    let got = series(&a, s, vars, c, 0.0, 0.0);
    assert_eq!(got[0], 0.7f64.sin());
    assert!(got[1..].iter().all(|&g| g == 0.0));
    let other = a.symbol("unknown");
    let u = a.sym(other);
    let constant = |_: SymbolId| None;
    assert!(SeriesTape::new(&a, &[u], &vars, &constant).is_err());
}
