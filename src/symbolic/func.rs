//! The one table of elementary functions, shared by the evaluator and the JIT.
//!
//! Each entry names the function as the language spells it, its arity, and
//! the `extern "C"` implementation that both the evaluator calls and the JIT
//! registers as an imported symbol, so the two agree bit for bit. Nothing
//! else in mech calls `f64::sin` and friends (see `clippy.toml`).
//!
//! `sin` and `cos` are both computed by [`SINCOS`], which returns the two
//! together (one range reduction instead of two: a model with `sin(q)`
//! nearly always has `cos(q)` too). On glibc it is the C library's own
//! `sincos`; elsewhere a portable `mech_sincos`. The table's `sin` and `cos` take one
//! component of it, so a kernel that calls [`SINCOS`] once for both gets
//! the same bits as the evaluator calling `sin` and `cos` one at a time,
//! whatever the platform's libm does inside.
//!
//! `abs`, `sign`, `min` and `max` are not smooth. The JIT computes them
//! inline (`fabs`, a compare-and-select chain, `fmin`, `fmax`), so their
//! definitions here ([`sign`], [`min`], [`max`]) follow Cranelift's
//! semantics exactly, NaN and signed zeros included: `sign(0) = 0`,
//! `sign(NaN)` is NaN, `min`/`max` return NaN when either argument is NaN
//! and order −0 below +0.

/// An elementary function.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum Func {
    /// `sin`
    Sin,
    /// `cos`
    Cos,
    /// `tan`
    Tan,
    /// `asin`
    Asin,
    /// `acos`
    Acos,
    /// `atan`
    Atan,
    /// `atan2(y, x)`
    Atan2,
    /// `sinh`
    Sinh,
    /// `cosh`
    Cosh,
    /// `tanh`
    Tanh,
    /// `exp`
    Exp,
    /// `log` (natural)
    Log,
    /// `abs`
    Abs,
    /// `sign`: −1, 0 or 1 (the derivative of `abs`); see [`sign`].
    Sign,
    /// `min(a, b)`; see [`min`].
    Min,
    /// `max(a, b)`; see [`max`].
    Max,
}

/// How a function is computed.
#[derive(Clone, Copy)]
pub enum Implementation {
    /// One argument.
    Unary(extern "C" fn(f64) -> f64),
    /// Two arguments.
    Binary(extern "C" fn(f64, f64) -> f64),
}

/// One row of the table.
pub struct FuncInfo {
    /// The function.
    pub func: Func,
    /// Its name in the language (and the symbol name the JIT imports).
    pub name: &'static str,
    /// The machine implementation.
    pub implementation: Implementation,
}

impl FuncInfo {
    /// Number of arguments.
    pub fn arity(&self) -> usize {
        match self.implementation {
            Implementation::Unary(_) => 1,
            Implementation::Binary(_) => 2,
        }
    }
}

macro_rules! unary {
    ($name:ident, $body:expr) => {
        #[allow(clippy::disallowed_methods)]
        extern "C" fn $name(x: f64) -> f64 {
            $body(x)
        }
    };
}

/// `sin(x)` and `cos(x)` together, written to `sin` and `cos`: the one
/// implementation of both (see the module docs), called through its
/// address by generated code.
pub type SinCosFn = extern "C" fn(x: f64, sin: &mut f64, cos: &mut f64);

#[cfg(all(target_os = "linux", target_env = "gnu"))]
// SAFETY: glibc's libm (which the standard library links) defines
// `void sincos(double x, double *sin, double *cos)`; it writes both
// pointers and nothing else, so exclusive references are valid arguments.
unsafe extern "C" {
    safe fn sincos(x: f64, sin: &mut f64, cos: &mut f64);
}

/// [`SinCosFn`] on platforms without glibc's `sincos`.
#[allow(clippy::disallowed_methods, dead_code)]
extern "C" fn mech_sincos(x: f64, sin: &mut f64, cos: &mut f64) {
    *sin = x.sin();
    *cos = x.cos();
}

/// The implementation of `sin` and `cos` (see the module docs).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub const SINCOS: SinCosFn = sincos;

/// The implementation of `sin` and `cos` (see the module docs).
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub const SINCOS: SinCosFn = mech_sincos;

/// The symbol name under which the JIT imports [`SINCOS`].
pub const SINCOS_SYMBOL: &str = "mech_sincos";

extern "C" fn mech_sin(x: f64) -> f64 {
    let (mut sin, mut cos) = (0.0, 0.0);
    SINCOS(x, &mut sin, &mut cos);
    sin
}

extern "C" fn mech_cos(x: f64) -> f64 {
    let (mut sin, mut cos) = (0.0, 0.0);
    SINCOS(x, &mut sin, &mut cos);
    cos
}

unary!(mech_tan, f64::tan);
unary!(mech_asin, f64::asin);
unary!(mech_acos, f64::acos);
unary!(mech_atan, f64::atan);
unary!(mech_sinh, f64::sinh);
unary!(mech_cosh, f64::cosh);
unary!(mech_tanh, f64::tanh);
unary!(mech_exp, f64::exp);
unary!(mech_log, f64::ln);
unary!(mech_abs, f64::abs);

/// `sign(x)`: 1 for x > 0, −1 for x < 0, 0 for x = ±0 (always +0), and NaN
/// for NaN, so an undefined argument is not hidden. Written as the JIT
/// computes it: the last case is `x − x`, which is +0 for either zero and
/// NaN for NaN.
#[allow(clippy::eq_op)]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x - x
    }
}

/// `min(a, b)` with the IEEE 754-2019 `minimum` rules, which are Cranelift's
/// `fmin`: NaN when either argument is NaN, and −0 below +0. (Rust's
/// `f64::min` differs on both counts, so it is not used.)
pub fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a < b {
        a
    } else if b < a {
        b
    } else {
        // Equal: the same number, or +0 and −0, whose minimum is −0.
        f64::from_bits(a.to_bits() | b.to_bits())
    }
}

/// `max(a, b)` with the IEEE 754-2019 `maximum` rules, which are Cranelift's
/// `fmax`: NaN when either argument is NaN, and +0 above −0.
pub fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a > b {
        a
    } else if b > a {
        b
    } else {
        // Equal: the same number, or +0 and −0, whose maximum is +0.
        f64::from_bits(a.to_bits() & b.to_bits())
    }
}

extern "C" fn mech_sign(x: f64) -> f64 {
    sign(x)
}

extern "C" fn mech_min(a: f64, b: f64) -> f64 {
    min(a, b)
}

extern "C" fn mech_max(a: f64, b: f64) -> f64 {
    max(a, b)
}

#[allow(clippy::disallowed_methods)]
extern "C" fn mech_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

/// `x ^ y` for exponents that are not integers or halves (those are expanded
/// into multiplications and square roots by both evaluator and JIT).
#[allow(clippy::disallowed_methods)]
pub extern "C" fn mech_pow(x: f64, y: f64) -> f64 {
    x.powf(y)
}

/// The symbol name under which the JIT imports [`mech_pow`].
pub const POW_SYMBOL: &str = "mech_pow";

/// The table, in [`Func`] order.
pub static FUNCTIONS: &[FuncInfo] = &[
    FuncInfo { func: Func::Sin, name: "sin", implementation: Implementation::Unary(mech_sin) },
    FuncInfo { func: Func::Cos, name: "cos", implementation: Implementation::Unary(mech_cos) },
    FuncInfo { func: Func::Tan, name: "tan", implementation: Implementation::Unary(mech_tan) },
    FuncInfo { func: Func::Asin, name: "asin", implementation: Implementation::Unary(mech_asin) },
    FuncInfo { func: Func::Acos, name: "acos", implementation: Implementation::Unary(mech_acos) },
    FuncInfo { func: Func::Atan, name: "atan", implementation: Implementation::Unary(mech_atan) },
    FuncInfo { func: Func::Atan2, name: "atan2", implementation: Implementation::Binary(mech_atan2) },
    FuncInfo { func: Func::Sinh, name: "sinh", implementation: Implementation::Unary(mech_sinh) },
    FuncInfo { func: Func::Cosh, name: "cosh", implementation: Implementation::Unary(mech_cosh) },
    FuncInfo { func: Func::Tanh, name: "tanh", implementation: Implementation::Unary(mech_tanh) },
    FuncInfo { func: Func::Exp, name: "exp", implementation: Implementation::Unary(mech_exp) },
    FuncInfo { func: Func::Log, name: "log", implementation: Implementation::Unary(mech_log) },
    FuncInfo { func: Func::Abs, name: "abs", implementation: Implementation::Unary(mech_abs) },
    FuncInfo { func: Func::Sign, name: "sign", implementation: Implementation::Unary(mech_sign) },
    FuncInfo { func: Func::Min, name: "min", implementation: Implementation::Binary(mech_min) },
    FuncInfo { func: Func::Max, name: "max", implementation: Implementation::Binary(mech_max) },
];

impl Func {
    /// This function's row of [`FUNCTIONS`].
    pub fn info(self) -> &'static FuncInfo {
        &FUNCTIONS[self as usize]
    }

    /// Looks a function up by its name in the language (`sqrt` is not here:
    /// it is `x^(1/2)`).
    pub fn from_name(name: &str) -> Option<Func> {
        FUNCTIONS.iter().find(|f| f.name == name).map(|f| f.func)
    }

    /// The language name.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Applies the function to numbers (the evaluator's path).
    pub fn apply(self, args: &[f64]) -> f64 {
        match self.info().implementation {
            Implementation::Unary(f) => f(args[0]),
            Implementation::Binary(f) => f(args[0], args[1]),
        }
    }
}

/// `sqrt`, shared for the same reason as the table (IEEE-exact, so the JIT's
/// `sqrt` instruction agrees with it).
#[allow(clippy::disallowed_methods)]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_in_enum_order() {
        for (i, row) in FUNCTIONS.iter().enumerate() {
            assert_eq!(row.func as usize, i, "{} out of order", row.name);
            assert_eq!(Func::from_name(row.name), Some(row.func));
        }
        assert_eq!(Func::Atan2.info().arity(), 2);
    }

    #[test]
    fn sin_and_cos_are_the_components_of_sincos() {
        for x in [0.0, -0.0, 0.5, -1.25, 3.0, 1e6, 1e300, f64::INFINITY, f64::NAN] {
            let (mut sin, mut cos) = (0.0, 0.0);
            SINCOS(x, &mut sin, &mut cos);
            assert_eq!(Func::Sin.apply(&[x]).to_bits(), sin.to_bits(), "sin({x})");
            assert_eq!(Func::Cos.apply(&[x]).to_bits(), cos.to_bits(), "cos({x})");
        }
        let (mut sin, mut cos) = (0.0, 0.0);
        SINCOS(0.5, &mut sin, &mut cos);
        assert!((sin - 0.479_425_538_604_203).abs() < 1e-15 && (cos - 0.877_582_561_890_372_8).abs() < 1e-15);
        // The fallback agrees with the platform's sin and cos to the last
        // bit or so, wherever it is used.
        mech_sincos(0.5, &mut sin, &mut cos);
        assert!((sin - 0.479_425_538_604_203).abs() < 1e-15 && (cos - 0.877_582_561_890_372_8).abs() < 1e-15);
    }
}
