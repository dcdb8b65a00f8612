//! How fast the REPL answers after a statement: a 5-link pendulum is
//! loaded, then one statement (which re-derives the model) and `eom` are
//! typed, as in `param g = 9.81` followed by `eom`. The target is well
//! under 50 ms per pair (issue 6).

use criterion::{Criterion, criterion_group, criterion_main};
use mech::session::{Mode, Session};

/// A chain of `n` equal pendulums hung one from another.
fn chain(n: usize) -> String {
    let mut src = String::from("param m = 1, l = 1, g = 9.81\n");
    let coords: Vec<String> = (1..=n).map(|i| format!("th{i}: angle")).collect();
    src += &format!("coord {}\n", coords.join(", "));
    for i in 1..=n {
        let link = format!("l*(sin(th{i}), -cos(th{i}))");
        let r = if i == 1 { link } else { format!("r{} + {link}", i - 1) };
        src += &format!("let r{i} = {r}\nparticle b{i} mass m at r{i}\n");
    }
    src + "gravity (0, -g)\n"
}

/// Runs one line; panics on an error (the bench's input is fixed).
fn line(session: &mut Session, n: &mut usize, text: &str) {
    *n += 1;
    let id = session.add_source(format!("<repl:{n}>"), text);
    session.run_source(id, &mut |_, report| drop(report)).expect("the line runs");
}

fn statement_then_eom(c: &mut Criterion) {
    let mut session = Session::new(Mode::Interactive);
    let mut n = 0;
    line(&mut session, &mut n, &chain(5));
    c.bench_function("5-link pendulum: a statement (re-derive)", |b| {
        b.iter(|| line(&mut session, &mut n, "param g = 9.81"))
    });
    c.bench_function("5-link pendulum: eom", |b| b.iter(|| line(&mut session, &mut n, "eom")));
    c.bench_function("5-link pendulum: a statement, then eom", |b| {
        b.iter(|| {
            line(&mut session, &mut n, "param g = 9.81");
            line(&mut session, &mut n, "eom");
        })
    });
}

criterion_group!(benches, statement_then_eom);
criterion_main!(benches);
