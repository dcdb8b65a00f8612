//! Tests of the JIT against the reference evaluator (`symbolic::eval`).
//!
//! Results are compared bit for bit, with one exception: two NaNs count as
//! equal whatever their sign and payload. IEEE 754 does not specify which
//! payload an operation with NaN operands returns, and x86 returns the one of
//! its first operand, which depends on the operand order register
//! allocation picks for a commutative `addsd`/`mulsd`; the evaluator compiled
//! by rustc and the kernel compiled by Cranelift may pick differently. No
//! tolerance is needed for numbers: both sides perform the same IEEE
//! operations in the same order and call the same functions.

use std::panic::{AssertUnwindSafe, catch_unwind};

use super::module::{HostFunction, Jit};
use super::schedule::Tuning;
use super::{CompileOptions, Compiled, JitError, Kernel, KernelPlan, KernelSpec, compile, compile_tuned, compile_with};
use crate::symbolic::arena::ExprArena;
use crate::symbolic::eval::eval_many;
use crate::symbolic::func::{self, FUNCTIONS, Func};
use crate::symbolic::node::{ExprId, Node};
use crate::symbolic::rational::Number;
use crate::symbolic::symbol::SymbolId;

// ---------------------------------------------------------------------------
// Helpers.

/// A small deterministic generator (SplitMix64), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        low + (high - low) * unit
    }

    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
}

/// An arena with variables `x0…x2` and parameters `p0, p1`.
struct Fixture {
    arena: ExprArena,
    vars: Vec<SymbolId>,
    params: Vec<SymbolId>,
}

impl Fixture {
    fn new() -> Fixture {
        let mut arena = ExprArena::new();
        let vars = ["x0", "x1", "x2"].map(|name| arena.symbol(name)).to_vec();
        let params = ["p0", "p1"].map(|name| arena.symbol(name)).to_vec();
        Fixture { arena, vars, params }
    }

    fn sym(&mut self, symbol: SymbolId) -> ExprId {
        self.arena.intern(Node::Sym(symbol))
    }

    fn num(&mut self, number: Number) -> ExprId {
        self.arena.intern(Node::Num(number))
    }

    /// The leaves `x0, x1, x2, p0, p1`.
    fn symbol_leaves(&mut self) -> Vec<ExprId> {
        let symbols: Vec<SymbolId> = self.vars.iter().chain(&self.params).copied().collect();
        symbols.into_iter().map(|s| self.sym(s)).collect()
    }

    fn spec<'a>(&'a self, name: &'a str, outputs: &'a [ExprId]) -> KernelSpec<'a> {
        KernelSpec { name, vars: &self.vars, params: &self.params, outputs }
    }
}

/// What the evaluator computes for `spec` at `vars`, `params`.
fn reference(arena: &ExprArena, spec: &KernelSpec<'_>, vars: &[f64], params: &[f64]) -> Vec<f64> {
    let mut value_of = |symbol: SymbolId| {
        if let Some(j) = spec.vars.iter().position(|&s| s == symbol) {
            vars[j]
        } else {
            let k = spec.params.iter().position(|&s| s == symbol).expect("bound symbol");
            params[k]
        }
    };
    eval_many(arena, spec.outputs, &mut value_of)
}

/// Bit equality, with all NaNs equal (see the module docs).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Calls `kernel` and the evaluator at one point, asserts that they agree,
/// and returns the number of finite outputs.
fn check_point(arena: &ExprArena, kernel: &Kernel, spec: &KernelSpec<'_>, vars: &[f64], params: &[f64]) -> usize {
    let mut out = vec![f64::from_bits(0x7ff4_dead_beef_0000); kernel.n_outputs()];
    kernel.call(vars, params, &mut out);
    let expected = reference(arena, spec, vars, params);
    for (i, (&jit, &eval)) in out.iter().zip(&expected).enumerate() {
        assert!(
            same(jit, eval),
            "kernel `{}` output {i} ({:?}) at vars {vars:?} params {params:?}: jit {jit:e} ({:#018x}) != eval {eval:e} ({:#018x})",
            spec.name,
            spec.outputs[i],
            jit.to_bits(),
            eval.to_bits()
        );
    }
    out.iter().filter(|x| x.is_finite()).count()
}

/// Input values: mostly moderate, sometimes special.
fn random_input(rng: &mut Rng) -> f64 {
    const SPECIAL: [f64; 10] = [0.0, -0.0, 1.0, -1.0, 0.5, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e-310, 1e300];
    if rng.below(20) == 0 { rng.pick(&SPECIAL) } else { rng.uniform(-2.5, 2.5) }
}

/// Exponents of every [`crate::symbolic::eval::PowPlan`] kind, including the
/// boundaries (0 and 1, ±16 vs ±17, ±15/2 vs ±17/2) and a float equal to a
/// half-integer (planned by representation, so `General`).
fn exponents() -> Vec<Number> {
    let mut exponents: Vec<Number> = (-17..=17).map(Number::int).collect();
    exponents.extend((-17..=17).filter(|k| k % 2 != 0).map(|k| Number::ratio(k, 2)));
    exponents.extend([
        Number::ratio(1, 3),
        Number::ratio(-2, 3),
        Number::ratio(5, 4),
        Number::Float(0.37),
        Number::Float(2.5),
    ]);
    exponents
}

fn random_number(rng: &mut Rng) -> Number {
    match rng.below(3) {
        0 => Number::int(rng.below(21) as i64 - 10),
        1 => Number::ratio(rng.below(41) as i64 - 20, 1 + rng.below(12) as i64),
        _ => Number::Float(rng.uniform(-5.0, 5.0)),
    }
}

/// Interns `n_nodes` random nodes over `leaves` (every node kind, every
/// function, every kind of exponent, operands in any order and repeated) and
/// returns every node made, leaves first.
fn random_dag(rng: &mut Rng, arena: &mut ExprArena, leaves: &[ExprId], n_nodes: usize) -> Vec<ExprId> {
    let exponents = exponents();
    let mut pool = leaves.to_vec();
    for _ in 0..3 {
        pool.push(arena.intern(Node::Num(random_number(rng))));
    }
    for _ in 0..n_nodes {
        // Favour recent nodes, so that the DAG is deep as well as wide.
        let operand = |rng: &mut Rng| {
            if rng.below(2) == 0 { pool[pool.len() - 1 - rng.below(pool.len().min(6))] } else { rng.pick(&pool) }
        };
        let node = match rng.below(12) {
            0..=2 => Node::Add((0..2 + rng.below(3)).map(|_| operand(rng)).collect()),
            3..=5 => Node::Mul((0..2 + rng.below(3)).map(|_| operand(rng)).collect()),
            6 => {
                let exponent = arena.intern(Node::Num(rng.pick(&exponents)));
                Node::Pow([operand(rng), exponent])
            }
            7 => Node::Pow([operand(rng), operand(rng)]),
            8..=10 => {
                let row = &FUNCTIONS[rng.below(FUNCTIONS.len())];
                Node::Call(row.func, (0..row.arity()).map(|_| operand(rng)).collect())
            }
            _ => Node::Num(random_number(rng)),
        };
        pool.push(arena.intern(node));
    }
    pool
}

/// A DAG whose values stay finite at moderate inputs (sums of products of
/// bounded functions), shaped like a mass matrix: each node uses a recent
/// node (so nearly all are reachable from the last ones) and any earlier one
/// (so many values live long).
fn tame_dag(rng: &mut Rng, arena: &mut ExprArena, leaves: &[ExprId], n_nodes: usize) -> Vec<ExprId> {
    let mut pool = leaves.to_vec();
    let half = arena.intern(Node::Num(Number::ratio(1, 2)));
    let two = arena.intern(Node::Num(Number::int(2)));
    while pool.len() < leaves.len() + n_nodes {
        let a = pool[pool.len() - 1 - rng.below(pool.len().min(4))];
        let b = rng.pick(&pool);
        let node = match rng.below(6) {
            0 => Node::Add(Box::new([a, b])),
            1 => {
                let coefficient = arena.intern(Node::Num(Number::ratio(rng.below(7) as i64 - 3, 4)));
                Node::Mul(Box::new([coefficient, a, b]))
            }
            2 => Node::Call(rng.pick(&[Func::Sin, Func::Cos, Func::Tanh, Func::Atan]), Box::new([a])),
            3 => Node::Call(Func::Atan2, Box::new([a, b])),
            4 => Node::Mul(Box::new([half, a])),
            _ => {
                let bounded = arena.intern(Node::Call(Func::Sin, Box::new([a])));
                Node::Pow([bounded, two])
            }
        };
        pool.push(arena.intern(node));
    }
    pool
}

// ---------------------------------------------------------------------------
// Agreement with the evaluator.

#[test]
fn random_dags_jit_vs_eval() {
    let mut rng = Rng(0x5eed_0001);
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let mut all_outputs = Vec::new();
    for _ in 0..60 {
        let n_nodes = 40 + rng.below(60);
        let pool = random_dag(&mut rng, &mut fixture.arena, &leaves, n_nodes);
        let mut outputs: Vec<ExprId> = pool[pool.len() - 4..].to_vec();
        outputs.extend((0..6).map(|_| rng.pick(&pool)));
        all_outputs.push(outputs);
    }
    let names: Vec<String> = (0..all_outputs.len()).map(|i| format!("random_{i}")).collect();
    let specs: Vec<KernelSpec<'_>> =
        names.iter().zip(&all_outputs).map(|(name, outputs)| fixture.spec(name, outputs)).collect();
    let compiled = compile(&fixture.arena, &specs).expect("random DAGs compile");
    let (mut n_checked, mut n_finite) = (0, 0);
    for (kernel, spec) in compiled.kernels().iter().zip(&specs) {
        for _ in 0..60 {
            let vars: Vec<f64> = (0..3).map(|_| random_input(&mut rng)).collect();
            let params: Vec<f64> = (0..2).map(|_| random_input(&mut rng)).collect();
            n_finite += check_point(&fixture.arena, kernel, spec, &vars, &params);
            n_checked += kernel.n_outputs();
        }
    }
    assert_eq!(n_checked, 60 * 60 * 10);
    // Random DAGs overflow and leave function domains (log, asin, sqrt of
    // negatives) often; make sure many comparisons are still between numbers.
    assert!(n_finite * 3 > n_checked, "only {n_finite} of {n_checked} outputs are finite");
}

#[test]
fn every_table_function_jit_vs_eval() {
    let values =
        [0.0, -0.0, 0.3, -0.7, 1.0, -1.0, 2.5, -40.0, 710.0, 1e-310, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
    for row in FUNCTIONS {
        let mut fixture = Fixture::new();
        let leaves = fixture.symbol_leaves();
        let call = fixture.arena.intern(Node::Call(row.func, leaves[..row.arity()].into()));
        let outputs = [call];
        let spec = fixture.spec(row.name, &outputs);
        let compiled = compile(&fixture.arena, &[spec]).expect("compiles");
        for &x in &values {
            for &y in &values {
                check_point(&fixture.arena, compiled.kernel(0), &spec, &[x, y, 0.0], &[0.0, 0.0]);
            }
        }
    }
}

#[test]
fn every_power_kind_jit_vs_eval() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let mut outputs: Vec<ExprId> = exponents()
        .into_iter()
        .map(|exponent| {
            let exponent = fixture.num(exponent);
            fixture.arena.intern(Node::Pow([leaves[0], exponent]))
        })
        .collect();
    outputs.push(fixture.arena.intern(Node::Pow([leaves[0], leaves[3]])));
    let spec = fixture.spec("powers", &outputs);
    let compiled = compile(&fixture.arena, &[spec]).expect("compiles");
    let mut rng = Rng(7);
    let bases = [0.0, -0.0, 1.0, -1.0, 0.5, -2.0, 1.7, 3.0, 1e-200, 1e200, f64::INFINITY, f64::NAN];
    for &x in &bases {
        check_point(&fixture.arena, compiled.kernel(0), &spec, &[x, 0.0, 0.0], &[rng.uniform(-3.0, 3.0), 0.0]);
    }
    for _ in 0..500 {
        let x = rng.uniform(-4.0, 4.0);
        check_point(&fixture.arena, compiled.kernel(0), &spec, &[x, 0.0, 0.0], &[rng.uniform(-3.0, 3.0), 0.0]);
    }
}

#[test]
fn simple_pendulum_kernel() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let minus_g = fixture.num(Number::ratio(-981, 100));
    let sine = fixture.arena.intern(Node::Call(Func::Sin, Box::new([leaves[0]])));
    let force = fixture.arena.intern(Node::Mul(Box::new([minus_g, sine])));
    let outputs = [leaves[1], force];
    let spec = KernelSpec { name: "pendulum", vars: &fixture.vars[..2], params: &[], outputs: &outputs };
    let compiled = compile(&fixture.arena, &[spec]).expect("compiles");
    let mut out = [0.0; 2];
    compiled.kernel(0).call(&[0.5, 1.25], &[], &mut out);
    assert_eq!(out, [1.25, -4.703164533707231]);
    check_point(&fixture.arena, compiled.kernel(0), &spec, &[0.5, 1.25], &[]);
}

#[test]
fn large_expression_compiles_and_matches() {
    let mut rng = Rng(0x0001_a29e);
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    // Deep enough (a chain of thousands of nodes) that a recursive emitter
    // would overflow a test thread's stack; no larger, to keep the suite fast.
    let pool = tame_dag(&mut rng, &mut fixture.arena, &leaves, 30_000);
    let mut outputs: Vec<ExprId> = pool[pool.len() - 200..].to_vec();
    outputs.extend((0..300).map(|_| rng.pick(&pool)));
    let spec = fixture.spec("large", &outputs);
    let n_nodes = fixture.arena.topological_order(&outputs).len();
    assert!(n_nodes > 20_000, "only {n_nodes} reachable nodes");
    let compiled = compile(&fixture.arena, &[spec]).expect("a large kernel compiles");
    let mut n_finite = 0;
    for _ in 0..3 {
        let vars: Vec<f64> = (0..3).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let params: Vec<f64> = (0..2).map(|_| rng.uniform(-2.0, 2.0)).collect();
        n_finite += check_point(&fixture.arena, compiled.kernel(0), &spec, &vars, &params);
    }
    assert_eq!(n_finite, 3 * outputs.len());
}

// ---------------------------------------------------------------------------
// Kernels, modules and inputs.

#[test]
fn params_change_outputs_without_recompiling() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let scaled = fixture.arena.intern(Node::Mul(Box::new([leaves[3], leaves[0]])));
    let shifted = fixture.arena.intern(Node::Add(Box::new([scaled, leaves[4]])));
    let outputs = [shifted];
    let spec = fixture.spec("affine", &outputs);
    let compiled = compile(&fixture.arena, &[spec]).expect("compiles");
    let kernel = compiled.kernel(0);
    let mut out = [0.0];
    kernel.call(&[3.0, 0.0, 0.0], &[2.0, 1.0], &mut out);
    assert_eq!(out, [7.0]);
    kernel.call(&[3.0, 0.0, 0.0], &[-1.0, 0.5], &mut out);
    assert_eq!(out, [-2.5]);
}

#[test]
fn several_kernels_in_one_module() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let cosine = fixture.arena.intern(Node::Call(Func::Cos, Box::new([leaves[1]])));
    let product = fixture.arena.intern(Node::Mul(Box::new([leaves[0], cosine])));
    let first_outputs = [product, cosine];
    let second_outputs = [cosine];
    let first = KernelSpec { name: "first", vars: &fixture.vars, params: &[], outputs: &first_outputs };
    // The same symbol is a variable of one kernel and a parameter of another.
    let second = KernelSpec { name: "second", vars: &[], params: &fixture.vars[1..2], outputs: &second_outputs };
    let compiled = compile(&fixture.arena, &[first, second]).expect("compiles");
    assert_eq!(compiled.len(), 2);
    assert_eq!((compiled.kernel(0).name(), compiled.kernel(1).name()), ("first", "second"));
    assert_eq!((compiled.kernel(1).n_vars(), compiled.kernel(1).n_params()), (0, 1));
    check_point(&fixture.arena, compiled.kernel(0), &first, &[2.0, 0.25, 9.0], &[]);
    check_point(&fixture.arena, compiled.kernel(1), &second, &[], &[0.25]);
}

#[test]
fn plain_repeated_and_missing_outputs() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let third = fixture.num(Number::ratio(1, 3));
    let float = fixture.num(Number::Float(-2.75e-3));
    let outputs = [third, leaves[2], float, leaves[2], leaves[4]];
    let spec = fixture.spec("plain", &outputs);
    let empty = fixture.spec("empty", &[]);
    let compiled = compile(&fixture.arena, &[spec, empty]).expect("compiles");
    let mut out = [0.0; 5];
    compiled.kernel(0).call(&[1.0, 2.0, 3.0], &[4.0, 5.0], &mut out);
    assert_eq!(out, [1.0 / 3.0, 3.0, -2.75e-3, 3.0, 5.0]);
    compiled.kernel(1).call(&[1.0, 2.0, 3.0], &[4.0, 5.0], &mut []);
    assert_eq!(compiled.kernel(1).n_outputs(), 0);
    assert!(compile(&fixture.arena, &[]).expect("nothing to compile").is_empty());
}

#[test]
fn unbound_symbol_is_an_error() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let sum = fixture.arena.intern(Node::Add(Box::new([leaves[0], leaves[4]])));
    let outputs = [sum];
    let good = fixture.spec("good", &outputs);
    let bad = KernelSpec { name: "bad", vars: &fixture.vars, params: &fixture.params[..1], outputs: &outputs };
    match compile(&fixture.arena, &[good, bad]) {
        Err(JitError::UnboundSymbol { kernel, name }) => {
            assert_eq!((kernel.as_str(), name.as_str()), ("bad", "p1"))
        }
        other => panic!("expected UnboundSymbol, got {other:?}"),
    }
}

#[test]
fn repeated_input_is_an_error() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let outputs = [leaves[0]];
    let params = [fixture.params[0], fixture.vars[0]];
    let spec = KernelSpec { name: "twice", vars: &fixture.vars, params: &params, outputs: &outputs };
    match compile(&fixture.arena, &[spec]) {
        Err(JitError::DuplicateInput { kernel, name }) => {
            assert_eq!((kernel.as_str(), name.as_str()), ("twice", "x0"))
        }
        other => panic!("expected DuplicateInput, got {other:?}"),
    }
}

#[test]
fn wrong_buffer_lengths_panic_before_the_call() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let outputs = [leaves[0]];
    let spec = fixture.spec("lengths", &outputs);
    let compiled = compile(&fixture.arena, &[spec]).expect("compiles");
    let kernel = compiled.kernel(0);
    let mut out = [0.0];
    let short_vars = catch_unwind(AssertUnwindSafe(|| kernel.call(&[1.0], &[0.0, 0.0], &mut out)));
    let long_out = catch_unwind(AssertUnwindSafe(|| kernel.call(&[1.0; 3], &[0.0; 2], &mut [0.0; 2])));
    assert!(short_vars.is_err() && long_out.is_err());
}

#[test]
fn kernels_outlive_compiled_and_run_on_many_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Kernel>();
    assert_send_sync::<super::Compiled>();
    assert_send_sync::<JitError>();

    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let tangent = fixture.arena.intern(Node::Call(Func::Tan, Box::new([leaves[0]])));
    let outputs = [tangent];
    let spec = fixture.spec("tan", &outputs);
    let kernel = compile(&fixture.arena, &[spec]).expect("compiles").kernel(0).clone();
    std::thread::scope(|scope| {
        for t in 0..4 {
            let (kernel, arena, spec) = (&kernel, &fixture.arena, &spec);
            scope.spawn(move || {
                for i in 0..1000 {
                    let x = (t * 1000 + i) as f64 * 1e-3;
                    check_point(arena, kernel, spec, &[x, 0.0, 0.0], &[0.0, 0.0]);
                }
            });
        }
    });
}

// ---------------------------------------------------------------------------
// Code generation details.

#[test]
fn host_symbols_come_from_the_function_table() {
    let names: Vec<String> = HostFunction::all().map(HostFunction::symbol_name).collect();
    assert_eq!(names.len(), HostFunction::COUNT);
    for (i, host) in HostFunction::all().enumerate() {
        assert_eq!(host.index(), i);
    }
    for (row, name) in FUNCTIONS.iter().zip(&names) {
        assert_eq!(*name, format!("mech_{}", row.name));
    }
    assert_eq!(names[FUNCTIONS.len()..], [func::POW_SYMBOL, func::SINCOS_SYMBOL]);
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "host symbols must be distinct: {names:?}");
}

#[test]
fn shared_calls_are_emitted_once() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    // sin(x0) is used by three parents and one output, x0^(1/3) by two.
    let sine = fixture.arena.intern(Node::Call(Func::Sin, Box::new([leaves[0]])));
    let third = fixture.num(Number::ratio(1, 3));
    let root = fixture.arena.intern(Node::Pow([leaves[0], third]));
    let square = fixture.arena.intern(Node::Mul(Box::new([sine, sine])));
    let sum = fixture.arena.intern(Node::Add(Box::new([sine, square, root])));
    let product = fixture.arena.intern(Node::Mul(Box::new([sine, root, leaves[1]])));
    let outputs = [sum, product, sine];
    let spec = fixture.spec("shared", &outputs);
    let plan = KernelPlan::new(&fixture.arena, &spec).expect("bound");
    let mut jit = Jit::new().expect("host supported");
    jit.define_kernel(&spec, &plan).expect("compiles");
    assert_eq!(jit.call_sites(), [2], "one call of mech_sincos, one of mech_pow");
}

#[test]
fn sine_and_cosine_of_one_argument_are_one_call() {
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let sine = fixture.arena.intern(Node::Call(Func::Sin, Box::new([leaves[0]])));
    let cosine = fixture.arena.intern(Node::Call(Func::Cos, Box::new([leaves[0]])));
    let other = fixture.arena.intern(Node::Call(Func::Cos, Box::new([leaves[1]])));
    let product = fixture.arena.intern(Node::Mul(Box::new([sine, cosine, other])));
    let outputs = [product, sine, cosine];
    let spec = fixture.spec("sincos", &outputs);
    let plan = KernelPlan::new(&fixture.arena, &spec).expect("bound");
    let mut jit = Jit::new().expect("host supported");
    jit.define_kernel(&spec, &plan).expect("compiles");
    assert_eq!(jit.call_sites(), [2], "mech_sincos of x0 and of x1");
    let compiled = compile(&fixture.arena, &[spec]).expect("compiles");
    for x in [0.0, 0.5, -2.0, 1e10, f64::NAN] {
        check_point(&fixture.arena, compiled.kernel(0), &spec, &[x, 0.25 - x, 0.0], &[0.0, 0.0]);
    }
}

// ---------------------------------------------------------------------------
// Split kernels and values through scratch.

/// Layouts that send values through every path: parts of a few operations
/// (most values cross a part), and registers only for the very next
/// operation, or never.
fn stressful_tunings() -> [Tuning; 4] {
    [
        Tuning { max_part_ops: 1, register_window: 0 },
        Tuning { max_part_ops: 7, register_window: 2 },
        Tuning { max_part_ops: 50, register_window: 0 },
        Tuning { max_part_ops: usize::MAX, register_window: 0 },
    ]
}

/// Compiles `specs` with every stressful tuning and checks each kernel
/// against the evaluator at `points` random inputs; returns how many
/// kernels were split.
fn check_tunings(fixture: &Fixture, specs: &[KernelSpec<'_>], rng: &mut Rng, points: usize) -> usize {
    let mut split = 0;
    for tuning in stressful_tunings() {
        let compiled: Compiled = compile_tuned(&fixture.arena, specs, tuning).expect("compiles");
        for (kernel, spec) in compiled.kernels().iter().zip(specs) {
            split += usize::from(kernel.n_parts() > 1);
            for _ in 0..points {
                let vars: Vec<f64> = (0..3).map(|_| random_input(rng)).collect();
                let params: Vec<f64> = (0..2).map(|_| random_input(rng)).collect();
                check_point(&fixture.arena, kernel, spec, &vars, &params);
            }
        }
    }
    split
}

#[test]
fn random_dags_split_and_spilled_jit_vs_eval() {
    let mut rng = Rng(0x5eed_0002);
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let mut all_outputs = Vec::new();
    for _ in 0..12 {
        let n_nodes = 40 + rng.below(60);
        let pool = random_dag(&mut rng, &mut fixture.arena, &leaves, n_nodes);
        let mut outputs: Vec<ExprId> = pool[pool.len() - 4..].to_vec();
        outputs.extend((0..6).map(|_| rng.pick(&pool)));
        all_outputs.push(outputs);
    }
    let names: Vec<String> = (0..all_outputs.len()).map(|i| format!("random_{i}")).collect();
    let specs: Vec<KernelSpec<'_>> =
        names.iter().zip(&all_outputs).map(|(name, outputs)| fixture.spec(name, outputs)).collect();
    let split = check_tunings(&fixture, &specs, &mut rng, 30);
    assert!(split >= 2 * specs.len(), "only {split} kernels were split");
}

#[test]
fn a_large_kernel_split_into_parts_matches() {
    let mut rng = Rng(0x0001_a29f);
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let pool = tame_dag(&mut rng, &mut fixture.arena, &leaves, 4000);
    let mut outputs: Vec<ExprId> = pool[pool.len() - 50..].to_vec();
    outputs.extend((0..100).map(|_| rng.pick(&pool)));
    let spec = fixture.spec("large", &outputs);
    let whole = compile_with(&fixture.arena, &[spec], &CompileOptions { max_part_ops: usize::MAX }).expect("whole");
    let split = compile_with(&fixture.arena, &[spec], &CompileOptions { max_part_ops: 300 }).expect("split");
    assert_eq!(whole.kernel(0).n_parts(), 1);
    assert!(split.kernel(0).n_parts() > 5, "{} parts", split.kernel(0).n_parts());
    for _ in 0..5 {
        let vars: Vec<f64> = (0..3).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let params: Vec<f64> = (0..2).map(|_| rng.uniform(-2.0, 2.0)).collect();
        check_point(&fixture.arena, whole.kernel(0), &spec, &vars, &params);
        check_point(&fixture.arena, split.kernel(0), &spec, &vars, &params);
    }
}

#[test]
fn every_node_kind_split_and_spilled_jit_vs_eval() {
    // Every function, every kind of exponent, and the rewrites of the tape
    // (negated products, sums of negations, −p + b), under every layout.
    let mut rng = Rng(0x5eed_0003);
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let minus_one = fixture.num(Number::int(-1));
    let mut outputs = Vec::new();
    for row in FUNCTIONS {
        outputs.push(fixture.arena.intern(Node::Call(row.func, leaves[..row.arity()].into())));
    }
    for exponent in exponents() {
        let exponent = fixture.num(exponent);
        outputs.push(fixture.arena.intern(Node::Pow([leaves[1], exponent])));
    }
    let product = fixture.arena.intern(Node::Mul(Box::new([leaves[0], leaves[3]])));
    let negated = fixture.arena.intern(Node::Mul(Box::new([minus_one, leaves[0], leaves[3]])));
    let negated_single = fixture.arena.intern(Node::Mul(Box::new([minus_one, leaves[2]])));
    let double = fixture.arena.intern(Node::Mul(Box::new([minus_one, negated_single])));
    outputs.push(fixture.arena.intern(Node::Add(Box::new([negated, leaves[1]]))));
    outputs.push(fixture.arena.intern(Node::Add(Box::new([negated, negated_single, product]))));
    outputs.push(fixture.arena.intern(Node::Add(Box::new([leaves[4], negated, negated_single]))));
    outputs.extend([negated, negated_single, double, product]);
    let spec = fixture.spec("kinds", &outputs);
    check_tunings(&fixture, &[spec], &mut rng, 400);
}

// ---------------------------------------------------------------------------
// Compiled Taylor expansions.

/// Orders 1 to p − 1 of a series tape, compiled, give the interpreter's
/// bits: every op kind (every function, powers of every plan, sums, scales)
/// in random DAGs, with derivative rows that feed the outputs back into the
/// variables as `method taylor` does.
#[test]
fn series_jit_vs_interpreter() {
    use crate::symbolic::series::{DerivativeRow, SeriesOutput, SeriesTape};
    let mut rng = Rng(0x5eed_7a10);
    let mut fixture = Fixture::new();
    let leaves = fixture.symbol_leaves();
    let [x, y, t] = [leaves[0], leaves[1], leaves[2]];
    let a = &mut fixture.arena;
    let shifted = {
        let two = a.int(2);
        a.add(&[x, two])
    };
    let mut exprs = vec![
        a.call(Func::Exp, &[x]),
        a.call(Func::Log, &[shifted]),
        a.sqrt(shifted),
        a.powi(shifted, -3),
        {
            let e = a.num(Number::Float(0.37));
            a.pow(shifted, e)
        },
        a.pow(shifted, y),
        a.call(Func::Tan, &[y]),
        a.call(Func::Sinh, &[t]),
        a.call(Func::Cosh, &[x]),
        a.call(Func::Tanh, &[y]),
        {
            let half = a.num(Number::ratio(1, 3));
            let small = a.mul(&[half, x]);
            a.call(Func::Asin, &[small])
        },
        {
            let half = a.num(Number::ratio(1, 4));
            let small = a.mul(&[half, y]);
            a.call(Func::Acos, &[small])
        },
        a.call(Func::Abs, &[x]),
        a.call(Func::Sign, &[y]),
        a.call(Func::Min, &[x, y]),
        a.call(Func::Max, &[x, t]),
        a.call(Func::Atan2, &[y, shifted]),
    ];
    for _ in 0..4 {
        let pool = tame_dag(&mut rng, a, &leaves, 30);
        exprs.extend(&pool[pool.len() - 3..]);
    }
    let params = [0.7, -1.3];
    let constant = |s| fixture.params.iter().position(|&p| p == s).map(|i| params[i]);
    let mut tape = SeriesTape::new(&fixture.arena, &exprs, &fixture.vars, &constant).expect("tape");
    let order = 17;
    // x' = 0.3 e₀ − e₁ + …, y' = Σ of every output / 10, t' = 1.
    let outputs: Vec<SeriesOutput> = (0..exprs.len()).map(|i| tape.output(i)).collect();
    let rows = vec![
        DerivativeRow { var: 0, terms: outputs.iter().enumerate().map(|(i, &o)| (0.3 - 0.1 * i as f64, o)).collect() },
        DerivativeRow { var: 1, terms: outputs.iter().map(|&o| (0.1, o)).collect() },
        DerivativeRow { var: 2, terms: vec![(1.0, SeriesOutput::Constant(1.0))] },
    ];
    let kernel = super::compile_series(&tape, &rows, order).expect("series compiles");
    for start in [[0.3, -0.4, 0.0], [-0.8, 0.9, 2.5], [1.1, 0.2, -1.0]] {
        tape.set_order(order);
        for (v, &value) in start.iter().enumerate() {
            tape.variable_mut(v)[0] = value;
        }
        tape.compute(0);
        tape.advance(0, &rows);
        let mut compiled = tape.clone();
        for k in 1..order {
            tape.compute(k);
            tape.advance(k, &rows);
        }
        kernel.call(&[], &[], compiled.all_coefficients_mut());
        let (interpreted, jit) = (tape.all_coefficients_mut().to_vec(), compiled.all_coefficients_mut().to_vec());
        let finite = interpreted.iter().filter(|c| c.is_finite()).count();
        assert!(finite * 10 > interpreted.len() * 9, "only {finite} of {} coefficients are finite", interpreted.len());
        for (i, (&e, &j)) in interpreted.iter().zip(&jit).enumerate() {
            assert!(
                same(e, j),
                "start {start:?}, slot {} order {}: interpreter {e:e} vs jit {j:e}",
                i / (order + 1),
                i % (order + 1)
            );
        }
    }
}
