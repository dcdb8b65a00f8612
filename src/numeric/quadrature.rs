//! Gauss–Legendre quadrature: the five-point rule, exact for polynomials of
//! degree 9, used piecewise (one interval per integration step).

/// The nodes of the five-point rule on [−1, 1].
const NODES: [f64; 5] =
    [-0.906_179_845_938_664, -0.538_469_310_105_683_1, 0.0, 0.538_469_310_105_683_1, 0.906_179_845_938_664];
/// Its weights.
const WEIGHTS: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// The nodes and weights of the five-point Gauss–Legendre rule on [a, b]:
/// ∫ₐᵇ f ≈ Σ wᵢ f(xᵢ).
pub fn gauss_legendre_5(a: f64, b: f64) -> [(f64, f64); 5] {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    std::array::from_fn(|i| (mid + half * NODES[i], half * WEIGHTS[i]))
}

#[cfg(test)]
mod tests {
    use super::gauss_legendre_5;

    #[test]
    fn the_rule_is_exact_to_degree_nine_and_sums_to_the_length() {
        let rule = gauss_legendre_5(0.5, 2.0);
        let integral = |f: &dyn Fn(f64) -> f64| rule.iter().map(|&(x, w)| w * f(x)).sum::<f64>();
        assert!((integral(&|_| 1.0) - 1.5).abs() < 1e-15);
        let exact = (2.0_f64.powi(10) - 0.5_f64.powi(10)) / 10.0;
        assert!((integral(&|x| x.powi(9)) - exact).abs() < 1e-12 * exact);
        assert!((integral(&|x| x.sin()) - (0.5_f64.cos() - 2.0_f64.cos())).abs() < 1e-9);
    }
}
