//! Tracing a one-dimensional family of equilibria (a curve of solutions of
//! F(q, 0) = 0), so that a curved family such as the ring of minima of a
//! "Mexican hat" potential is recognized as one family wherever the search
//! lands on it.
//!
//! # Algorithm
//! Secant continuation in coordinate scales: from a point on the family, step
//! [`STEP`] along the current direction, correct with Newton's method (whose
//! least-squares steps move across the family, not along it), and take the
//! secant from the last point as the next direction. Each direction is
//! followed until the family leaves the search box, Newton fails, a step does
//! not advance by about [`STEP`] (a fold or a branch point), or the curve
//! comes back to its start (a closed family, traced once). At most
//! [`MAX_STEPS`] steps are taken each way.

use nalgebra::DVector;

use super::equilibria::{SearchBox, StaticForcing, VERIFY_TOLERANCE};
use super::system::MechanicalSystem;
use crate::numeric::newton::{self, NewtonOptions};

/// The continuation step, in coordinate scales.
pub(super) const STEP: f64 = 0.1;
/// The most steps taken in each direction.
const MAX_STEPS: usize = 1000;

/// Sample points along a traced family.
pub(super) struct Trace {
    /// The points, in order along the family (about [`STEP`] apart, in coordinate units).
    pub(super) points: Vec<Vec<f64>>,
    /// Whether the family closed on itself.
    pub(super) closed: bool,
}

/// Traces the family through `start` (an equilibrium) with unit tangent
/// `tangent` (in coordinate scales) in both directions.
pub(super) fn trace_family<S: MechanicalSystem + ?Sized>(
    equations: &mut StaticForcing<'_, S>,
    search_box: &SearchBox,
    options: &NewtonOptions,
    start: &[f64],
    tangent: &DVector<f64>,
) -> Trace {
    let n = start.len();
    let scales = search_box.scales();
    let mut sides: [Vec<Vec<f64>>; 2] = [Vec::new(), Vec::new()];
    let mut closed = false;
    for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
        let mut point = start.to_vec();
        let mut direction = tangent * sign;
        for step in 0..MAX_STEPS {
            let predicted: Vec<f64> = (0..n).map(|a| point[a] + STEP * direction[a] * scales[a]).collect();
            let Ok(solution) = newton::solve(equations, &predicted, options) else { break };
            let mut next = solution.x;
            search_box.normalize(&mut next);
            if equations.scaled_residual(&next) > VERIFY_TOLERANCE || !search_box.accepts(&next) {
                break;
            }
            let moved = DVector::from_vec(search_box.scaled_difference(&next, &point));
            let distance = moved.norm();
            if !(0.5 * STEP..=2.0 * STEP).contains(&distance) || moved.dot(&direction) <= 0.0 {
                break;
            }
            direction = moved / distance;
            point = next;
            if step >= 3 && search_box.distance(&point, start) < 0.75 * STEP {
                closed = true;
                break;
            }
            sides[side].push(point.clone());
        }
        if closed {
            break;
        }
    }
    let [forward, backward] = sides;
    let mut points: Vec<Vec<f64>> = backward.into_iter().rev().collect();
    points.push(start.to_vec());
    points.extend(forward);
    Trace { points, closed }
}
