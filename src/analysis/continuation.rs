//! Continuation of equilibria along a parameter: the branches through the
//! equilibria found at each value of a sweep, and the bifurcations between
//! them, located by bisection.
//!
//! # Branches
//! The equilibria of consecutive values are linked by natural-parameter
//! continuation with step control: each point of a branch is carried to
//! the next value in steps predicted by the branch's tangent and corrected
//! by Newton's method (shorter steps where the branch is steep, halved when
//! Newton fails), and is linked to the equilibrium found there within
//! [`LINK_TOLERANCE`] (in coordinate scales, angles modulo 2π). Each
//! equilibrium takes at most one branch (the one that moved least); an equilibrium
//! that no branch reaches starts a branch, and a branch that reaches none
//! ends.
//!
//! # Bifurcations
//! Between two linked points the test functions are compared:
//! - the sign of det K / det M (the product of the eigenvalues of the
//!   linearized first-order system's K a = λ M a, on the allowed directions):
//!   it changes when a real eigenvalue crosses zero. The crossing is located
//!   by bisection on that sign, each trial point corrected by Newton, to
//!   [`BISECTION_TOLERANCE`] (relative to max(1, |p|)). Its kind follows from
//!   the branches born or ended in the same interval: two (a symmetric pair)
//!   make a **pitchfork**, one born and one ended, or another branch crossing
//!   at the same point, a **transcritical** exchange;
//! - whether a complex pair has a positive real part: a pair crossing the
//!   imaginary axis away from zero is a **Hopf** bifurcation (in a damped
//!   system; in a gyroscopic one, a Krein collision), located by bisection
//!   on that predicate;
//! - the stability class, for any other change (kind **stability change**).
//!
//! A branch that ends between two values (or is born between them) with no
//! zero crossing to account for it is followed from its end by
//! pseudo-arclength continuation (`arclength.rs`): where it turns back in
//! the parameter it meets a **fold** (saddle-node), located where dp/ds
//! changes sign, and the path round it comes back to the other half — the
//! branch ending (or born) in the same interval that it reaches, or, when
//! no search found that half, the path's own point. Where the path cannot be
//! followed, two such ends are paired by distance and the fold located by
//! bisection on whether Newton, started from the branch's last point, still
//! finds an equilibrium.

use nalgebra::DMatrix;

use super::arclength::{NoTurn, round_fold};
use super::equilibria::{DEGENERATE_TOLERANCE, Equilibrium, StaticForcing};
use super::stability::{CLEANUP_TOLERANCE, Stability, analyze, linearize};
use super::system::{MechanicalSystem, coordinate_difference, coordinate_scale};
use crate::numeric::newton::{self, NewtonOptions};

/// A family of systems along one parameter p.
pub trait Family {
    /// Runs `f` on the system at parameter value `p`.
    fn at<T>(&mut self, p: f64, f: impl FnOnce(&mut dyn MechanicalSystem) -> T) -> T;
}

/// The equilibria found at one value of the parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct GridValue {
    /// The parameter value.
    pub p: f64,
    /// The equilibria there.
    pub points: Vec<Equilibrium>,
}

/// The branches and bifurcations of a sweep.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Continuation {
    /// The branches, in the order they start (by value, then by the order of the search).
    pub branches: Vec<Branch>,
    /// The bifurcations, in increasing order of the parameter.
    pub bifurcations: Vec<Bifurcation>,
}

/// One branch: equilibria at consecutive values of the grid, linked by continuation.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// Its points, in grid order.
    pub points: Vec<BranchPoint>,
}

/// A point of a branch.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchPoint {
    /// The index of its value in the grid.
    pub grid: usize,
    /// The parameter value.
    pub p: f64,
    /// The equilibrium's index among the grid value's points.
    pub point: usize,
    /// The configuration.
    pub q: Vec<f64>,
    /// Its stability.
    pub stability: Stability,
}

/// What kind of bifurcation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BifurcationKind {
    /// Two branches (a stable and an unstable one, typically) meet and end: a saddle-node.
    Fold,
    /// A real eigenvalue crosses zero on a branch that goes on, and a symmetric pair of branches is born or ends.
    Pitchfork,
    /// A real eigenvalue crosses zero where two branches cross and exchange stability.
    Transcritical,
    /// A complex pair of eigenvalues crosses the imaginary axis.
    Hopf,
    /// The stability class changes in some other way (a degenerate crossing).
    StabilityChange,
}

/// A located bifurcation.
#[derive(Clone, Debug, PartialEq)]
pub struct Bifurcation {
    /// Its kind.
    pub kind: BifurcationKind,
    /// The parameter value, located by bisection.
    pub p: f64,
    /// The configuration there.
    pub q: Vec<f64>,
    /// The branch it was located on (an index into [`Continuation::branches`]).
    pub branch: usize,
    /// The stability of that branch below `p` (for a fold: of the branch, at its end).
    pub below: Stability,
    /// The stability above `p` (for a fold: of the other branch of the pair).
    pub above: Stability,
    /// The other branches taking part (born or ended there, or crossing).
    pub others: Vec<usize>,
}

/// Two continued points are one equilibrium when closer than this (max-norm, in coordinate scales).
pub const LINK_TOLERANCE: f64 = 1e-6;
/// Bisection stops when the bracket is narrower than this times max(1, |p|).
pub const BISECTION_TOLERANCE: f64 = 1e-13;
/// Newton's tolerance on the scaled residual in continuation.
const NEWTON_TOLERANCE: f64 = 1e-13;
/// The largest number of bisection steps.
const MAX_BISECTIONS: usize = 200;
/// A path round a fold comes back to the other half's end when closer than
/// this (in coordinate scales): the two are solved to Newton's tolerance
/// from different starts.
const FOLD_LINK_TOLERANCE: f64 = 1e-6;

/// The branches through the grid's equilibria and their bifurcations (see the module documentation).
pub fn continue_branches<F: Family>(family: &mut F, grid: &[GridValue]) -> Continuation {
    let branches = link(family, grid);
    let mut bifurcations = Vec::new();
    let mut attributed = vec![false; branches.len()];
    for (b, branch) in branches.iter().enumerate() {
        // Points where the linearization is degenerate (a zero eigenvalue:
        // the grid value is on the bifurcation) are stepped over.
        let regular: Vec<(&BranchPoint, Tests)> = branch
            .points
            .iter()
            .filter_map(|p| family.at(p.p, |s| tests_at(s, &p.q)).map(|t| (p, t)))
            .filter(|(p, t)| t.zero != 0 && t.stability != Stability::Marginal && p.stability != Stability::Marginal)
            .collect();
        for pair in regular.windows(2) {
            let (lo, hi) = (&pair[0], &pair[1]);
            if let Some((found, zero)) = locate_crossing(family, b, lo, hi) {
                bifurcations.push((found, (lo.0.grid, hi.0.grid), zero));
            }
        }
    }
    // The births and ends that go with each zero crossing decide its kind.
    for (found, k, zero) in &mut bifurcations {
        if !*zero {
            continue;
        }
        let mut near: Vec<(f64, usize)> = (0..branches.len())
            .filter(|&c| c != found.branch && !attributed[c])
            .filter(|&c| born_in(&branches[c], *k) || ended_in(&branches[c], *k, grid.len()))
            .map(|c| {
                let born = born_in(&branches[c], *k);
                let end = if born { branches[c].points.first() } else { branches[c].points.last() };
                (end.map_or(f64::INFINITY, |e| family.at(e.p, |s| scaled_distance(s, &e.q, &found.q))), c)
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        let born = near.iter().filter(|(_, c)| born_in(&branches[*c], *k)).count();
        let ended = near.len() - born;
        let taken: Vec<usize> = if born >= 2 {
            near.iter().filter(|(_, c)| born_in(&branches[*c], *k)).take(2).map(|(_, c)| *c).collect()
        } else if ended >= 2 {
            near.iter().filter(|(_, c)| !born_in(&branches[*c], *k)).take(2).map(|(_, c)| *c).collect()
        } else if born == 1 && ended == 1 {
            near.iter().map(|(_, c)| *c).collect()
        } else {
            Vec::new()
        };
        found.kind = match taken.len() {
            2 if born >= 2 || ended >= 2 => BifurcationKind::Pitchfork,
            2 => BifurcationKind::Transcritical,
            _ => BifurcationKind::StabilityChange,
        };
        for &c in &taken {
            attributed[c] = true;
        }
        found.others = taken;
    }
    // Two zero crossings at one point on two branches: the branches cross (transcritical).
    let mut merged: Vec<(Bifurcation, (usize, usize))> = Vec::new();
    for (found, k, _) in bifurcations {
        let same = merged.iter_mut().find(|(other, j)| {
            *j == k
                && other.kind == BifurcationKind::StabilityChange
                && found.kind == BifurcationKind::StabilityChange
                && (other.p - found.p).abs() <= 1e-8 * found.p.abs().max(1.0)
        });
        match same {
            Some((other, _)) => {
                other.kind = BifurcationKind::Transcritical;
                other.others.push(found.branch);
            }
            None => merged.push((found, k)),
        }
    }
    let mut bifurcations: Vec<Bifurcation> = merged.into_iter().map(|(b, _)| b).collect();
    bifurcations.extend(folds(family, &branches, &attributed, grid));
    bifurcations.retain(|b| !b.q.is_empty());
    bifurcations.sort_by(|a, b| a.p.total_cmp(&b.p));
    Continuation { branches, bifurcations }
}

/// Whether branch `b` starts in the grid interval (lo, hi]: it was born between values lo and hi.
fn born_in(b: &Branch, (lo, hi): (usize, usize)) -> bool {
    b.points.first().is_some_and(|p| p.grid > lo && p.grid <= hi)
}

/// Whether branch `b` ends in the grid interval [lo, hi), before the last value.
fn ended_in(b: &Branch, (lo, hi): (usize, usize), n_grid: usize) -> bool {
    b.points.last().is_some_and(|p| p.grid >= lo && p.grid < hi && p.grid + 1 < n_grid)
}

/// Links the equilibria of consecutive values into branches.
fn link<F: Family>(family: &mut F, grid: &[GridValue]) -> Vec<Branch> {
    let mut branches: Vec<Branch> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    for (k, value) in grid.iter().enumerate() {
        let mut taken: Vec<Option<(usize, f64)>> = vec![None; value.points.len()];
        let hidden: Vec<bool> = (0..value.points.len()).map(|j| shadowed(family, value, j)).collect();
        for &b in &open {
            let points = &branches[b].points;
            let Some(last) = points.last() else { continue };
            let Some(q) = carry(family, (last.p, &last.q), value.p) else { continue };
            let nearest = family.at(value.p, |s| {
                value
                    .points
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| !hidden[j])
                    .map(|(j, e)| (j, scaled_distance(s, &e.q, &q), scaled_distance(s, &e.q, &last.q)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
            });
            // Two branches reaching one equilibrium: the one that moved least takes it.
            if let Some((j, d, moved)) = nearest
                && d <= LINK_TOLERANCE
                && taken[j].is_none_or(|(_, other)| moved < other)
            {
                taken[j] = Some((b, moved));
            }
        }
        let mut next_open = Vec::new();
        for (j, e) in value.points.iter().enumerate() {
            if hidden[j] {
                continue;
            }
            let point = BranchPoint { grid: k, p: value.p, point: j, q: e.q.clone(), stability: e.stability };
            match taken[j] {
                Some((b, _)) => {
                    branches[b].points.push(point);
                    next_open.push(b);
                }
                None => {
                    branches.push(Branch { points: vec![point] });
                    next_open.push(branches.len() - 1);
                }
            }
        }
        open = next_open;
    }
    branches
}

/// Whether equilibrium j of a value lies within [`DEGENERATE_TOLERANCE`]
/// of a marginal one listed before it: the search cannot resolve points that
/// close to a degenerate equilibrium, so they are taken as that one.
fn shadowed<F: Family>(family: &mut F, value: &GridValue, j: usize) -> bool {
    let e = &value.points[j];
    value.points.iter().enumerate().any(|(i, other)| {
        i != j
            && other.stability == Stability::Marginal
            && (e.stability != Stability::Marginal || i < j)
            && family.at(value.p, |s| scaled_distance(s, &e.q, &other.q)) < DEGENERATE_TOLERANCE
    })
}

/// The point of a branch carried from (`from`, `start`) to `p`: steps along the
/// branch, each predicted by the tangent dq/dp = −(∂F/∂q)⁻¹ ∂F/∂p (∂F/∂p
/// by central differences) and corrected by Newton, each step short enough
/// that q moves at most [`MAX_PREDICTED_MOVE`] coordinate scales, and
/// halved when Newton fails.
fn carry<F: Family>(family: &mut F, (from, start): (f64, &[f64]), p: f64) -> Option<Vec<f64>> {
    let (mut at, mut q) = (from, start.to_vec());
    let whole = p - at;
    if whole == 0.0 {
        return Some(q);
    }
    let mut step = whole;
    let smallest = whole.abs() / 4096.0;
    while (p - at).abs() > 0.0 {
        // At a singular point (on a bifurcation) the tangent is not defined: the predictor stays put.
        let tangent = tangent(family, at, &q, whole.abs()).unwrap_or_else(|| vec![0.0; q.len()]);
        let speed = tangent.iter().fold(0.0_f64, |acc, t| acc.max(t.abs()));
        let limit = if speed > 0.0 { MAX_PREDICTED_MOVE / speed } else { f64::INFINITY };
        step = step.signum() * step.abs().min(limit).max(smallest).min((p - at).abs());
        loop {
            let next = if (p - at - step).abs() <= 1e-15 * p.abs().max(1.0) { p } else { at + step };
            let start: Vec<f64> = q.iter().zip(&tangent).map(|(x, t)| x + t * (next - at)).collect();
            if let Some(corrected) = family.at(next, |s| correct(s, &start)) {
                at = next;
                q = corrected;
                step *= 2.0;
                break;
            }
            if step.abs() <= smallest {
                return None;
            }
            step *= 0.5;
        }
    }
    Some(q)
}

/// The largest move of q (in coordinate scales) that one predictor step may make.
const MAX_PREDICTED_MOVE: f64 = 0.05;

/// dq/dp at (q, p) with ∂F/∂p from central differences of width `width`·1e-6.
fn tangent<F: Family>(family: &mut F, p: f64, q: &[f64], width: f64) -> Option<Vec<f64>> {
    let n = q.len();
    let zero = vec![0.0; n];
    let h = 1e-6 * width.max(1e-9 * p.abs().max(1.0));
    let mut plus = vec![0.0; n];
    let mut minus = vec![0.0; n];
    family.at(p + h, |s| s.forcing(q, &zero, &mut plus));
    family.at(p - h, |s| s.forcing(q, &zero, &mut minus));
    let mut dfdq = vec![0.0; n * n];
    let mut dfdqd = vec![0.0; n * n];
    family.at(p, |s| s.forcing_jacobians(q, &zero, &mut dfdq, &mut dfdqd));
    let jacobian = DMatrix::from_row_slice(n, n, &dfdq);
    let dfdp = nalgebra::DVector::from_iterator(n, plus.iter().zip(&minus).map(|(a, b)| (a - b) / (2.0 * h)));
    let t = jacobian.lu().solve(&(-dfdp))?;
    t.iter().all(|x| x.is_finite()).then(|| t.iter().copied().collect())
}

/// Newton's method on F(q, 0) = 0 from `start`.
pub(super) fn correct(system: &mut dyn MechanicalSystem, start: &[f64]) -> Option<Vec<f64>> {
    let n = system.n_coords();
    let scales: Vec<f64> = (0..n).map(|a| coordinate_scale(system, a)).collect();
    let residual_scale = force_scale(system, start, &scales);
    let mut equations = StaticForcing::new(system, residual_scale);
    let options =
        NewtonOptions { residual_tolerance: NEWTON_TOLERANCE, max_iterations: 60, step_scale: scales, max_step: 0.5 };
    let solution = newton::solve(&mut equations, start, &options).ok()?;
    solution.x.iter().all(|x| x.is_finite()).then_some(solution.x)
}

/// A scale for each force component near `q`: the largest |Fₐ| at q ± half a scale along each coordinate.
pub(super) fn force_scale(system: &mut dyn MechanicalSystem, q: &[f64], scales: &[f64]) -> Vec<f64> {
    let n = q.len();
    let zero = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut largest = vec![0.0_f64; n];
    for b in 0..n {
        for sign in [-0.5, 0.5] {
            let mut probe = q.to_vec();
            probe[b] += sign * scales[b];
            system.forcing(&probe, &zero, &mut out);
            for (l, f) in largest.iter_mut().zip(&out) {
                if f.is_finite() {
                    *l = l.max(f.abs());
                }
            }
        }
    }
    let overall = largest.iter().fold(0.0_f64, |acc, &l| acc.max(l));
    largest.iter().map(|&l| if l > 1e-12 * overall && l > 0.0 { l } else { overall.max(1.0) }).collect()
}

/// The max-norm distance of two configurations in coordinate scales, angles modulo 2π.
fn scaled_distance(system: &mut dyn MechanicalSystem, p: &[f64], q: &[f64]) -> f64 {
    (0..p.len().min(q.len())).fold(0.0_f64, |acc, a| {
        let d = coordinate_difference(p[a], q[a], system.is_angle(a)) / coordinate_scale(system, a);
        acc.max(d.abs())
    })
}

/// What the bisections test at a point of a branch.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Tests {
    /// The sign of det K / det M on the allowed directions (+1, −1, or 0 when singular).
    zero: i8,
    /// Whether a complex pair has a positive real part.
    growing_pair: bool,
    /// The stability class.
    stability: Stability,
}

/// The tests at q on the system, or `None` when the linearization fails.
fn tests_at(system: &mut dyn MechanicalSystem, q: &[f64]) -> Option<Tests> {
    let linearization = linearize(system, q).ok()?;
    let restricted = linearization.restricted();
    let determinant = determinant_sign(&restricted.stiffness)? * determinant_sign(&restricted.mass)?;
    let analysis = analyze(&linearization).ok()?;
    let scale = analysis.eigenvalues.iter().fold(0.0_f64, |acc, &(re, im)| acc.max(re.hypot(im)));
    let growing_pair = analysis
        .eigenvalues
        .iter()
        .any(|&(re, im)| im.abs() > CLEANUP_TOLERANCE * scale && re > CLEANUP_TOLERANCE * scale);
    Some(Tests { zero: determinant, growing_pair, stability: analysis.stability })
}

/// The sign of a determinant (+1, −1 or 0), from an LU decomposition.
fn determinant_sign(matrix: &DMatrix<f64>) -> Option<i8> {
    if matrix.nrows() == 0 {
        return Some(1);
    }
    let d = matrix.clone().lu().determinant();
    if !d.is_finite() {
        return None;
    }
    Some(if d > 0.0 {
        1
    } else if d < 0.0 {
        -1
    } else {
        0
    })
}

/// A bracket end of a bisection: a parameter value and the branch's point there.
struct End {
    /// The parameter value.
    p: f64,
    /// The configuration.
    q: Vec<f64>,
}

/// The bifurcation between two linked points of branch `b`, if a test
/// changes between them, and whether it is a real eigenvalue crossing zero.
fn locate_crossing<F: Family>(
    family: &mut F,
    b: usize,
    (lo, at_lo): &(&BranchPoint, Tests),
    (hi, at_hi): &(&BranchPoint, Tests),
) -> Option<(Bifurcation, bool)> {
    let (at_lo, at_hi) = (*at_lo, *at_hi);
    let zero = at_lo.zero != at_hi.zero && at_lo.zero != 0 && at_hi.zero != 0;
    let (kind, predicate): (BifurcationKind, fn(&Tests, &Tests) -> bool) = if zero {
        (BifurcationKind::StabilityChange, |t, lo| t.zero == lo.zero)
    } else if at_lo.growing_pair != at_hi.growing_pair {
        (BifurcationKind::Hopf, |t, lo| t.growing_pair == lo.growing_pair)
    } else if at_lo.stability != at_hi.stability {
        (BifurcationKind::StabilityChange, |t, lo| t.stability == lo.stability)
    } else {
        return None;
    };
    let mut left = End { p: lo.p, q: lo.q.clone() };
    let mut right = End { p: hi.p, q: hi.q.clone() };
    for _ in 0..MAX_BISECTIONS {
        if (right.p - left.p).abs() <= BISECTION_TOLERANCE * left.p.abs().max(1.0) {
            break;
        }
        let mid = 0.5 * (left.p + right.p);
        // The trial point is carried along the branch, so that the bisection
        // stays on it where another branch crosses.
        let Some(q) = carry(family, (left.p, &left.q), mid) else { break };
        let Some(tests) = family.at(mid, |s| tests_at(s, &q)) else { break };
        if predicate(&tests, &at_lo) {
            left = End { p: mid, q };
        } else {
            right = End { p: mid, q };
        }
    }
    let bifurcation = Bifurcation {
        kind,
        p: 0.5 * (left.p + right.p),
        q: left.q,
        branch: b,
        below: lo.stability,
        above: hi.stability,
        others: Vec::new(),
    };
    Some((bifurcation, zero))
}

/// The folds: pairs of branches ending (or born) in one interval that no
/// zero crossing accounts for.
fn folds<F: Family>(family: &mut F, branches: &[Branch], attributed: &[bool], grid: &[GridValue]) -> Vec<Bifurcation> {
    let mut found = Vec::new();
    // Which ends are taken: [the start, the end] of each branch (a branch
    // between two folds takes part in both).
    let mut used: Vec<[bool; 2]> = attributed.iter().map(|&a| [a, a]).collect();
    for k in 0..grid.len().saturating_sub(1) {
        for forward in [true, false] {
            let ends: Vec<usize> = (0..branches.len())
                .filter(|&c| !used[c][usize::from(forward)])
                .filter(|&c| {
                    if forward {
                        ended_in(&branches[c], (k, k + 1), grid.len())
                    } else {
                        born_in(&branches[c], (k, k + 1))
                    }
                })
                .collect();
            let mut remaining = ends;
            while !remaining.is_empty() {
                let first = remaining.remove(0);
                let end_of = |c: usize| {
                    let points = &branches[c].points;
                    if forward { points.last() } else { points.first() }
                };
                let Some(a) = end_of(first) else { continue };
                let beyond = if forward { grid[k + 1].p } else { grid[k].p };
                let nearest_to = |family: &mut F, remaining: &[usize], q: &[f64]| {
                    remaining
                        .iter()
                        .enumerate()
                        .filter_map(|(i, &c)| end_of(c).map(|e| (i, family.at(a.p, |s| scaled_distance(s, q, &e.q)))))
                        .min_by(|x, y| x.1.total_cmp(&y.1))
                };
                // Round the fold by pseudo-arclength: the other half is the end
                // its path comes back to (or, found by no search, the path's own).
                let turn = round_fold(family, (a.p, &a.q), beyond);
                if let Ok(turn) = turn {
                    let partner = turn.back.as_ref().and_then(|back| {
                        nearest_to(family, &remaining, back).filter(|&(_, d)| d <= FOLD_LINK_TOLERANCE)
                    });
                    let others = partner.map(|(i, _)| remaining.remove(i)).into_iter().collect::<Vec<_>>();
                    let above = match (others.first().and_then(|&c| end_of(c)), &turn.back) {
                        (Some(other), _) => other.stability,
                        (None, Some(back)) => {
                            family.at(a.p, |s| tests_at(s, back)).map_or(a.stability, |t| t.stability)
                        }
                        (None, None) => a.stability,
                    };
                    used[first][usize::from(forward)] = true;
                    others.iter().for_each(|&c| used[c][usize::from(forward)] = true);
                    found.push(Bifurcation {
                        kind: BifurcationKind::Fold,
                        p: turn.p,
                        q: turn.q,
                        branch: first,
                        below: a.stability,
                        above,
                        others,
                    });
                    continue;
                }
                // A branch that goes on past the interval has no fold there. One
                // that cannot be followed is paired with the nearest other end,
                // and the fold located where Newton stops finding the branch.
                if turn == Err(NoTurn::Continues) {
                    continue;
                }
                let Some((i, _)) = nearest_to(family, &remaining, &a.q) else { continue };
                let second = remaining.remove(i);
                let Some(other) = end_of(second) else { continue };
                let (p, q) = locate_fold(family, a, beyond);
                used[first][usize::from(forward)] = true;
                used[second][usize::from(forward)] = true;
                found.push(Bifurcation {
                    kind: BifurcationKind::Fold,
                    p,
                    q,
                    branch: first,
                    below: a.stability,
                    above: other.stability,
                    others: vec![second],
                });
            }
        }
    }
    found
}

/// The fold beyond which the branch ending at `end` has no equilibrium:
/// bisection between `end.p` and `beyond` on whether Newton from the last
/// point found still converges.
fn locate_fold<F: Family>(family: &mut F, end: &BranchPoint, beyond: f64) -> (f64, Vec<f64>) {
    let mut exists = End { p: end.p, q: end.q.clone() };
    let mut missing = beyond;
    for _ in 0..MAX_BISECTIONS {
        if (missing - exists.p).abs() <= BISECTION_TOLERANCE * exists.p.abs().max(1.0) {
            break;
        }
        let mid = 0.5 * (exists.p + missing);
        let near = family.at(mid, |s| {
            let q = correct(s, &exists.q)?;
            (scaled_distance(s, &q, &exists.q) < 1.0).then_some(q)
        });
        match near {
            Some(q) => exists = End { p: mid, q },
            None => missing = mid,
        }
    }
    (exists.p, exists.q)
}
