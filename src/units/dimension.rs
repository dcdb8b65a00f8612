//! [`Dimension`]: a physical dimension as exponents over the SI base
//! quantities mass, length, time, current and temperature, with its text in
//! SI base units (`kg·m²/s²`), its familiar name (`energy`) and the one
//! factor that would turn one dimension into another ("multiply by a
//! length?").

use std::fmt;

/// How many base quantities a [`Dimension`] has exponents over.
pub const N_BASE: usize = 5;

/// The SI base units, in the order of a [`Dimension`]'s exponents.
pub const BASE_UNITS: [&str; N_BASE] = ["kg", "m", "s", "A", "K"];

/// Exponents are stored multiplied by this, so that `sqrt` (and cube
/// roots) of a dimension stay exact: `m^(1/2)` is stored as 6.
pub const DENOMINATOR: i32 = 12;

/// A physical dimension: mass^a · length^b · time^c · current^d ·
/// temperature^e, each exponent a multiple of 1/[`DENOMINATOR`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// The exponents of kg, m, s, A, K, times [`DENOMINATOR`].
    scaled: [i32; N_BASE],
}

impl Dimension {
    /// A pure number.
    pub const NONE: Dimension = Dimension { scaled: [0; N_BASE] };
    /// Mass, kg.
    pub const MASS: Dimension = Dimension::base(0);
    /// Length, m.
    pub const LENGTH: Dimension = Dimension::base(1);
    /// Time, s.
    pub const TIME: Dimension = Dimension::base(2);
    /// Electric current, A.
    pub const CURRENT: Dimension = Dimension::base(3);
    /// Temperature, K.
    pub const TEMPERATURE: Dimension = Dimension::base(4);

    /// The `index`-th base quantity to the first power.
    const fn base(index: usize) -> Dimension {
        let mut scaled = [0; N_BASE];
        scaled[index] = DENOMINATOR;
        Dimension { scaled }
    }

    /// kg^mass · m^length · s^time (integer exponents).
    pub const fn mechanical(mass: i32, length: i32, time: i32) -> Dimension {
        Dimension { scaled: [mass * DENOMINATOR, length * DENOMINATOR, time * DENOMINATOR, 0, 0] }
    }

    /// Energy, kg·m²/s².
    pub const ENERGY: Dimension = Dimension::mechanical(1, 2, -2);

    /// True for a pure number.
    pub fn is_dimensionless(self) -> bool {
        self == Dimension::NONE
    }

    /// The product of two dimensions.
    pub fn mul(self, other: Dimension) -> Dimension {
        let mut scaled = self.scaled;
        for (a, b) in scaled.iter_mut().zip(other.scaled) {
            *a = a.saturating_add(b);
        }
        Dimension { scaled }
    }

    /// The quotient of two dimensions.
    pub fn div(self, other: Dimension) -> Dimension {
        self.mul(other.recip())
    }

    /// One over the dimension.
    pub fn recip(self) -> Dimension {
        Dimension { scaled: self.scaled.map(|a| a.saturating_neg()) }
    }

    /// The dimension to an integer power.
    pub fn powi(self, n: i32) -> Dimension {
        Dimension { scaled: self.scaled.map(|a| a.saturating_mul(n)) }
    }

    /// The dimension to the power `num/den`, when the exponents stay
    /// multiples of 1/[`DENOMINATOR`] (`None` otherwise, or for `den = 0`).
    pub fn pow_ratio(self, num: i64, den: i64) -> Option<Dimension> {
        if den == 0 {
            return None;
        }
        let mut scaled = [0; N_BASE];
        for (out, a) in scaled.iter_mut().zip(self.scaled) {
            let product = i64::from(a).checked_mul(num)?;
            if product % den != 0 {
                return None;
            }
            *out = i32::try_from(product / den).ok()?;
        }
        Some(Dimension { scaled })
    }

    /// The unit outputs label a quantity of this dimension with: SI base
    /// units (`m`, `kg·m/s²`), `1` for a pure number, and for an angle
    /// (`angle`) `rad`, `rad/s`, `rad/s²`.
    pub fn unit_text(self, angle: bool) -> String {
        if angle {
            let per_time = self.div(Dimension::NONE);
            for (k, text) in [(0, "rad"), (1, "rad/s"), (2, "rad/s²")] {
                if per_time == Dimension::TIME.powi(-k) {
                    return text.to_string();
                }
            }
        }
        self.to_string()
    }

    /// The familiar name of this dimension, if it has one (`energy`, `force`).
    pub fn name(self) -> Option<&'static str> {
        NAMES.iter().find(|(d, _)| *d == self).map(|(_, name)| *name)
    }

    /// The dimension in SI base units with its familiar name when it has
    /// one: `kg·m²/s² (energy)`, `m/s (velocity)`, `dimensionless`.
    pub fn describe(self) -> String {
        match (self.is_dimensionless(), self.name()) {
            (true, _) => "dimensionless".to_string(),
            (false, Some(name)) => format!("{self} ({name})"),
            (false, None) => self.to_string(),
        }
    }

    /// The one factor that turns `self` into `wanted`, in words, when it
    /// has a familiar name: `multiply by a length?`, `divide by a time?`.
    pub fn fix_towards(self, wanted: Dimension) -> Option<String> {
        let missing = wanted.div(self);
        if missing.is_dimensionless() {
            return None;
        }
        let simple = |d: Dimension| BASE_NAMES.iter().find(|(b, _)| *b == d).map(|(_, n)| *n);
        let article = |name: &str| if name.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
        let phrase = |verb: &str, name: &str| format!("{verb} by {} {name}?", article(name));
        if let Some(name) = simple(missing) {
            return Some(phrase("multiply", name));
        }
        if let Some(name) = simple(missing.recip()) {
            return Some(phrase("divide", name));
        }
        if let Some(name) = missing.name() {
            return Some(phrase("multiply", name));
        }
        missing.recip().name().map(|name| phrase("divide", name))
    }
}

/// The base quantities and the simplest compounds a hint names first.
const BASE_NAMES: &[(Dimension, &str)] = &[
    (Dimension::MASS, "mass"),
    (Dimension::LENGTH, "length"),
    (Dimension::TIME, "time"),
    (Dimension::CURRENT, "current"),
    (Dimension::TEMPERATURE, "temperature"),
];

/// Familiar names of dimensions, as mechanics uses them.
const NAMES: &[(Dimension, &str)] = &[
    (Dimension::MASS, "mass"),
    (Dimension::LENGTH, "length"),
    (Dimension::TIME, "time"),
    (Dimension::CURRENT, "current"),
    (Dimension::TEMPERATURE, "temperature"),
    (Dimension::mechanical(0, 2, 0), "area"),
    (Dimension::mechanical(0, 3, 0), "volume"),
    (Dimension::mechanical(0, 1, -1), "velocity"),
    (Dimension::mechanical(0, 1, -2), "acceleration"),
    (Dimension::mechanical(0, 0, -1), "frequency"),
    (Dimension::mechanical(0, 0, -2), "angular acceleration"),
    (Dimension::mechanical(1, 1, -1), "momentum"),
    (Dimension::mechanical(1, 1, -2), "force"),
    (Dimension::ENERGY, "energy"),
    (Dimension::mechanical(1, 2, -3), "power"),
    (Dimension::mechanical(1, -1, -2), "pressure"),
    (Dimension::mechanical(1, 2, -1), "angular momentum"),
    (Dimension::mechanical(1, 2, 0), "moment of inertia"),
    (Dimension::mechanical(1, 0, -2), "stiffness"),
    (Dimension::mechanical(1, 0, -1), "damping coefficient"),
    (Dimension::mechanical(1, -3, 0), "density"),
    (Dimension::mechanical(0, 2, -2), "energy per mass"),
];

/// Superscript digits for exponents.
fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut out = String::new();
    if n < 0 {
        out.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        out.push(c.to_digit(10).map_or(c, |d| DIGITS[d as usize]));
    }
    out
}

/// `kg`, `m²`, `m^(1/2)`: one base unit to a (positive) scaled power.
fn factor(unit: &str, scaled: i32) -> String {
    if scaled == DENOMINATOR {
        unit.to_string()
    } else if scaled % DENOMINATOR == 0 {
        format!("{unit}{}", superscript(scaled / DENOMINATOR))
    } else {
        let g = gcd(scaled, DENOMINATOR);
        format!("{unit}^({}/{})", scaled / g, DENOMINATOR / g)
    }
}

/// Greatest common divisor of two positive integers.
fn gcd(a: i32, b: i32) -> i32 {
    if b == 0 { a.abs() } else { gcd(b, a % b) }
}

/// SI base units with `·` between factors and one `/`: `kg·m²/s²`, `1/s`, `1` for none.
impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let part = |positive: bool| -> Vec<String> {
            BASE_UNITS
                .iter()
                .zip(self.scaled)
                .filter(|(_, a)| if positive { *a > 0 } else { *a < 0 })
                .map(|(unit, a)| factor(unit, a.abs()))
                .collect()
        };
        let (up, down) = (part(true), part(false));
        let numerator = if up.is_empty() { "1".to_string() } else { up.join("·") };
        match down.len() {
            0 => f.write_str(&numerator),
            1 => write!(f, "{numerator}/{}", down[0]),
            _ => write!(f, "{numerator}/({})", down.join("·")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Dimension;

    #[test]
    fn energy_prints_in_base_units_with_its_name() {
        assert_eq!(Dimension::ENERGY.describe(), "kg·m²/s² (energy)");
        assert_eq!(Dimension::mechanical(1, 1, -2).describe(), "kg·m/s² (force)");
        assert_eq!(Dimension::mechanical(0, 0, -1).to_string(), "1/s");
        assert_eq!(Dimension::mechanical(1, 0, -1).div(Dimension::LENGTH).to_string(), "kg/(m·s)");
        assert_eq!(Dimension::NONE.describe(), "dimensionless");
        assert_eq!(Dimension::LENGTH.pow_ratio(1, 2).map(|d| d.to_string()).as_deref(), Some("m^(1/2)"));
    }

    #[test]
    fn the_missing_factor_is_named() {
        let force = Dimension::mechanical(1, 1, -2);
        assert_eq!(force.fix_towards(Dimension::ENERGY).as_deref(), Some("multiply by a length?"));
        assert_eq!(Dimension::ENERGY.fix_towards(force).as_deref(), Some("divide by a length?"));
        let momentum = Dimension::mechanical(1, 1, -1);
        assert_eq!(momentum.fix_towards(Dimension::ENERGY).as_deref(), Some("multiply by a velocity?"));
        assert_eq!(Dimension::ENERGY.fix_towards(Dimension::ENERGY), None);
    }
}
