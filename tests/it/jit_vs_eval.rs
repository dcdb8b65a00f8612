//! The JIT against the reference evaluator: for every `examples/*.mech`
//! model and a few inline ones, the kernels `simulate` runs (M and F fused
//! in one, and h) give the same bits as `symbolic::eval` of the expressions
//! they were compiled from, at thousands of random states and parameter
//! values. One test per kernel kind, so a failure names the kernel, and
//! one for M and F split into many parts. Models whose forces use a
//! multiplier (friction μ|N|) read it after the state, and their ∂F/∂λ
//! kernel is compared too.
//!
//! Bit-exact is the contract (`jit` module docs): both walk the same DAG
//! in the same order, fold sums and products left to right, expand integer
//! powers the same way and call the same `extern "C"` functions, and
//! Cranelift neither reassociates nor fuses multiply-adds. Only NaN
//! payloads may differ, so two NaNs count as equal.

use std::collections::HashMap;
use std::sync::OnceLock;

use mech::derive::System;
use mech::jit::{CompileOptions, KernelSpec, compile_with};
use mech::simulation::CompiledSystem;
use mech::symbolic::identity::Rng;
use mech::symbolic::{ExprId, SymbolId};

use super::support::{chain_source, compile, eval_many};

/// Random states per model and kernel.
const STATES: usize = 2000;

/// The most operations in one part of [`split_dynamics_jit_vs_eval`]'s
/// kernels: small enough that every model's M and F is split.
const SPLIT_PART_OPS: usize = 2;

/// Models beyond the examples, chosen for what they exercise.
const INLINE: &[(&str, &str)] = &[
    (
        // Two coordinates, 3-D, a singular point of the coordinates at θ = 0.
        "spherical pendulum",
        "param m = 1, l = 1.5, g = 9.81\ncoord theta, phi: angle\n\
         particle bob mass m at l*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))\n\
         gravity (0, 0, -g)\ninit theta = 1, phi' = 1\n",
    ),
    (
        // A Lagrangian linear in the velocities: gyroscopic terms in F.
        "charged particle in crossed fields",
        "param m = 2, e = 1.5, B = 0.7, E = 0.3\ncoord x, y\n\
         L = 1/2*m*(x'^2 + y'^2) + e*B/2*(x*y' - y*x') + e*E*x\n",
    ),
    (
        // A prescribed rotation: t appears in the positions.
        "bead on a rotating hoop",
        "param m = 1, R = 0.5, omega = 4, g = 9.81\ncoord theta: angle\nlet phi = omega*t\n\
         particle bead mass m at R*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))\n\
         gravity (0, 0, -g)\ninit theta = 0.3\n",
    ),
    (
        // Friction at the end of a rod that uses the contact force (Painlevé's rod):
        // F depends on the multiplier through |ground| and sign.
        "rod sliding on its end",
        "param m = 1, l = 1, g = 9.81, mu = 0.5\ncoord x, y, theta\n\
         body rod mass m at (x, y) inertia m*l^2/3 angle theta\ngravity (0, -g)\n\
         let a = (x - l*cos(theta), y - l*sin(theta))\nconstraint ground: y = l*sin(theta)\n\
         force at a (-mu*|ground|*sign(a.x') + min(0.1*x, max(x', -1)), 0)\ninit theta = 1\n",
    ),
    (
        // Dissipation and an explicitly time-dependent generalized force.
        "damped driven oscillator",
        "param m = 1, k = 4, b = 0.3, F0 = 0.5, w = 1.3\ncoord x\nT = 1/2*m*x'^2\nV = 1/2*k*x^2\n\
         dissipation 1/2*b*x'^2\nforce on x F0*cos(w*t)\ninit x = 1\n",
    ),
];

/// One model, derived and compiled as `simulate` compiles it.
struct Case {
    name: String,
    system: System,
    compiled: CompiledSystem,
}

fn load(name: &str, source: String) -> Case {
    let (system, compiled) = compile(name, &source);
    Case { name: name.to_string(), system, compiled }
}

/// Every example, the inline models and a three-link chain, compiled once
/// for all three tests.
fn cases() -> &'static [Case] {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .expect("examples/")
            .map(|entry| entry.expect("an entry").path())
            .filter(|path| path.extension().is_some_and(|ext| ext == "mech"))
            .collect();
        files.sort();
        assert!(!files.is_empty(), "no examples found");
        let mut cases: Vec<Case> = files
            .iter()
            .map(|path| load(&path.display().to_string(), std::fs::read_to_string(path).expect("readable")))
            .collect();
        cases.extend(INLINE.iter().map(|(name, src)| load(name, src.to_string())));
        cases.push(load("three-link chain", chain_source(3)));
        cases
    })
}

/// A random state: `vars = [t, q.., q'..]` and parameters around the
/// model's values.
fn random_inputs(case: &Case, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let n = case.compiled.n;
    let mut vars = vec![rng.uniform(0.0, 3.0)];
    vars.extend((0..2 * n).map(|_| rng.uniform(-2.0, 2.0)));
    // Forces that use multipliers (friction μ|N|) read them after the state.
    vars.extend(case.compiled.exprs.multipliers.iter().map(|_| rng.uniform(-20.0, 20.0)));
    let params = case
        .compiled
        .params
        .iter()
        .map(|&p| if p == 0.0 { rng.uniform(-1.0, 1.0) } else { p * rng.uniform(0.5, 1.5) })
        .collect();
    (vars, params)
}

/// `symbolic::eval` of `roots` at the state a kernel is called with.
fn evaluate(case: &Case, roots: &[ExprId], vars: &[f64], params: &[f64]) -> Vec<f64> {
    let exprs = &case.compiled.exprs;
    let values: HashMap<SymbolId, f64> = exprs
        .vars
        .iter()
        .chain(&exprs.multipliers)
        .copied()
        .zip(vars.iter().copied())
        .chain(exprs.params.iter().copied().zip(params.iter().copied()))
        .collect();
    eval_many(&case.compiled.exprs.arena, roots, &values)
}

fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Which kernel outputs a test compares.
#[derive(Clone, Copy, Debug)]
enum KernelKind {
    MassMatrix,
    Forcing,
    Energy,
    ForceJacobian,
}

impl KernelKind {
    /// The kernel's outputs at one state (the slice of the fused kernel
    /// this kind covers).
    fn jit(self, compiled: &CompiledSystem, vars: &[f64], params: &[f64]) -> Vec<f64> {
        let n = compiled.n;
        match self {
            KernelKind::MassMatrix | KernelKind::Forcing => {
                let mut out = vec![0.0; n * n + n];
                compiled.dynamics.call(vars, params, &mut out);
                match self {
                    KernelKind::MassMatrix => out[..n * n].to_vec(),
                    _ => out[n * n..].to_vec(),
                }
            }
            KernelKind::Energy => {
                let mut out = [0.0];
                compiled.energy.call(&vars[..1 + 2 * n], params, &mut out);
                out.to_vec()
            }
            KernelKind::ForceJacobian => match &compiled.coupling {
                Some(coupling) => {
                    let mut out = vec![0.0; coupling.jacobian.n_outputs()];
                    coupling.jacobian.call(vars, params, &mut out);
                    out
                }
                None => Vec::new(),
            },
        }
    }

    /// The expressions compiled, and the derived ones they stand for.
    fn exprs(self, case: &Case) -> (Vec<ExprId>, Vec<ExprId>) {
        let exprs = &case.compiled.exprs;
        match self {
            KernelKind::MassMatrix => (exprs.mass.clone(), case.system.mass_matrix.clone()),
            KernelKind::Forcing => (exprs.forcing.clone(), case.system.forcing.clone()),
            KernelKind::Energy => (vec![exprs.energy], vec![case.system.energy]),
            // Compiled from the expanded F: checked against the evaluator only.
            KernelKind::ForceJacobian => (exprs.force_jacobian.clone(), exprs.force_jacobian.clone()),
        }
    }
}

fn check(kind: KernelKind) {
    let mut rng = Rng::new(0x5eed_0003);
    for case in cases() {
        let (compiled_exprs, derived_exprs) = kind.exprs(case);
        let mut finite = 0usize;
        let mut total = 0usize;
        for _ in 0..STATES {
            let (vars, params) = random_inputs(case, &mut rng);
            let jit = kind.jit(&case.compiled, &vars, &params);
            let eval = evaluate(case, &compiled_exprs, &vars, &params);
            let derived = evaluate(case, &derived_exprs, &vars, &params);
            for (i, ((&j, &e), &d)) in jit.iter().zip(&eval).zip(&derived).enumerate() {
                assert!(
                    same_bits(j, e),
                    "{kind:?} of {}, output {i}: JIT {j:e} ≠ evaluator {e:e} at vars {vars:?}, params {params:?}",
                    case.name
                );
                // What is compiled equals what was derived (the simplifier
                // only rewrites), to rounding.
                assert!(
                    (e - d).abs() <= 1e-9 * (1.0 + d.abs()) || (e.is_nan() && d.is_nan()),
                    "{kind:?} of {}, output {i}: compiled {e:e} vs derived {d:e}",
                    case.name
                );
                finite += usize::from(j.is_finite());
                total += 1;
            }
        }
        assert!(finite * 10 >= total * 9, "{kind:?} of {}: only {finite} of {total} outputs finite", case.name);
    }
}

#[test]
fn mass_matrix_jit_vs_eval() {
    check(KernelKind::MassMatrix);
}

#[test]
fn forcing_jit_vs_eval() {
    check(KernelKind::Forcing);
}

#[test]
fn energy_jit_vs_eval() {
    check(KernelKind::Energy);
}

#[test]
fn force_jacobian_jit_vs_eval() {
    assert!(cases().iter().any(|c| c.compiled.coupling.is_some()), "a model with friction μ|N| is among the cases");
    check(KernelKind::ForceJacobian);
}

/// M and F of every model compiled as a kernel split into many parts (each
/// a function of its own, with values crossing parts through scratch) give
/// the same bits as the kernel `simulate` runs and as the evaluator.
#[test]
fn split_dynamics_jit_vs_eval() {
    let mut rng = Rng::new(0x5eed_0004);
    let mut n_split = 0;
    for case in cases() {
        let exprs = &case.compiled.exprs;
        let mut outputs = exprs.mass.clone();
        outputs.extend(&exprs.forcing);
        let vars: Vec<SymbolId> = exprs.vars.iter().chain(&exprs.multipliers).copied().collect();
        let spec = KernelSpec { name: "dynamics", vars: &vars, params: &exprs.params, outputs: &outputs };
        let options = CompileOptions { max_part_ops: SPLIT_PART_OPS };
        let split = compile_with(&exprs.arena, &[spec], &options)
            .unwrap_or_else(|e| panic!("{}: split kernel: {e}", case.name));
        let kernel = split.kernel(0);
        n_split += usize::from(kernel.n_parts() > 1);
        for _ in 0..STATES / 4 {
            let (vars, params) = random_inputs(case, &mut rng);
            let mut parts = vec![0.0; outputs.len()];
            kernel.call(&vars, &params, &mut parts);
            let mut whole = vec![0.0; outputs.len()];
            case.compiled.dynamics.call(&vars, &params, &mut whole);
            let eval = evaluate(case, &outputs, &vars, &params);
            for (i, ((&p, &w), &e)) in parts.iter().zip(&whole).zip(&eval).enumerate() {
                assert!(
                    same_bits(p, w) && same_bits(p, e),
                    "{}, output {i} of {} parts: split {p:e}, whole {w:e}, evaluator {e:e} at vars {vars:?}",
                    case.name,
                    kernel.n_parts()
                );
            }
        }
    }
    assert!(n_split * 4 >= cases().len() * 3, "only {n_split} of {} kernels were split", cases().len());
}
