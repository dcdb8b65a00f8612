//! Printing expressions in the language's own syntax (it parses back to an
//! equal expression) and in LaTeX. Both styles share one walk: a sum is
//! printed term by term with signs pulled out, a product as numerator over
//! denominator.

use std::cell::RefCell;
use std::rc::Rc;

use super::arena::{ExprArena, FastMap};
use super::node::{ExprId, Node};
use super::rational::{Number, pi_multiple};

/// Output syntax.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Style {
    /// mech syntax: `1/2*m*l^2*theta'^2`.
    Text,
    /// LaTeX: `\frac{1}{2} m l^{2} \dot{\theta}^{2}`.
    Latex,
    /// What SymPy's `sympify` reads: `1/2*m*l**2*theta_dot**2` (a velocity
    /// `q'` is the symbol `q_dot`, an acceleration `q_ddot`; `Abs`, `Min`,
    /// `Max`).
    Sympy,
}

const PREC_ADD: u8 = 1;
const PREC_MUL: u8 = 2;
const PREC_POW: u8 = 3;
const PREC_ATOM: u8 = 4;

impl ExprArena {
    /// The expression in mech syntax.
    pub fn to_text(&self, id: ExprId) -> String {
        Printer::new(self, Style::Text).expr(id, 0)
    }

    /// The expression as LaTeX (math mode, no delimiters).
    pub fn to_latex(&self, id: ExprId) -> String {
        Printer::new(self, Style::Latex).expr(id, 0)
    }

    /// The expression as SymPy reads it ([`Style::Sympy`]).
    pub fn to_sympy(&self, id: ExprId) -> String {
        Printer::new(self, Style::Sympy).expr(id, 0)
    }
}

/// One printing of one expression. Each node's text is made once and
/// remembered (a DAG shares subexpressions, and ordering a product's factors
/// reads their text too), so printing costs about the length of the output.
struct Printer<'a> {
    arena: &'a ExprArena,
    style: Style,
    /// `expr_prec` per node.
    printed: RefCell<FastMap<ExprId, (Rc<str>, u8)>>,
    /// The text products order a factor by, per base (see `display_order`).
    order_keys: RefCell<FastMap<ExprId, (u8, Rc<str>)>>,
    /// The mech-syntax printer the factors of products are ordered by
    /// (`None` when this printer prints mech syntax itself).
    keys: Option<Box<Printer<'a>>>,
}

/// A product split for printing: sign, numerator and denominator factors.
struct Fraction {
    negative: bool,
    numerator: Vec<Rc<str>>,
    denominator: Vec<Rc<str>>,
}

impl<'a> Printer<'a> {
    fn new(arena: &'a ExprArena, style: Style) -> Printer<'a> {
        let keys = (style != Style::Text).then(|| Box::new(Printer::new(arena, Style::Text)));
        Printer { arena, style, printed: RefCell::default(), order_keys: RefCell::default(), keys }
    }

    fn latex(&self) -> bool {
        self.style == Style::Latex
    }

    fn paren(&self, s: String) -> String {
        if self.latex() { format!("\\left({s}\\right)") } else { format!("({s})") }
    }

    /// Prints `id` in a context of precedence `ctx`: parenthesised if the
    /// expression binds looser.
    fn expr(&self, id: ExprId, ctx: u8) -> String {
        self.shared(id, ctx).to_string()
    }

    /// [`Printer::expr`] without copying a remembered text.
    fn shared(&self, id: ExprId, ctx: u8) -> Rc<str> {
        let (s, prec) = self.printed(id);
        if prec < ctx { self.paren(s.to_string()).into() } else { s }
    }

    /// `expr_prec`, remembered.
    fn printed(&self, id: ExprId) -> (Rc<str>, u8) {
        if let Some((s, prec)) = self.printed.borrow().get(&id) {
            return (Rc::clone(s), *prec);
        }
        let (s, prec) = self.expr_prec(id);
        let s: Rc<str> = s.into();
        self.printed.borrow_mut().insert(id, (Rc::clone(&s), prec));
        (s, prec)
    }

    fn expr_prec(&self, id: ExprId) -> (String, u8) {
        match self.arena.node(id) {
            Node::Add(ts) => (self.sum(ts), PREC_ADD),
            Node::Num(n) if n.is_negative() => (self.term(id), PREC_ADD),
            Node::Num(Number::Rational(_, d)) if *d != 1 => (self.term(id), PREC_MUL),
            Node::Num(Number::Float(x)) if pi_multiple(x.abs()).is_some() => (self.term(id), PREC_MUL),
            Node::Mul(_) => {
                let s = self.term(id);
                let prec = if s.starts_with('-') { PREC_ADD } else { PREC_MUL };
                (s, prec)
            }
            Node::Pow([_, e]) if self.arena.as_number(*e).is_some_and(|n| n.is_negative()) => (self.term(id), PREC_MUL),
            Node::Pow([b, e]) => self.power(*b, *e),
            Node::Num(n) => (self.number(*n), PREC_ATOM),
            Node::Sym(s) => (self.symbol(self.arena.symbol_name(*s)), PREC_ATOM),
            Node::Call(f, args) => {
                let args: Vec<String> = args.iter().map(|&a| self.expr(a, 0)).collect();
                let name = f.name();
                let s = if self.latex() && *f == super::func::Func::Abs {
                    format!("\\left|{}\\right|", args.join(", "))
                } else if self.latex() {
                    let known = ["sin", "cos", "tan", "sinh", "cosh", "tanh", "exp", "log", "min", "max"];
                    let head =
                        if known.contains(&name) { format!("\\{name}") } else { format!("\\operatorname{{{name}}}") };
                    format!("{head}\\left({}\\right)", args.join(", "))
                } else if self.style == Style::Sympy {
                    format!("{}({})", sympy_function(name), args.join(", "))
                } else {
                    format!("{name}({})", args.join(", "))
                };
                (s, PREC_ATOM)
            }
        }
    }

    fn sum(&self, terms: &[ExprId]) -> String {
        // Constants go last: `x - 2` reads better than `-2 + x`.
        let mut ordered: Vec<ExprId> = terms.iter().copied().filter(|&t| self.arena.as_number(t).is_none()).collect();
        ordered.extend(terms.iter().copied().filter(|&t| self.arena.as_number(t).is_some()));
        let mut out = String::new();
        for (i, &t) in ordered.iter().enumerate() {
            let f = self.fraction(t);
            let body = self.join_fraction(&f);
            match (i, f.negative) {
                (0, false) => out.push_str(&body),
                (0, true) => {
                    out.push('-');
                    out.push_str(&body);
                }
                (_, false) => {
                    out.push_str(" + ");
                    out.push_str(&body);
                }
                (_, true) => {
                    out.push_str(" - ");
                    out.push_str(&body);
                }
            }
        }
        out
    }

    /// A single term (product, power with negative exponent, or number) with its sign.
    fn term(&self, id: ExprId) -> String {
        let f = self.fraction(id);
        let body = self.join_fraction(&f);
        if f.negative { format!("-{body}") } else { body }
    }

    fn fraction(&self, id: ExprId) -> Fraction {
        let factors: Vec<ExprId> = match self.arena.node(id) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![id],
        };
        let mut f = Fraction { negative: false, numerator: Vec::new(), denominator: Vec::new() };
        let factors = self.display_order(factors);
        for x in factors {
            match self.arena.node(x) {
                Node::Num(n) => {
                    f.negative ^= n.is_negative();
                    match n.neg_if(n.is_negative()) {
                        Number::Rational(p, q) => {
                            if p != 1 {
                                f.numerator.push(p.to_string().into());
                            }
                            if q != 1 {
                                f.denominator.push(q.to_string().into());
                            }
                        }
                        Number::Float(x) => match pi_multiple(x.abs()) {
                            Some((p, q)) => {
                                if p != 1 {
                                    f.numerator.push(p.to_string().into());
                                }
                                f.numerator.push(if self.latex() { "\\pi".into() } else { "pi".into() });
                                if q != 1 {
                                    f.denominator.push(q.to_string().into());
                                }
                            }
                            None => f.numerator.push(self.number(Number::Float(x)).into()),
                        },
                    }
                }
                Node::Pow([b, e]) if self.arena.as_number(*e).is_some_and(|n| n.is_negative()) => {
                    let ne = self.arena.as_number(*e).map_or(Number::ONE, Number::neg);
                    f.denominator.push(self.power_of(*b, ne).into());
                }
                _ => f.numerator.push(self.shared(x, PREC_MUL + 1)),
            }
        }
        f
    }

    /// Factors in reading order: the number, then plain symbols
    /// alphabetically, then functions, then velocities and accelerations
    /// (`l^2*m*sin(theta)*theta''`).
    fn display_order(&self, mut factors: Vec<ExprId>) -> Vec<ExprId> {
        let key = |id: ExprId| {
            let base = match self.arena.node(id) {
                Node::Pow([b, _]) => *b,
                _ => id,
            };
            if let Some(k) = self.order_keys.borrow().get(&base) {
                return k.clone();
            }
            let rank = match self.arena.node(base) {
                Node::Num(_) => 0,
                Node::Sym(s) if self.arena.symbol_name(*s).ends_with('\'') => 3,
                Node::Sym(_) => 1,
                _ => 2,
            };
            let k = (rank, self.keys.as_deref().unwrap_or(self).shared(base, PREC_ATOM));
            self.order_keys.borrow_mut().insert(base, k.clone());
            k
        };
        factors.sort_by_cached_key(|&id| key(id));
        factors
    }

    fn join_fraction(&self, f: &Fraction) -> String {
        let sep = if self.latex() { " " } else { "*" };
        let num = if f.numerator.is_empty() { "1".to_string() } else { f.numerator.join(sep) };
        if f.denominator.is_empty() {
            return num;
        }
        if self.latex() {
            return format!("\\frac{{{num}}}{{{}}}", f.denominator.join(" "));
        }
        let den = if f.denominator.len() == 1 {
            f.denominator[0].to_string()
        } else {
            format!("({})", f.denominator.join("*"))
        };
        format!("{num}/{den}")
    }

    /// `b ^ e` for a positive numeric exponent, as an atom-or-power string.
    fn power_of(&self, b: ExprId, e: Number) -> String {
        if e.is_one() {
            return self.expr(b, PREC_POW + 1);
        }
        if e == Number::ratio(1, 2) {
            return self.sqrt(b);
        }
        format!("{}{}{}", self.expr(b, PREC_POW + 1), self.power_operator(), self.exponent_number(e))
    }

    /// `^`, or `**` for SymPy.
    fn power_operator(&self) -> &'static str {
        if self.style == Style::Sympy { "**" } else { "^" }
    }

    fn power(&self, b: ExprId, e: ExprId) -> (String, u8) {
        if let Some(n) = self.arena.as_number(e) {
            if n == Number::ratio(1, 2) {
                return (self.sqrt(b), PREC_ATOM);
            }
            let power = format!("{}{}{}", self.expr(b, PREC_POW + 1), self.power_operator(), self.exponent_number(n));
            return (power, PREC_POW);
        }
        let exp = if self.latex() { format!("{{{}}}", self.expr(e, 0)) } else { self.expr(e, PREC_POW + 1) };
        (format!("{}{}{}", self.expr(b, PREC_POW + 1), self.power_operator(), exp), PREC_POW)
    }

    fn sqrt(&self, b: ExprId) -> String {
        if self.latex() { format!("\\sqrt{{{}}}", self.expr(b, 0)) } else { format!("sqrt({})", self.expr(b, 0)) }
    }

    fn exponent_number(&self, n: Number) -> String {
        let s = self.number(n);
        if self.latex() {
            format!("{{{s}}}")
        } else if matches!(n, Number::Rational(p, 1) if p >= 0) {
            s
        } else {
            format!("({s})")
        }
    }

    fn number(&self, n: Number) -> String {
        match n {
            Number::Rational(p, 1) => p.to_string(),
            Number::Rational(p, q) if self.latex() => format!("\\frac{{{p}}}{{{q}}}"),
            Number::Rational(p, q) => format!("{p}/{q}"),
            Number::Float(x) => {
                let s = format!("{x:?}");
                match s.split_once('e') {
                    Some((mantissa, exponent)) if self.latex() => {
                        format!("{mantissa} \\times 10^{{{exponent}}}")
                    }
                    _ => s,
                }
            }
        }
    }

    fn symbol(&self, name: &str) -> String {
        match self.style {
            Style::Text => name.to_string(),
            Style::Latex => latex_symbol(name),
            Style::Sympy => sympy_symbol(name),
        }
    }
}

/// `theta1'` → `theta1_dot`, `x''` → `x_ddot`, more primes → `x_d3`, …
pub fn sympy_symbol(name: &str) -> String {
    let primes = name.chars().rev().take_while(|&c| c == '\'').count();
    let base = &name[..name.len() - primes];
    match primes {
        0 => base.to_string(),
        1 => format!("{base}_dot"),
        2 => format!("{base}_ddot"),
        k => format!("{base}_d{k}"),
    }
}

/// The SymPy name of a mech function where the two differ.
fn sympy_function(name: &str) -> &str {
    match name {
        "abs" => "Abs",
        "min" => "Min",
        "max" => "Max",
        other => other,
    }
}

/// `theta1'` → `\dot{\theta}_{1}`, `x''` → `\ddot{x}`, `omega` → `\omega`,
/// `p_theta` → `p_{\theta}`.
pub fn latex_symbol(name: &str) -> String {
    let primes = name.chars().rev().take_while(|&c| c == '\'').count();
    let base = &name[..name.len() - primes];
    if let Some((head, tail)) = base.split_once('_').filter(|(h, t)| !h.is_empty() && !t.is_empty()) {
        let s = format!("{}_{{{}}}", latex_symbol(head), latex_symbol(tail));
        return match primes {
            0 => s,
            1 => format!("\\dot{{{s}}}"),
            2 => format!("\\ddot{{{s}}}"),
            _ => format!("{s}^{{({primes})}}"),
        };
    }
    let digits_at = base.find(|c: char| c.is_ascii_digit()).filter(|&i| i > 0);
    let (stem, sub) = match digits_at {
        Some(i) if base[i..].chars().all(|c| c.is_ascii_digit()) => (&base[..i], Some(&base[i..])),
        _ => (base, None),
    };
    const GREEK: &[&str] = &[
        "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu",
        "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega", "Gamma", "Delta", "Theta",
        "Lambda", "Xi", "Pi", "Sigma", "Phi", "Psi", "Omega",
    ];
    let mut s = if GREEK.contains(&stem) {
        format!("\\{stem}")
    } else if stem.chars().count() > 1 {
        format!("\\mathrm{{{stem}}}")
    } else {
        stem.to_string()
    };
    s = match primes {
        0 => s,
        1 => format!("\\dot{{{s}}}"),
        2 => format!("\\ddot{{{s}}}"),
        _ => format!("{s}^{{({primes})}}"),
    };
    if let Some(sub) = sub {
        s = format!("{s}_{{{sub}}}");
    }
    s
}

impl Number {
    fn neg_if(self, cond: bool) -> Number {
        if cond { self.neg() } else { self }
    }
}
