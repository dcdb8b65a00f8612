//! A coordinate's physical domain (`coord r in 0..inf`): where the search
//! for equilibria may start and what it may report.
//!
//! The default search box of a coordinate is moved into its domain rather
//! than merely cut: a one-sided domain keeps the box's width from its bounded
//! end (r in 0..inf searches [0, 2·f·s] instead of [−f·s, f·s]); a domain
//! bounded on both sides is searched whole. Every reported equilibrium lies in
//! the domain (an angle: some representative q + 2πk does).

use std::f64::consts::PI;

/// A closed interval with possibly infinite ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    /// The lower end (`-inf` when unbounded below).
    pub lo: f64,
    /// The upper end (`inf` when unbounded above).
    pub hi: f64,
}

impl Domain {
    /// Whether the interval is non-empty with no NaN end.
    pub fn is_valid(&self) -> bool {
        self.lo < self.hi && !self.lo.is_nan() && !self.hi.is_nan()
    }

    /// Whether `x` (for an angle: some `x + 2πk`) lies in the domain widened by `slack`.
    pub fn contains(&self, x: f64, is_angle: bool, slack: f64) -> bool {
        let (lo, hi) = (self.lo - slack, self.hi + slack);
        if is_angle && lo.is_finite() {
            let shifted = lo + (x - lo).rem_euclid(2.0 * PI);
            return shifted <= hi;
        }
        x >= lo && x <= hi
    }

    /// The default search interval `lo..hi` moved into the domain (see the
    /// module documentation); `None` when nothing of it is left.
    pub fn fit(&self, lo: f64, hi: f64) -> Option<(f64, f64)> {
        if self.lo.is_finite() && self.hi.is_finite() {
            return Some((self.lo, self.hi));
        }
        let width = hi - lo;
        let (mut a, mut b) = (lo.max(self.lo), hi.min(self.hi));
        if self.lo.is_finite() && a == self.lo {
            b = b.max(self.lo + width);
        }
        if self.hi.is_finite() && b == self.hi {
            a = a.min(self.hi - width);
        }
        (a < b).then_some((a, b))
    }

    /// A given search interval cut to the domain; `None` when they do not overlap.
    pub fn cut(&self, lo: f64, hi: f64) -> Option<(f64, f64)> {
        let (a, b) = (lo.max(self.lo), hi.min(self.hi));
        (a < b).then_some((a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::Domain;

    #[test]
    fn a_one_sided_domain_keeps_the_width_of_the_box() {
        let positive = Domain { lo: 0.0, hi: f64::INFINITY };
        assert_eq!(positive.fit(-3.0, 3.0), Some((0.0, 6.0)));
        assert_eq!(positive.fit(1.0, 2.0), Some((1.0, 2.0)));
        let negative = Domain { lo: f64::NEG_INFINITY, hi: -1.0 };
        assert_eq!(negative.fit(-3.0, 3.0), Some((-7.0, -1.0)));
        let bounded = Domain { lo: -0.5, hi: 0.5 };
        assert_eq!(bounded.fit(-3.0, 3.0), Some((-0.5, 0.5)));
        assert_eq!(bounded.cut(0.0, 3.0), Some((0.0, 0.5)));
        assert_eq!(bounded.cut(1.0, 3.0), None);
    }

    #[test]
    fn an_angle_is_in_its_domain_modulo_a_turn() {
        let upper = Domain { lo: 0.0, hi: std::f64::consts::PI };
        assert!(upper.contains(1.0, true, 0.0));
        assert!(upper.contains(1.0 + 2.0 * std::f64::consts::PI, true, 0.0));
        assert!(!upper.contains(-1.0, true, 0.0));
        assert!(!upper.contains(-1.0, false, 0.0));
        assert!(upper.contains(-1e-12, false, 1e-9));
    }
}
