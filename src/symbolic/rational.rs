//! Exact numeric coefficients: rationals over `i64`, falling back to `f64`
//! when an operation would overflow or is irrational.

use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

/// A numeric constant in an expression.
///
/// Canonical form: a `Rational` has a positive denominator and is in lowest
/// terms; a `Float` is finite and is never an integer that fits a `Rational`
/// (such values are stored as `Rational`). `Float`s hash and compare by bits.
#[derive(Clone, Copy, Debug)]
pub enum Number {
    /// `num / den`, `den > 0`, `gcd(num, den) = 1`.
    Rational(i64, i64),
    /// An inexact value.
    Float(f64),
}

/// The greatest common divisor of |a| and |b|.
fn gcd(mut a: i64, mut b: i64) -> i64 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `a/b + c/d` in lowest terms when every step fits `i64` (operands in
/// canonical form), `None` to take the 128-bit path.
fn small_sum(a: i64, b: i64, c: i64, d: i64) -> Option<Number> {
    if a == i64::MIN || c == i64::MIN {
        return None;
    }
    let num = a.checked_mul(d)?.checked_add(c.checked_mul(b)?)?;
    let den = b.checked_mul(d)?;
    if num == i64::MIN {
        return None;
    }
    let g = gcd(num, den);
    Some(Number::Rational(num / g, den / g))
}

/// `(a/b)(c/d)` in lowest terms when it fits `i64` (operands in canonical
/// form: cancelling across is enough), `None` to take the 128-bit path.
fn small_product(a: i64, b: i64, c: i64, d: i64) -> Option<Number> {
    if a == i64::MIN || c == i64::MIN {
        return None;
    }
    if b == 1 && d == 1 {
        return Some(Number::Rational(a.checked_mul(c)?, 1));
    }
    if a == 0 || c == 0 {
        return Some(Number::ZERO);
    }
    let (g1, g2) = (gcd(a, d), gcd(c, b));
    Some(Number::Rational((a / g1).checked_mul(c / g2)?, (b / g2).checked_mul(d / g1)?))
}

/// (p, q) when the float x ≥ 0 is (p/q)·π to within two ulps, for
/// 1 ≤ p ≤ 24 and q ≤ 12 in lowest terms (every order of folding the numbers of
/// `p*pi/q` gives such a value): `2*pi` prints as `2*pi`, not
/// 6.283185307179586, and the printed form parses back to within two ulps.
pub(crate) fn pi_multiple(x: f64) -> Option<(i64, i64)> {
    for q in 1..=12_i64 {
        for p in 1..=24_i64 {
            let multiple = p as f64 / q as f64 * std::f64::consts::PI;
            if gcd(p, q) == 1 && (x - multiple).abs() <= 2.0 * f64::EPSILON * multiple {
                return Some((p, q));
            }
        }
    }
    None
}

impl Number {
    /// Zero.
    pub const ZERO: Number = Number::Rational(0, 1);
    /// One.
    pub const ONE: Number = Number::Rational(1, 1);
    /// Minus one.
    pub const MINUS_ONE: Number = Number::Rational(-1, 1);

    /// An integer.
    pub fn int(n: i64) -> Number {
        Number::Rational(n, 1)
    }

    /// `num / den` in lowest terms; a float if `den == 0` would follow.
    pub fn ratio(num: i64, den: i64) -> Number {
        if den == 0 {
            return Number::Float(num as f64 / den as f64);
        }
        let g = gcd(num, den);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            match (n.checked_neg(), d.checked_neg()) {
                (Some(a), Some(b)) => (n, d) = (a, b),
                _ => return Number::Float(num as f64 / den as f64),
            }
        }
        Number::Rational(n, d)
    }

    fn ratio128(num: i128, den: i128) -> Number {
        if den == 0 {
            return Number::Float(num as f64 / den as f64);
        }
        let mut a = num.abs();
        let mut b = den.abs();
        while b != 0 {
            (a, b) = (b, a % b);
        }
        let g = a.max(1);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Number::Rational(n, d),
            _ => Number::Float(num as f64 / den as f64),
        }
    }

    /// A float, stored exactly as a rational when it is an integer that fits.
    pub fn float(x: f64) -> Number {
        if x.fract() == 0.0 && x.abs() < 9.0e15 { Number::Rational(x as i64, 1) } else { Number::Float(x) }
    }

    /// Parses a decimal literal (`9.81`, `6.674e-11`) exactly when it fits.
    pub fn parse_decimal(text: &str) -> Option<Number> {
        let lower = text.to_ascii_lowercase();
        let (mantissa, exp) = match lower.split_once('e') {
            Some((m, e)) => (m.to_string(), e.parse::<i32>().ok()?),
            None => (lower.clone(), 0),
        };
        let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((&mantissa, ""));
        let digits = format!("{int_part}{frac_part}");
        let value: f64 = text.parse().ok()?;
        if !value.is_finite() {
            return None;
        }
        let exact = (|| {
            let num: i128 = digits.parse().ok()?;
            let scale = exp - frac_part.len() as i32;
            if scale.unsigned_abs() > 30 {
                return None;
            }
            let p = 10i128.checked_pow(scale.unsigned_abs())?;
            if scale >= 0 { Some(Number::ratio128(num.checked_mul(p)?, 1)) } else { Some(Number::ratio128(num, p)) }
        })();
        match exact {
            Some(n @ Number::Rational(..)) => Some(n),
            _ => Some(Number::Float(value)),
        }
    }

    /// The value as `f64`.
    pub fn to_f64(self) -> f64 {
        match self {
            Number::Rational(n, d) => n as f64 / d as f64,
            Number::Float(x) => x,
        }
    }

    /// True for exact zero.
    pub fn is_zero(self) -> bool {
        matches!(self, Number::Rational(0, _))
    }

    /// True for exact one.
    pub fn is_one(self) -> bool {
        matches!(self, Number::Rational(1, 1))
    }

    /// The integer value, if this is an exact integer.
    pub fn as_integer(self) -> Option<i64> {
        match self {
            Number::Rational(n, 1) => Some(n),
            _ => None,
        }
    }

    /// True when negative.
    pub fn is_negative(self) -> bool {
        self.to_f64() < 0.0
    }

    /// Sum.
    pub fn add(self, other: Number) -> Number {
        match (self, other) {
            (Number::Rational(a, b), Number::Rational(c, d)) => {
                // Integers and small fractions stay in i64 (no 128-bit division).
                if b == 1 && d == 1 {
                    if let Some(s) = a.checked_add(c) {
                        return Number::Rational(s, 1);
                    }
                } else if let Some(n) = small_sum(a, b, c, d) {
                    return n;
                }
                Number::ratio128(a as i128 * d as i128 + c as i128 * b as i128, b as i128 * d as i128)
            }
            _ => Number::float(self.to_f64() + other.to_f64()),
        }
    }

    /// Product.
    pub fn mul(self, other: Number) -> Number {
        match (self, other) {
            (Number::Rational(a, b), Number::Rational(c, d)) => {
                if let Some(n) = small_product(a, b, c, d) {
                    return n;
                }
                Number::ratio128(a as i128 * c as i128, b as i128 * d as i128)
            }
            _ => Number::float(self.to_f64() * other.to_f64()),
        }
    }

    /// Negation.
    pub fn neg(self) -> Number {
        match self {
            Number::Rational(n, d) if n != i64::MIN => Number::Rational(-n, d),
            _ => self.mul(Number::MINUS_ONE),
        }
    }

    /// Reciprocal (a float for zero, which callers must avoid).
    pub fn recip(self) -> Number {
        match self {
            Number::Rational(n, d) => Number::ratio(d, n),
            Number::Float(x) => Number::float(1.0 / x),
        }
    }

    /// `self ^ exponent` when the result is exact (integer exponent of a
    /// rational), `None` otherwise.
    pub fn pow_exact(self, exponent: Number) -> Option<Number> {
        let k = exponent.as_integer()?;
        if k.unsigned_abs() > 64 {
            return None;
        }
        let Number::Rational(n, d) = self else { return None };
        if n == 0 && k < 0 {
            return None;
        }
        let mut num: i128 = 1;
        let mut den: i128 = 1;
        for _ in 0..k.unsigned_abs() {
            num = num.checked_mul(n as i128)?;
            den = den.checked_mul(d as i128)?;
            if num.unsigned_abs() > i64::MAX as u128 || den.unsigned_abs() > i64::MAX as u128 {
                return None;
            }
        }
        Some(if k >= 0 { Number::ratio128(num, den) } else { Number::ratio128(den, num) })
    }
}

impl PartialEq for Number {
    fn eq(&self, other: &Number) -> bool {
        match (self, other) {
            (Number::Rational(a, b), Number::Rational(c, d)) => a == c && b == d,
            (Number::Float(x), Number::Float(y)) => x.to_bits() == y.to_bits(),
            _ => false,
        }
    }
}

impl Eq for Number {}

impl Hash for Number {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Number::Rational(n, d) => {
                0u8.hash(state);
                n.hash(state);
                d.hash(state);
            }
            Number::Float(x) => {
                1u8.hash(state);
                x.to_bits().hash(state);
            }
        }
    }
}

impl PartialOrd for Number {
    fn partial_cmp(&self, other: &Number) -> Option<Ordering> {
        self.to_f64().partial_cmp(&other.to_f64())
    }
}

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Number::Rational(n, 1) => write!(f, "{n}"),
            Number::Rational(n, d) => write!(f, "{n}/{d}"),
            Number::Float(x) => write!(f, "{x:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_exact() {
        assert_eq!(Number::parse_decimal("9.81"), Some(Number::Rational(981, 100)));
        assert_eq!(Number::parse_decimal("0.5"), Some(Number::Rational(1, 2)));
        assert_eq!(Number::parse_decimal("1e-3"), Some(Number::Rational(1, 1000)));
        assert_eq!(Number::parse_decimal("2.5e2"), Some(Number::Rational(250, 1)));
        assert!(matches!(Number::parse_decimal("1e-40"), Some(Number::Float(_))));
        assert_eq!(Number::parse_decimal("1e999"), None);
    }

    #[test]
    fn arithmetic_stays_exact_until_overflow() {
        let third = Number::ratio(1, 3);
        assert_eq!(third.add(third).add(third), Number::ONE);
        assert_eq!(Number::ratio(2, 3).pow_exact(Number::int(-2)), Some(Number::ratio(9, 4)));
        let big = Number::int(i64::MAX);
        assert!(matches!(big.mul(big), Number::Float(_)));
    }

    /// Canonical rationals with small and huge parts (the fast paths and the
    /// 128-bit one both get exercised).
    fn rational() -> impl proptest::strategy::Strategy<Value = Number> {
        use proptest::prelude::*;
        let part = prop_oneof![-40i64..40, any::<i64>(), Just(i64::MIN), Just(i64::MAX), (-1i64 << 40)..(1i64 << 40)];
        (part.clone(), part).prop_map(|(n, d)| Number::ratio128(n as i128, if d == 0 { 1 } else { d as i128 }))
    }

    /// Bits and variant must agree, not just the value.
    fn same(a: Number, b: Number) -> bool {
        match (a, b) {
            (Number::Float(x), Number::Float(y)) => x.to_bits() == y.to_bits(),
            _ => a == b,
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 2000, ..Default::default() })]

        #[test]
        fn fast_paths_agree_with_128_bit_arithmetic(x in rational(), y in rational()) {
            if let (Number::Rational(a, b), Number::Rational(c, d)) = (x, y) {
                let sum = Number::ratio128(a as i128 * d as i128 + c as i128 * b as i128, b as i128 * d as i128);
                let product = Number::ratio128(a as i128 * c as i128, b as i128 * d as i128);
                let negation = Number::ratio128(-(a as i128), b as i128);
                proptest::prop_assert!(same(x.add(y), sum), "{} + {}", x, y);
                proptest::prop_assert!(same(x.mul(y), product), "{} * {}", x, y);
                proptest::prop_assert!(same(x.neg(), negation), "-{}", x);
            }
        }
    }
}
