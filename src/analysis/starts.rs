//! The starting points of the equilibrium search and the scale of each
//! equation, both fixed before any Newton run (steps 2 and 3 of the
//! algorithm in [`super::equilibria`]).

use super::system::MechanicalSystem;

/// The starts where the model is defined (q and F(q, 0) finite), with the
/// scale of each equation, or `None` when there is no such start.
///
/// The scale of equation a is the 90th percentile of |Fₐ(q, 0)| over those
/// starts (the largest value when that percentile is 0), floored at 10⁻⁶ of
/// the largest component's scale, or 1 when F vanishes at every start. A
/// percentile rather than the maximum keeps a force that is singular somewhere
/// in the box (1/r² near a point mass) from inflating every tolerance.
pub(super) fn defined_starts<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    starts: Vec<Vec<f64>>,
) -> Option<(Vec<Vec<f64>>, Vec<f64>)> {
    let n = system.n_coords();
    let zero_velocity = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(starts.len()); n];
    let mut defined = Vec::with_capacity(starts.len());
    for start in starts {
        system.forcing(&start, &zero_velocity, &mut out);
        if start.iter().chain(&out).all(|x| x.is_finite()) {
            for (column, f) in samples.iter_mut().zip(&out) {
                column.push(f.abs());
            }
            defined.push(start);
        }
    }
    if defined.is_empty() {
        return None;
    }
    let scale: Vec<f64> = samples
        .iter_mut()
        .map(|column| {
            column.sort_by(f64::total_cmp);
            let largest = column.last().copied().unwrap_or(0.0);
            let percentile = column.get((column.len() * 9) / 10).copied().unwrap_or(largest);
            if percentile > 0.0 { percentile } else { largest }
        })
        .collect();
    let largest = scale.iter().fold(0.0_f64, |acc, &s| acc.max(s));
    if largest == 0.0 {
        return Some((defined, vec![1.0; n]));
    }
    Some((defined, scale.iter().map(|&s| s.max(1e-6 * largest)).collect()))
}

/// The first `count` points of the R_d low-discrepancy sequence in [0, 1)ⁿ,
/// offset so that the first point is the centre (½, …, ½).
pub(super) fn unit_sequence(n: usize, count: usize) -> Vec<Vec<f64>> {
    // φ_n is the positive root of x^{n+1} = x + 1 (the golden ratio for n = 1).
    let mut phi = 2.0_f64;
    for _ in 0..60 {
        let mut power = 1.0;
        for _ in 0..n {
            power *= phi;
        }
        let value = power * phi - phi - 1.0;
        let slope = (n as f64 + 1.0) * power - 1.0;
        phi -= value / slope;
    }
    let mut alpha = Vec::with_capacity(n);
    let mut a = 1.0;
    for _ in 0..n {
        a /= phi;
        alpha.push(a);
    }
    (0..count).map(|k| alpha.iter().map(|&al| (0.5 + k as f64 * al).fract()).collect()).collect()
}
