//! The order in which a tape is computed, where each value lives, and how
//! a large kernel is split into parts.
//!
//! Register allocation is what makes Cranelift slow on kernels of tens of
//! thousands of operations, and it is slow when many values are live at
//! once, above all across calls (every `f64` register is caller-saved).
//! So the schedule keeps the allocator's problem small and local:
//!
//! - **Calls first.** Every host call comes before the arithmetic, so no
//!   value of the arithmetic is live across a call.
//! - **Depth first.** The arithmetic is ordered depth first from the
//!   outputs, operands in order, so a left fold `((a + b) + c) + …` computes
//!   each term just before it is added and a sum of a hundred terms keeps
//!   one partial sum live, not a hundred terms.
//! - **Memory for long lives.** Inputs and constants are re-read at every
//!   use (a load or a constant-pool operand that x86 folds into the
//!   instruction), sines and cosines are written by their call into a
//!   scratch buffer and read from there, and a value used more than
//!   [`Tuning::register_window`] operations after it is computed is stored
//!   to scratch once and read back by its late uses. Values in registers
//!   therefore live a few operations at most.
//! - **Parts.** The order is cut into parts of at most
//!   [`Tuning::max_part_ops`] operations, each compiled as its own function
//!   (one problem per part for the allocator, and parts can be compiled on
//!   several threads). A value used in a later part than its own goes
//!   through scratch as well.
//!
//! Scratch slots are reused once the value in them is dead, so the buffer
//! (in the kernel's stack frame) stays far smaller than the tape.

use std::ops::Range;

use super::tape::{Op, Tape, Val};

/// Knobs of the schedule. The defaults suit every kernel; tests shrink them
/// to exercise splitting and scratch traffic on small kernels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Tuning {
    /// The most operations in one part.
    pub(super) max_part_ops: usize,
    /// A use at most this many operations after its value's definition (in
    /// the same part) reads the register; later uses read scratch.
    pub(super) register_window: usize,
}

impl Default for Tuning {
    fn default() -> Tuning {
        Tuning { max_part_ops: 3000, register_window: 24 }
    }
}

/// Where the value of one operation is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Home {
    /// Computed again at every use: an input, a constant, or a half of a
    /// sine–cosine pair (read from the pair's slots).
    Remat,
    /// In a register only: every use is in the value's part and within the
    /// register window.
    Register,
    /// In a register, and stored to scratch slot `n` for the late uses.
    Scratch(usize),
    /// A sine–cosine pair written by its call to scratch slots `n`
    /// (the sine) and `n + 1` (the cosine).
    Pair(usize),
}

/// The schedule of one tape.
pub(super) struct Schedule {
    /// The operations computed in order (every operation but the
    /// [`Home::Remat`] ones), each once.
    pub(super) order: Vec<Val>,
    /// The parts, as ranges of `order`.
    pub(super) parts: Vec<Range<usize>>,
    /// Where each value lives, by [`Val::index`].
    pub(super) homes: Vec<Home>,
    /// The position of each computed value in `order`, by [`Val::index`]
    /// (`usize::MAX` for the others).
    pub(super) position: Vec<usize>,
    /// Number of `f64` slots of scratch the kernel needs.
    pub(super) scratch_slots: usize,
    /// The register window the homes were decided with.
    pub(super) register_window: usize,
}

/// A position that is never reached.
const NOWHERE: usize = usize::MAX;

impl Schedule {
    /// Orders `tape` and decides where its values live.
    pub(super) fn new(tape: &Tape, tuning: Tuning) -> Schedule {
        let n = tape.ops.len();
        let remat = |op: &Op| matches!(op, Op::Input(_) | Op::Const(_) | Op::Sin(_) | Op::Cos(_));

        // Order: the calls (with what their arguments need), then the
        // outputs, each depth first.
        let mut order = Vec::with_capacity(n);
        let mut seen = vec![false; n];
        let mut stack: Vec<(Val, usize)> = Vec::new();
        let calls = tape.ops.iter().enumerate().filter(|(_, op)| op.is_call()).map(|(i, _)| Val::new(i));
        let roots: Vec<Val> = calls.chain(tape.outputs.iter().copied()).collect();
        for root in roots {
            if seen[root.index()] {
                continue;
            }
            seen[root.index()] = true;
            stack.push((root, 0));
            while let Some((v, next)) = stack.last_mut() {
                let op = tape.op(*v);
                if let Some(operand) = op.operands().nth(*next) {
                    *next += 1;
                    if !seen[operand.index()] {
                        seen[operand.index()] = true;
                        stack.push((operand, 0));
                    }
                } else {
                    if !remat(&op) {
                        order.push(*v);
                    }
                    stack.pop();
                }
            }
        }

        let mut position = vec![NOWHERE; n];
        for (p, v) in order.iter().enumerate() {
            position[v.index()] = p;
        }
        let max_part_ops = tuning.max_part_ops.max(1);
        let parts: Vec<Range<usize>> = (0..order.len().div_ceil(max_part_ops))
            .map(|k| k * max_part_ops..((k + 1) * max_part_ops).min(order.len()))
            .collect();
        let part_of = |p: usize| p / max_part_ops;

        // The last use of every value, and whether some use needs scratch.
        // The halves of a pair count as uses of the pair where they are used.
        let mut last_use = vec![NOWHERE; n];
        let mut needs_scratch = vec![false; n];
        for (p, &v) in order.iter().enumerate() {
            for operand in tape.op(v).operands() {
                let used = match tape.op(operand) {
                    Op::Sin(pair) | Op::Cos(pair) => pair,
                    _ => operand,
                };
                let defined = position[used.index()];
                if defined == NOWHERE {
                    continue;
                }
                last_use[used.index()] = match last_use[used.index()] {
                    NOWHERE => p,
                    last => last.max(p),
                };
                if part_of(defined) != part_of(p) || p - defined > tuning.register_window {
                    needs_scratch[used.index()] = true;
                }
            }
        }

        // Homes and scratch slots: pairs first, each with two slots of its
        // own; then the single values, whose slots are reused once dead.
        let mut homes: Vec<Home> =
            tape.ops.iter().map(|op| if remat(op) { Home::Remat } else { Home::Register }).collect();
        let mut n_pair_slots = 0;
        for &v in &order {
            if matches!(tape.op(v), Op::SinCos(_)) {
                homes[v.index()] = Home::Pair(n_pair_slots);
                n_pair_slots += 2;
            }
        }
        let mut releases: Vec<Vec<usize>> = vec![Vec::new(); order.len()];
        let mut free: Vec<usize> = Vec::new();
        let mut n_slots = n_pair_slots;
        for (p, &v) in order.iter().enumerate() {
            if needs_scratch[v.index()] && homes[v.index()] == Home::Register {
                let slot = free.pop().unwrap_or_else(|| {
                    n_slots += 1;
                    n_slots - 1
                });
                homes[v.index()] = Home::Scratch(slot);
                releases[last_use[v.index()]].push(slot);
            }
            free.append(&mut releases[p]);
        }
        Schedule { order, parts, homes, position, scratch_slots: n_slots, register_window: tuning.register_window }
    }

    /// Where `v` lives.
    pub(super) fn home(&self, v: Val) -> Home {
        self.homes[v.index()]
    }
}
