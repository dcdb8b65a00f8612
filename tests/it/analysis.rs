//! Scratch.
use mech::analysis::{CompiledMechanics, SearchOptions, find_equilibria, normal_modes};

fn n_link(n: usize) -> String {
    let mut s = String::from("param m = 1, l = 1, g = 9.81\ncoord ");
    s += &(1..=n).map(|i| format!("theta{i}: angle")).collect::<Vec<_>>().join(", ");
    s += "\n";
    for i in 1..=n {
        if i == 1 {
            s += "let r1 = l*(sin(theta1), -cos(theta1))\n";
        } else {
            s += &format!("let r{i} = r{} + l*(sin(theta{i}), -cos(theta{i}))\n", i - 1);
        }
        s += &format!("particle b{i} mass m at r{i}\n");
    }
    s += "gravity (0, -g)\n";
    s
}

#[test]
fn scratch_timing() {
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        let sys = super::support::derive(&n_link(10));
        let t1 = t0.elapsed();
        let params = sys.model.parameter_values(&Default::default());
        let mut c = CompiledMechanics::compile(&sys, params, vec![1.0; 10]).unwrap();
        let t2 = t0.elapsed();
        let set = find_equilibria(&mut c, &SearchOptions::default()).unwrap();
        let t3 = t0.elapsed();
        let q = set.first_stable().unwrap().q.clone();
        let modes = normal_modes(&mut c, &q).unwrap();
        let t4 = t0.elapsed();
        println!("derive {:?} compile {:?} search {:?} modes {:?} n={} w={:?}", t1, t2 - t1, t3 - t2, t4 - t3, set.points.len(), modes.modes[0].omega);
    }
}

#[test]
fn scratch_jit() {
    use mech::symbolic::ExprArena;
    let mut a = ExprArena::new();
    let x = a.symbol("x");
    let xe = a.sym(x);
    let one = a.one();
    let e = a.add2(xe, one);
    let s = a.call(mech::symbolic::Func::Sin, &[e]);
    for _ in 0..5 {
        let t0 = std::time::Instant::now();
        let c = mech::jit::compile(&a, &[mech::jit::KernelSpec { name: "k", vars: &[x], params: &[], outputs: &[s] }]).unwrap();
        println!("trivial jit {:?} {}", t0.elapsed(), c.len());
    }
}
