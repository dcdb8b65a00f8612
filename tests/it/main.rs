//! The one integration-test binary (one link instead of many on a 2-core
//! machine). Each module tests one boundary; `support` is the single place
//! the library's API is called from.

mod analysis;
mod bodies;
mod chaos;
mod cli;
mod constrained_analysis;
mod constraints;
mod derive;
mod diagnostics;
mod docs;
mod domains;
mod events;
mod examples;
mod frames;
mod friction;
mod hamiltonian;
mod inertia;
mod jit_vs_eval;
mod linearize;
mod overlay;
mod plot;
mod quaternion;
mod queries;
mod repl;
mod robustness;
mod simulate;
mod stdlib;
mod sticking;
mod support;
mod sweep;
mod taylor;
mod tidy;
mod units;
mod variations;
