//! The table of units: SI base and derived units, the few non-SI units
//! mechanics uses (`deg`, `min`, `h`, `t`), SI prefixes, and
//! [`Unit::resolve`] from a unit as written to its [`Dimension`] and its
//! factor to SI.

use crate::symbolic::Number;
use crate::syntax::ast::{UnitExpr, UnitFactor};

use super::dimension::Dimension;
use super::error::UnitsError;

/// The factor that converts a value in a unit to SI: `ratio · π^pi_power`
/// (`cm` is 1/100, `deg` is π/180), exact where a rational can say it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    /// The rational (or, past `i64`, floating) part.
    pub ratio: Number,
    /// The power of π (1 for `deg`).
    pub pi_power: i32,
}

impl Scale {
    /// No conversion: the unit is SI already.
    pub const ONE: Scale = Scale { ratio: Number::Rational(1, 1), pi_power: 0 };

    /// True when values in the unit are SI values as written.
    pub fn is_one(self) -> bool {
        self.ratio.is_one() && self.pi_power == 0
    }

    /// The factor as a number.
    pub fn to_f64(self) -> f64 {
        self.ratio.to_f64() * std::f64::consts::PI.powi(self.pi_power)
    }

    /// `x` in the unit, in SI: multiplied by the numerator and divided by
    /// the denominator (so `50 cm` is exactly `0.5`), then by π's power.
    pub fn apply(self, x: f64) -> f64 {
        let rational = match self.ratio {
            Number::Rational(p, q) => x * p as f64 / q as f64,
            Number::Float(r) => x * r,
        };
        rational * std::f64::consts::PI.powi(self.pi_power)
    }

    /// The product of two scales.
    fn mul(self, other: Scale) -> Scale {
        Scale { ratio: self.ratio.mul(other.ratio), pi_power: self.pi_power + other.pi_power }
    }

    /// The scale to an integer power.
    fn powi(self, n: i32) -> Scale {
        let base = if n < 0 { self.ratio.recip() } else { self.ratio };
        let ratio = (0..n.unsigned_abs()).fold(Number::Rational(1, 1), |acc, _| acc.mul(base));
        Scale { ratio, pi_power: self.pi_power * n }
    }
}

/// A unit resolved: its dimension and its factor to SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// What it measures.
    pub dimension: Dimension,
    /// Its size in SI units.
    pub scale: Scale,
    /// True for a unit of angle (`rad`, `deg`): a coordinate in it is 2π-periodic.
    pub angle: bool,
}

/// One named unit of the table.
struct Named {
    /// The symbol (`N`, `deg`).
    symbol: &'static str,
    /// What it measures.
    dimension: Dimension,
    /// Its size in SI: numerator, denominator, power of π.
    scale: (i64, i64, i32),
    /// Whether SI prefixes apply (`km`, but not `kdeg`).
    prefixed: bool,
}

/// A named unit of size `num/den` SI units.
const fn named(symbol: &'static str, dimension: Dimension, num: i64, den: i64, prefixed: bool) -> Named {
    Named { symbol, dimension, scale: (num, den, 0), prefixed }
}

/// The named units. `g` (gram) is 1/1000 kg and takes the prefixes (`kg`,
/// `mg`); `kg` is found as `k` + `g`.
const UNITS: &[Named] = &[
    named("m", Dimension::LENGTH, 1, 1, true),
    named("g", Dimension::MASS, 1, 1000, true),
    named("s", Dimension::TIME, 1, 1, true),
    named("A", Dimension::CURRENT, 1, 1, true),
    named("K", Dimension::TEMPERATURE, 1, 1, true),
    named("N", Dimension::mechanical(1, 1, -2), 1, 1, true),
    named("J", Dimension::ENERGY, 1, 1, true),
    named("W", Dimension::mechanical(1, 2, -3), 1, 1, true),
    named("Pa", Dimension::mechanical(1, -1, -2), 1, 1, true),
    named("Hz", Dimension::mechanical(0, 0, -1), 1, 1, true),
    named("rad", Dimension::NONE, 1, 1, false),
    Named { symbol: "deg", dimension: Dimension::NONE, scale: (1, 180, 1), prefixed: false },
    Named { symbol: "°", dimension: Dimension::NONE, scale: (1, 180, 1), prefixed: false },
    named("min", Dimension::TIME, 60, 1, false),
    named("h", Dimension::TIME, 3600, 1, false),
    named("t", Dimension::MASS, 1000, 1, false),
];

/// SI prefixes: symbol and power of ten.
const PREFIXES: &[(&str, i32)] = &[
    ("G", 9),
    ("M", 6),
    ("k", 3),
    ("h", 2),
    ("d", -1),
    ("c", -2),
    ("m", -3),
    ("u", -6),
    ("μ", -6),
    ("µ", -6),
    ("n", -9),
];

/// Every unit symbol the table knows without a prefix (for suggestions).
pub fn symbols() -> impl Iterator<Item = &'static str> {
    UNITS.iter().map(|u| u.symbol).chain(["kg", "cm", "mm", "km", "ms", "angle"])
}

impl Unit {
    /// The dimension and SI factor of a unit as written, or the first name
    /// in it that is not a unit.
    pub fn resolve(written: &UnitExpr) -> Result<Unit, UnitsError> {
        let mut unit = Unit { dimension: Dimension::NONE, scale: Scale::ONE, angle: false };
        for UnitFactor { name, power } in &written.factors {
            let Some(one) = lookup(&name.name) else {
                let suggestion = closest(&name.name);
                return Err(UnitsError::UnknownUnit { name: name.name.clone(), span: name.span, suggestion });
            };
            unit.dimension = unit.dimension.mul(one.dimension.powi(*power));
            unit.scale = unit.scale.mul(one.scale.powi(*power));
            unit.angle |= one.angle;
        }
        // Only a unit that is an angle alone (`rad`, `deg`) makes a coordinate periodic.
        unit.angle &= written.factors.len() == 1 && unit.dimension.is_dimensionless();
        Ok(unit)
    }
}

/// The known unit closest to a misspelt one, if close enough.
fn closest(name: &str) -> Option<String> {
    let limit = if name.chars().count() <= 3 { 1 } else { 2 };
    symbols()
        .map(|s| (crate::syntax::diagnostic::edit_distance(name, s), s))
        .filter(|&(d, _)| d > 0 && d <= limit)
        .min()
        .map(|(_, s)| s.to_string())
}

/// One unit symbol, possibly prefixed: `kg`, `cm`, `kN`, `deg`.
fn lookup(symbol: &str) -> Option<Unit> {
    let of = |u: &Named, exponent: i32| {
        let (num, den, pi_power) = u.scale;
        let ten = Scale { ratio: Number::Rational(10, 1), pi_power: 0 }.powi(exponent);
        Unit {
            dimension: u.dimension,
            scale: Scale { ratio: Number::ratio(num, den), pi_power }.mul(ten),
            angle: matches!(u.symbol, "rad" | "deg" | "°"),
        }
    };
    if symbol == "angle" {
        return Some(Unit { dimension: Dimension::NONE, scale: Scale::ONE, angle: true });
    }
    if let Some(u) = UNITS.iter().find(|u| u.symbol == symbol) {
        return Some(of(u, 0));
    }
    PREFIXES.iter().find_map(|(prefix, exponent)| {
        let rest = symbol.strip_prefix(prefix)?;
        UNITS.iter().find(|u| u.prefixed && u.symbol == rest).map(|u| of(u, *exponent))
    })
}

#[cfg(test)]
mod tests {
    use super::lookup;
    use crate::units::Dimension;

    #[test]
    fn prefixes_scale_to_si() {
        let scale = |s: &str| lookup(s).map(|u| u.scale.to_f64());
        assert_eq!(scale("kg"), Some(1.0));
        assert_eq!(scale("cm"), Some(0.01));
        assert_eq!(scale("km"), Some(1000.0));
        assert_eq!(scale("ms"), Some(0.001));
        assert_eq!(scale("m"), Some(1.0));
        assert_eq!(scale("deg"), Some(std::f64::consts::PI / 180.0));
        assert_eq!(lookup("kN").map(|u| u.dimension), Some(Dimension::mechanical(1, 1, -2)));
        assert!(lookup("kdeg").is_none());
        assert!(lookup("furlong").is_none());
    }
}
