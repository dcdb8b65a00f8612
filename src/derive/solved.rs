//! The accelerations solved symbolically from M q'' = F for one or two
//! coordinates, by Cramer's rule: for printing only (the integrators never
//! invert M symbolically), in a scratch arena over the system's.

use crate::symbolic::{ExprArena, ExprId};

use super::System;

/// q'' = M⁻¹F for an unconstrained system of one or two coordinates, in
/// `arena` (a scratch over the system's); `None` for more coordinates or
/// with constraints.
pub fn solved_accelerations(system: &System, arena: &mut ExprArena) -> Option<Vec<ExprId>> {
    if !system.constraints.is_empty() {
        return None;
    }
    let (m, f) = (&system.mass_matrix, &system.forcing);
    match system.n_coords() {
        1 => {
            let a = arena.div(f[0], m[0]);
            Some(vec![arena.simplify(a)])
        }
        2 => {
            let p = arena.mul2(m[0], m[3]);
            let q = arena.mul2(m[1], m[2]);
            let det = arena.sub(p, q);
            let det = arena.expand(det);
            let det = arena.factor_terms(det);
            let a1 = arena.mul2(f[0], m[3]);
            let b1 = arena.mul2(m[1], f[1]);
            let n1 = arena.sub(a1, b1);
            let a2 = arena.mul2(m[0], f[1]);
            let b2 = arena.mul2(m[2], f[0]);
            let n2 = arena.sub(a2, b2);
            let n1 = arena.expand(n1);
            let n2 = arena.expand(n2);
            let (n1, n2) = (arena.factor_terms(n1), arena.factor_terms(n2));
            Some(vec![arena.div(n1, det), arena.div(n2, det)])
        }
        _ => None,
    }
}
