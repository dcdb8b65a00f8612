//! The global search for equilibria: q' = 0 and F(q, 0) = 0.
//!
//! # Algorithm
//! 1. **Box.** Angles range over one period [−π, π); other coordinates over
//!    [−f·s, f·s] with s = [`MechanicalSystem::scale`] and f =
//!    [`SearchOptions::range_factor`] (3 by default), unless the caller gives
//!    a range.
//! 2. **Starts.** A deterministic low-discrepancy set (the Kronecker
//!    "R_d" sequence of Roberts, offset so that its first point is the centre
//!    of the box, which is q = 0 for the default box), of
//!    [`SearchOptions::default_starts`] points unless given (the box moved
//!    into the coordinates' domains, see [`super::domain`]), each placed
//!    where the system can be ([`MechanicalSystem::place_start`]: onto a
//!    constraint manifold).
//! 3. **Residual scale.** F(q, 0) is evaluated at every start; starts where
//!    it is not finite (the model is undefined there) are dropped, and the
//!    search fails only when none is left. The 90th percentile of |Fₐ| over
//!    the starts scales equation a (floored at 10⁻⁶ of the largest
//!    component), so every tolerance below is relative to the typical size
//!    of F. A Newton run or analysis that meets a non-finite value drops its
//!    start too.
//! 4. **Newton.** Each start is refined by [`newton::solve`] on the scaled
//!    F(q, 0) with the ∂F/∂q Jacobian (least-squares steps where it is
//!    singular), steps capped at one coordinate scale.
//! 5. **Verification.** A converged point is kept if its scaled residual is
//!    below [`VERIFY_TOLERANCE`] and it lies in the box (default ranges are
//!    widened by a quarter of their width on each side, so points that Newton
//!    pushes to infinity are dropped; given ranges are used as they are).
//! 6. **Deduplication.** Angles are compared modulo 2π and reported in
//!    (−π, π]; points closer than [`DUPLICATE_TOLERANCE`] coordinate scales
//!    are one. Coordinates within 10⁻⁹ scales of 0 (or of π for angles) are
//!    snapped to it when the residual allows.
//! 7. **Degenerate points and continua.** When the linearization has a zero
//!    eigenvalue, or one small against the ω² the box implies, the scaled
//!    Jacobian ∂F/∂q is checked for singular values below [`NULL_TOLERANCE`].
//!    Along each such null direction Newton is restarted a tenth of a scale
//!    away; if it settles there instead of returning, the equilibria form a
//!    family in that direction. Such a family is reported once, as a
//!    [`ContinuumBranch`] with a representative point (the point of the family
//!    nearest q = 0 when the family is straight) and its tangent directions;
//!    later points on it are dropped. A one-dimensional family is traced
//!    through the box by continuation (`trace`); when it is curved (a ring of
//!    minima) its points are kept as a [`Curve`], the representative is the
//!    traced point nearest q = 0, and later points near the curve are dropped. Null directions without a family (an
//!    isolated degenerate point such as the minimum of x⁴) give an ordinary
//!    point, deduplicated with the looser [`DEGENERATE_TOLERANCE`] because
//!    Newton converges to it only linearly. At both, the nearly-null part of
//!    ∂F/∂q is removed before the stability analysis, so that an inexact
//!    position cannot turn a zero stiffness into a spurious tiny frequency
//!    (they are marginal, as linear analysis cannot decide them).
//! 8. **Order.** Points are sorted stable first, then marginal, then
//!    unstable, and lexicographically by coordinates within each class.
//!
//! The search is bounded: each start yields at most one equilibrium, so a
//! system with more equilibria than starts (the n-link pendulum has 2ⁿ) is
//! reported in part unless more starts are asked for. Equilibria where the
//! mass matrix is singular (coordinate singularities) are listed apart, in
//! [`EquilibriumSet::singular`], since their stability cannot be computed in
//! those coordinates.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, SVD};

use super::AnalysisError;
use super::domain::Domain;
use super::refine::{Analyzed, Refined, refine_in_parallel};
use super::stability::{
    Linearization, SYMMETRY_TOLERANCE, Stability, StabilityAnalysis, analyze, analyze_in_family, linearize,
};
use super::starts::{defined_starts, unit_sequence};
use super::system::{MechanicalSystem, coordinate_difference, coordinate_scale, normalize_angle};
use super::trace::{STEP, Trace, trace_family};
use crate::numeric::newton::{self, NewtonOptions, NonlinearEquations};

/// An equilibrium with its linear stability.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The configuration (angles in (−π, π]).
    pub q: Vec<f64>,
    /// The stability class.
    pub stability: Stability,
    /// The eigenvalues (re, im) of the linearized first-order system.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The angular frequencies of the non-growing oscillatory directions, ascending (rad/s).
    pub frequencies: Vec<f64>,
}

/// Every equilibrium found by [`find_equilibria`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EquilibriumSet {
    /// The isolated equilibria, stable first (see the module documentation).
    pub points: Vec<Equilibrium>,
    /// The families of equilibria, if any.
    pub continuum: Option<Continuum>,
    /// Configurations with F(q, 0) = 0 where the mass matrix is singular, so that
    /// no stability can be computed (coordinate singularities).
    pub singular: Vec<Vec<f64>>,
}

/// Families (continua) of equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuum {
    /// The coordinates that vary along at least one branch, ascending.
    pub free_coords: Vec<usize>,
    /// The branches, each a connected family, stable first.
    pub branches: Vec<ContinuumBranch>,
}

/// One family of equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuumBranch {
    /// A representative equilibrium of the family, with its stability (marginal
    /// at least, because moving along the family costs nothing).
    pub representative: Equilibrium,
    /// The coordinates that vary along this family, ascending.
    pub free_coords: Vec<usize>,
    /// Directions along which the family extends at the representative, in
    /// coordinate units, each max-abs normalized; their number is the family's dimension.
    pub tangent: Vec<Vec<f64>>,
    /// For a curved one-dimensional family (a ring, an arc): points along it.
    /// `None` for a straight family (a line or plane through the representative).
    pub curve: Option<Curve>,
}

/// The traced shape of a curved one-dimensional family of equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Points along the family in order, about a tenth of a coordinate scale apart.
    pub points: Vec<Vec<f64>>,
    /// Whether the family closes on itself (a ring) rather than leaving the search box.
    pub closed: bool,
}

/// A closed search interval for one coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordRange {
    /// The lower end.
    pub lo: f64,
    /// The upper end.
    pub hi: f64,
}

/// Settings for [`find_equilibria`].
#[derive(Debug, Clone, PartialEq)]
pub struct SearchOptions {
    /// Explicit search ranges, by coordinate index; other coordinates use the default box.
    pub ranges: Vec<(usize, CoordRange)>,
    /// Physical domains, by coordinate index: the box is moved into them and
    /// nothing outside them is reported (see [`super::domain`]).
    pub domains: Vec<(usize, Domain)>,
    /// The number of starting points; `None` means [`SearchOptions::default_starts`].
    pub n_starts: Option<usize>,
    /// The default half-width of a non-angle range, in units of the coordinate's scale.
    pub range_factor: f64,
    /// The iteration limit of each Newton run.
    pub max_newton_iterations: usize,
}

/// Newton's convergence tolerance on the scaled residual.
pub const NEWTON_TOLERANCE: f64 = 1e-12;
/// The largest scaled residual max |Fₐ(q, 0)| / scaleₐ of an accepted equilibrium.
pub const VERIFY_TOLERANCE: f64 = 1e-8;
/// Points closer than this (max-norm, in coordinate scales, angles modulo 2π) are one equilibrium.
pub const DUPLICATE_TOLERANCE: f64 = 1e-7;
/// The same for degenerate points and for membership of a continuum branch.
pub const DEGENERATE_TOLERANCE: f64 = 1e-3;
/// Coordinates this close (in scales) to 0, or an angle to π, are snapped to it.
const SNAP_TOLERANCE: f64 = 1e-9;
/// The distance (in scales) of the probes that test a null direction for a continuum.
const PROBE_DISTANCE: f64 = 0.1;
/// Steps of the walk that tells whether two pieces of families are joined.
const CONNECTION_STEPS: usize = 8;
/// How near (in coordinate scales) the walk must end to the other piece's point.
const CONNECTION_TOLERANCE: f64 = 1e-3;
/// The widening of default ranges, as a fraction of their width on each side.
const BOX_MARGIN: f64 = 0.25;
/// Singular values of the scaled Jacobian below this (relative to the largest, or
/// to 1) are null: the directions of a continuum or of a degenerate point.
pub const NULL_TOLERANCE: f64 = 1e-6;
/// A point within this distance (max-norm, in coordinate scales) of a traced
/// point of a curved family lies on it (the points are [`STEP`] apart).
const CURVE_TOLERANCE: f64 = 0.6 * STEP;
/// An eigenvalue with |λ|² below this times the reference ω² of the search box
/// prompts a check of the Jacobian's null space.
const SUSPICION_RATIO: f64 = 1e-4;

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            ranges: Vec::new(),
            domains: Vec::new(),
            n_starts: None,
            range_factor: 3.0,
            max_newton_iterations: 50,
        }
    }
}

impl SearchOptions {
    /// Searches coordinate `coord` over `lo..=hi` instead of its default range.
    pub fn with_range(mut self, coord: usize, lo: f64, hi: f64) -> Self {
        self.ranges.retain(|(c, _)| *c != coord);
        self.ranges.push((coord, CoordRange { lo, hi }));
        self
    }

    /// Keeps coordinate `coord` inside `domain`.
    pub fn with_domain(mut self, coord: usize, domain: Domain) -> Self {
        self.domains.retain(|(c, _)| *c != coord);
        self.domains.push((coord, domain));
        self
    }

    /// Uses `n_starts` starting points.
    pub fn with_starts(mut self, n_starts: usize) -> Self {
        self.n_starts = Some(n_starts);
        self
    }

    /// The default number of starts for `n_coords` coordinates: 64 per
    /// coordinate, but at most 20 000 / n² (a Newton run costs about n² kernel
    /// entries per iteration, so this bounds the total work) and at least 64.
    /// That is 64, 128, 192, 256, 320, 384, 408 for n = 1…7, then 312, 246,
    /// 200 for n = 8, 9, 10.
    pub fn default_starts(n_coords: usize) -> usize {
        let budget = 20_000 / n_coords.saturating_mul(n_coords).max(1);
        (64 * n_coords).min(budget).max(64)
    }
}

impl EquilibriumSet {
    /// The first stable isolated equilibrium, if any.
    pub fn first_stable(&self) -> Option<&Equilibrium> {
        self.points.iter().find(|e| e.stability == Stability::Stable)
    }

    /// Whether nothing at all was found.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty() && self.continuum.is_none() && self.singular.is_empty()
    }
}

/// Finds the equilibria of `system` by a global multi-start Newton search
/// (see the module documentation for the algorithm and its tolerances).
pub fn find_equilibria<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    options: &SearchOptions,
) -> Result<EquilibriumSet, AnalysisError> {
    let n = system.n_coords();
    if n == 0 {
        return Err(AnalysisError::NoCoordinates);
    }
    let search_box = SearchBox::new(system, options)?;
    let n_starts = options.n_starts.unwrap_or_else(|| SearchOptions::default_starts(n)).max(1);
    let placed: Vec<Vec<f64>> = unit_sequence(n, n_starts)
        .iter()
        .map(|u| {
            let mut q = search_box.point_at(u);
            system.place_start(&mut q);
            q
        })
        .collect();
    // Starts where the model is undefined (a square root of a negative) are dropped.
    let first = placed.first().cloned().unwrap_or_default();
    let Some((starts, residual_scale)) = defined_starts(system, placed) else {
        return Err(AnalysisError::UndefinedEverywhere { kernel: "forcing", q: first });
    };
    let mut search = Search {
        equations: StaticForcing::new(system, residual_scale),
        search_box,
        newton: NewtonOptions {
            residual_tolerance: NEWTON_TOLERANCE,
            max_iterations: options.max_newton_iterations,
            step_scale: Vec::new(),
            max_step: 1.0,
        },
        points: Vec::new(),
        branches: Vec::new(),
        singular: Vec::new(),
    };
    search.newton.step_scale = search.search_box.coords.iter().map(|c| c.scale).collect();
    // Every start's own work done beforehand on every core when the system
    // can be copied; otherwise one start after another.
    let mut refined =
        refine_in_parallel(&search.equations, &search.search_box, &search.newton, &starts).map(Vec::into_iter);
    for start in &starts {
        let done = match refined.as_mut().and_then(Iterator::next) {
            Some(done) => done,
            None => refine(&mut search.equations, &search.search_box, &search.newton, start, false),
        };
        match search.record(done) {
            // A point where the model is undefined is no equilibrium: that start is dropped.
            Err(AnalysisError::NonFinite { .. } | AnalysisError::NonFiniteConfiguration { .. }) | Ok(()) => {}
            Err(other) => return Err(other),
        }
    }
    Ok(search.finish())
}

/// The search region, one interval per coordinate.
pub(super) struct SearchBox {
    /// The per-coordinate intervals.
    coords: Vec<CoordBox>,
}

/// The search interval of one coordinate.
struct CoordBox {
    /// The lower end.
    lo: f64,
    /// The upper end.
    hi: f64,
    /// Whether the coordinate is an angle.
    is_angle: bool,
    /// The coordinate's natural size (1 for angles).
    scale: f64,
    /// Whether the caller gave the range (then results are confined to it).
    given: bool,
    /// The physical domain, if any (results are always confined to it).
    domain: Option<Domain>,
}

impl SearchBox {
    /// Builds the box from the defaults and the caller's ranges.
    fn new<S: MechanicalSystem + ?Sized>(system: &S, options: &SearchOptions) -> Result<Self, AnalysisError> {
        let n = system.n_coords();
        let factor =
            if options.range_factor.is_finite() && options.range_factor > 0.0 { options.range_factor } else { 3.0 };
        let mut coords: Vec<CoordBox> = (0..n)
            .map(|a| {
                let is_angle = system.is_angle(a);
                let scale = coordinate_scale(system, a);
                let (lo, hi) = if is_angle { (-PI, PI) } else { (-factor * scale, factor * scale) };
                CoordBox { lo, hi, is_angle, scale, given: false, domain: None }
            })
            .collect();
        for &(coord, range) in &options.ranges {
            let Some(entry) = coords.get_mut(coord) else {
                return Err(AnalysisError::UnknownCoordinate { coord, n_coords: n });
            };
            if !(range.lo.is_finite() && range.hi.is_finite() && range.lo < range.hi) {
                return Err(AnalysisError::InvalidRange { coord, lo: range.lo, hi: range.hi });
            }
            entry.lo = range.lo;
            entry.hi = range.hi;
            entry.given = true;
        }
        for &(coord, domain) in &options.domains {
            let Some(entry) = coords.get_mut(coord) else {
                return Err(AnalysisError::UnknownCoordinate { coord, n_coords: n });
            };
            let fitted = if !domain.is_valid() {
                None
            } else if entry.given {
                domain.cut(entry.lo, entry.hi)
            } else {
                domain.fit(entry.lo, entry.hi)
            };
            let Some((lo, hi)) = fitted else {
                return Err(AnalysisError::EmptyDomain { coord, lo: domain.lo, hi: domain.hi });
            };
            entry.lo = lo;
            entry.hi = hi;
            entry.domain = Some(domain);
        }
        Ok(SearchBox { coords })
    }

    /// Maps a point of the unit cube into the box.
    fn point_at(&self, u: &[f64]) -> Vec<f64> {
        self.coords.iter().zip(u).map(|(c, &t)| c.lo + t * (c.hi - c.lo)).collect()
    }

    /// The natural size of each coordinate.
    pub(super) fn scales(&self) -> Vec<f64> {
        self.coords.iter().map(|c| c.scale).collect()
    }

    /// Whether a (normalized) converged point is acceptable.
    pub(super) fn accepts(&self, q: &[f64]) -> bool {
        self.coords.iter().zip(q).all(|(c, &x)| {
            let width = c.hi - c.lo;
            if let Some(domain) = &c.domain
                && !domain.contains(x, c.is_angle, 1e-9 * c.scale)
            {
                return false;
            }
            if c.is_angle && !c.given {
                return true;
            }
            let margin = if c.given { 1e-9 * width } else { BOX_MARGIN * width };
            if c.is_angle {
                // Some representative x + 2πk must lie in the range.
                let shifted = c.lo - margin + (x - (c.lo - margin)).rem_euclid(2.0 * PI);
                shifted <= c.hi + margin
            } else {
                x >= c.lo - margin && x <= c.hi + margin
            }
        })
    }

    /// The max-norm distance of two points in coordinate scales, angles modulo 2π.
    pub(super) fn distance(&self, p: &[f64], q: &[f64]) -> f64 {
        self.coords
            .iter()
            .zip(p.iter().zip(q))
            .fold(0.0_f64, |acc, (c, (&a, &b))| acc.max((coordinate_difference(a, b, c.is_angle) / c.scale).abs()))
    }

    /// Whether [`SearchBox::distance`]`(p, q) <= tolerance`, deciding at
    /// the first coordinate that differs by more (the duplicate test of
    /// every converged start against every point found so far).
    pub(super) fn within(&self, p: &[f64], q: &[f64], tolerance: f64) -> bool {
        self.coords
            .iter()
            .zip(p.iter().zip(q))
            .all(|(c, (&a, &b))| (coordinate_difference(a, b, c.is_angle) / c.scale).abs() <= tolerance)
    }

    /// (p − q) in coordinate scales, angle differences wrapped into (−π, π].
    pub(super) fn scaled_difference(&self, p: &[f64], q: &[f64]) -> Vec<f64> {
        self.coords
            .iter()
            .zip(p.iter().zip(q))
            .map(|(c, (&a, &b))| coordinate_difference(a, b, c.is_angle) / c.scale)
            .collect()
    }

    /// Normalizes angles into (−π, π].
    pub(super) fn normalize(&self, q: &mut [f64]) {
        for (c, x) in self.coords.iter().zip(q.iter_mut()) {
            if c.is_angle {
                *x = normalize_angle(*x);
            }
            if *x == 0.0 {
                // This turns −0.0 into +0.0.
                *x = 0.0;
            }
        }
    }
}

/// F(q, 0) with equation a divided by its residual scale, as a Newton system in q.
pub(super) struct StaticForcing<'s, S: ?Sized> {
    /// The system.
    system: &'s mut S,
    /// The scale of each equation.
    residual_scale: Vec<f64>,
    /// Zero velocities.
    zero_velocity: Vec<f64>,
    /// Scratch for ∂F/∂q'.
    dfdqd: Vec<f64>,
}

impl<'s, S: MechanicalSystem + ?Sized> StaticForcing<'s, S> {
    /// Wraps `system` with the given equation scales.
    pub(super) fn new(system: &'s mut S, residual_scale: Vec<f64>) -> Self {
        let n = residual_scale.len();
        StaticForcing { system, residual_scale, zero_velocity: vec![0.0; n], dfdqd: vec![0.0; n * n] }
    }

    /// The system.
    pub(super) fn system(&self) -> &S {
        self.system
    }

    /// The scale of each equation.
    pub(super) fn residual_scale(&self) -> &[f64] {
        &self.residual_scale
    }

    /// max |Fₐ(q, 0)| / scaleₐ, or infinity when F is not finite.
    pub(super) fn scaled_residual(&mut self, q: &[f64]) -> f64 {
        let mut out = vec![0.0; q.len()];
        self.residual(q, &mut out);
        out.iter().fold(0.0_f64, |acc, r| if r.is_finite() { acc.max(r.abs()) } else { f64::INFINITY })
    }
}

impl<S: MechanicalSystem + ?Sized> NonlinearEquations for StaticForcing<'_, S> {
    fn dim(&self) -> usize {
        self.residual_scale.len()
    }

    fn residual(&mut self, x: &[f64], out: &mut [f64]) {
        self.system.forcing(x, &self.zero_velocity, out);
        for (r, s) in out.iter_mut().zip(&self.residual_scale) {
            *r /= s;
        }
    }

    fn jacobian(&mut self, x: &[f64], out: &mut [f64]) {
        let n = self.residual_scale.len();
        self.system.forcing_jacobians(x, &self.zero_velocity, out, &mut self.dfdqd);
        for (a, row) in out.chunks_mut(n).enumerate() {
            for entry in row {
                *entry /= self.residual_scale[a];
            }
        }
    }
}

/// The state of one search.
struct Search<'s, S: ?Sized> {
    /// The scaled static equations (which own the borrow of the system).
    equations: StaticForcing<'s, S>,
    /// The search region.
    search_box: SearchBox,
    /// Newton settings.
    newton: NewtonOptions,
    /// Isolated equilibria found so far.
    points: Vec<Candidate>,
    /// Continuum branches found so far.
    branches: Vec<Branch>,
    /// Equilibria with a singular mass matrix.
    singular: Vec<Vec<f64>>,
}

/// An isolated equilibrium found by the search.
struct Candidate {
    /// The configuration.
    q: Vec<f64>,
    /// Its linear stability.
    analysis: StabilityAnalysis,
    /// Whether its linearization has a zero eigenvalue.
    degenerate: bool,
}

/// The nearly-null part of the scaled Jacobian at an equilibrium.
struct NullStructure {
    /// Orthonormal null directions, in coordinate scales.
    directions: Vec<DVector<f64>>,
    /// The nearly-null part of ∂F/∂q, in the system's units.
    correction: DMatrix<f64>,
}

/// A continuum branch found by the search.
struct Branch {
    /// The representative configuration.
    q: Vec<f64>,
    /// Its linear stability.
    analysis: StabilityAnalysis,
    /// Orthonormal tangent directions in coordinate scales.
    tangent: Vec<DVector<f64>>,
    /// The traced points of a curved one-dimensional family.
    curve: Option<Curve>,
}

impl<S: MechanicalSystem + ?Sized> Search<'_, S> {
    /// Records what one start converged to (see [`refine`]): dropped when it
    /// lies on a family or duplicates a point found before, else analyzed
    /// (unless that was done already) and kept as a point, a family or a
    /// degenerate point.
    fn record(&mut self, refined: Option<Refined>) -> Result<(), AnalysisError> {
        let Some(Refined { converged: q, snapped, analysis }) = refined else { return Ok(()) };
        if self.branches.iter().any(|b| self.on_branch(b, &q)) {
            return Ok(());
        }
        let duplicate = self.points.iter().any(|p| {
            let tolerance = if p.degenerate { DEGENERATE_TOLERANCE } else { DUPLICATE_TOLERANCE };
            self.search_box.within(&p.q, &q, tolerance)
        }) || self.singular.iter().any(|p| self.search_box.within(p, &q, DUPLICATE_TOLERANCE));
        if duplicate {
            return Ok(());
        }
        let mut q = snapped;
        let (linearization, analysis) = match analysis {
            Some(done) => done?,
            None => analyzed(&mut *self.equations.system, &q)?,
        };
        let Some((linearization, analysis)) = self.settle(linearization, analysis)? else { return Ok(()) };
        if !self.possibly_degenerate(&linearization, &analysis) {
            self.points.push(Candidate { q, analysis, degenerate: false });
            return Ok(());
        }
        let Some(null) = self.null_structure(&q) else {
            self.points.push(Candidate { q, analysis, degenerate: false });
            return Ok(());
        };
        // Another point of a family found before (a piece its planes missed)?
        for i in 0..self.branches.len() {
            if same_eigenvalues(&self.branches[i].analysis, &analysis) {
                let on = self.branches[i].q.clone();
                if self.connected(&on, &q) {
                    return Ok(());
                }
            }
        }
        if let Some(branch) = self.probe_continuum(&q, &null)? {
            self.branches.push(branch);
            return Ok(());
        }
        // An isolated degenerate point: Newton converges to it only linearly, so it is
        // less accurate, and its nearly-null stiffness is set to exactly zero.
        self.snap(&mut q, DEGENERATE_TOLERANCE);
        if let Some(analysis) = self.degenerate_analysis(&q, 0)? {
            self.points.push(Candidate { q, analysis, degenerate: true });
        }
        Ok(())
    }

    /// A linearization with its analysis; `None` (and a note in `singular`)
    /// when the analysis found its M singular.
    fn settle(
        &mut self,
        linearization: Linearization,
        analysis: Result<StabilityAnalysis, AnalysisError>,
    ) -> Result<Option<(Linearization, StabilityAnalysis)>, AnalysisError> {
        match analysis {
            Ok(analysis) => Ok(Some((linearization, analysis))),
            Err(AnalysisError::MassMatrixNotPositiveDefinite { .. }) => {
                self.singular.push(linearization.q);
                Ok(None)
            }
            Err(other) => Err(other),
        }
    }

    /// Whether ∂F/∂q may be singular at this equilibrium: a zero eigenvalue, or an
    /// eigenvalue with |λ|² below [`SUSPICION_RATIO`] times the reference
    /// λ_ref = maxₐ scale(Fₐ) / (scale(qₐ) Mₐₐ), the size of ω² the search box implies.
    /// On a constraint manifold (a basis of allowed directions) the Jacobian is
    /// always checked: velocity constraints make families of equilibria along
    /// directions the motion at rest cannot take.
    fn possibly_degenerate(&self, linearization: &Linearization, analysis: &StabilityAnalysis) -> bool {
        if analysis.zero_eigenvalues > 0 || linearization.basis.is_some() {
            return true;
        }
        let reference = (0..linearization.q.len()).fold(0.0_f64, |acc, a| {
            let mass = linearization.mass[(a, a)].abs();
            let coordinate = self.search_box.coords[a].scale;
            if mass > 0.0 { acc.max(self.equations.residual_scale[a] / (coordinate * mass)) } else { acc }
        });
        let smallest = analysis.eigenvalues.iter().fold(f64::INFINITY, |acc, &(re, im)| acc.min(re * re + im * im));
        smallest <= SUSPICION_RATIO * reference
    }

    /// The nearly-null structure of the scaled Jacobian at `q`, if it has singular
    /// values below [`NULL_TOLERANCE`] (relative to its largest, or to 1).
    fn null_structure(&mut self, q: &[f64]) -> Option<NullStructure> {
        let n = q.len();
        let mut jacobian = vec![0.0; n * n];
        self.equations.jacobian(q, &mut jacobian);
        if jacobian.iter().any(|j| !j.is_finite()) {
            return None;
        }
        // The Jacobian of the scaled equations in scaled coordinates.
        let scales: Vec<f64> = self.search_box.coords.iter().map(|c| c.scale).collect();
        let scaled = DMatrix::from_fn(n, n, |a, b| jacobian[a * n + b] * scales[b]);
        let svd = SVD::try_new(scaled, true, true, f64::EPSILON, 200 + 60 * n)?;
        let (u, v_t) = (svd.u?, svd.v_t?);
        let largest = svd.singular_values.iter().fold(0.0_f64, |acc, &s| acc.max(s));
        let threshold = NULL_TOLERANCE * largest.max(1.0);
        let mut null = NullStructure { directions: Vec::new(), correction: DMatrix::zeros(n, n) };
        for j in (0..n).filter(|&j| svd.singular_values[j] <= threshold) {
            let sigma = svd.singular_values[j];
            null.directions.push(v_t.row(j).transpose());
            // Undo the scaling: ∂Fₐ/∂q_b = J̃ₐ_b · scale(Fₐ) / scale(q_b).
            for a in 0..n {
                for b in 0..n {
                    null.correction[(a, b)] +=
                        sigma * u[(a, j)] * v_t[(j, b)] * self.equations.residual_scale[a] / scales[b];
                }
            }
        }
        (!null.directions.is_empty()).then_some(null)
    }

    /// The stability at a degenerate equilibrium, with the nearly-null part of ∂F/∂q
    /// removed (so that round-off-sized stiffness counts as exactly zero).
    /// At a member of a family of equilibria, `family` is its dimension (see
    /// [`analyze_in_family`]); 0 at an isolated point.
    fn degenerate_analysis(&mut self, q: &[f64], family: usize) -> Result<Option<StabilityAnalysis>, AnalysisError> {
        let mut linearization = linearize(&mut *self.equations.system, q)?;
        if let Some(null) = self.null_structure(q) {
            let k_max = linearization.stiffness.amax();
            let symmetric =
                (&linearization.stiffness - linearization.stiffness.transpose()).amax() <= SYMMETRY_TOLERANCE * k_max;
            // K = −∂F/∂q, so removing part of ∂F/∂q adds it to K.
            linearization.stiffness += &null.correction;
            if symmetric {
                linearization.stiffness = (&linearization.stiffness + linearization.stiffness.transpose()) * 0.5;
            }
        }
        let analysis = analyze_in_family(&linearization, family);
        Ok(self.settle(linearization, analysis)?.map(|(_, analysis)| analysis))
    }

    /// [`snap`] with this search's equations and box.
    fn snap(&mut self, q: &mut [f64], tolerance: f64) {
        snap(&mut self.equations, &self.search_box, q, tolerance);
    }

    /// Whether `q` lies on `branch` (its offset across the branch is within the degenerate tolerance).
    fn on_branch(&self, branch: &Branch, q: &[f64]) -> bool {
        if let Some(curve) = &branch.curve {
            return curve.points.iter().any(|p| self.search_box.within(p, q, CURVE_TOLERANCE));
        }
        let mut delta = DVector::from_vec(self.search_box.scaled_difference(q, &branch.q));
        for t in &branch.tangent {
            let along = t.dot(&delta);
            delta -= t * along;
        }
        delta.amax() <= DEGENERATE_TOLERANCE
    }

    /// Whether a path of equilibria joins `a` to `b` (a family's point to a
    /// new point with the same eigenvalues: one curved surface whose planes
    /// missed the new point): from `a`, steps toward `b` of
    /// 1/[`CONNECTION_STEPS`] of their distance, each pulled back
    /// onto the equilibria by Newton (halved, down to a sixteenth, where
    /// Newton fails or jumps further than twice the step), until within
    /// [`CONNECTION_TOLERANCE`] of `b`.
    fn connected(&mut self, a: &[f64], b: &[f64]) -> bool {
        let longest = self.search_box.distance(a, b) / CONNECTION_STEPS as f64;
        let mut step = longest;
        let mut at = a.to_vec();
        for _ in 0..8 * CONNECTION_STEPS {
            let rest = self.search_box.scaled_difference(b, &at);
            let left = rest.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            if left <= CONNECTION_TOLERANCE {
                return true;
            }
            let t = (step / left).min(1.0);
            let start: Vec<f64> =
                (0..at.len()).map(|i| at[i] + t * rest[i] * self.search_box.coords[i].scale).collect();
            // A step counts when Newton pulled it back by less than twice its
            // length: no jump to another family (a walk that makes no
            // progress ends after its steps are used up).
            let pulled = converge(&mut self.equations, &self.search_box, &self.newton, &start)
                .filter(|q| self.search_box.distance(q, &start) <= 2.0 * step);
            match pulled {
                Some(q) => {
                    at = q;
                    step = (2.0 * step).min(longest);
                }
                None if step > longest / 16.0 => step /= 2.0,
                None => return false,
            }
        }
        false
    }

    /// Tests the null directions of ∂F/∂q at `q` for a family of equilibria.
    fn probe_continuum(&mut self, q: &[f64], null: &NullStructure) -> Result<Option<Branch>, AnalysisError> {
        let n = q.len();
        let scales: Vec<f64> = self.search_box.coords.iter().map(|c| c.scale).collect();
        let mut tangent: Vec<DVector<f64>> = Vec::new();
        for direction in &null.directions {
            let probe: Vec<f64> = (0..n).map(|a| q[a] + PROBE_DISTANCE * direction[a] * scales[a]).collect();
            let Ok(solution) = newton::solve(&mut self.equations, &probe, &self.newton) else { continue };
            let mut moved = DVector::from_vec(self.search_box.scaled_difference(&solution.x, q));
            if moved.norm() < 0.5 * PROBE_DISTANCE {
                continue;
            }
            moved /= moved.norm();
            for t in &tangent {
                let along = t.dot(&moved);
                moved -= t * along;
            }
            if moved.norm() >= 0.3 {
                let unit = &moved / moved.norm();
                tangent.push(unit);
            }
        }
        if tangent.is_empty() {
            return Ok(None);
        }
        if let [direction] = tangent.as_slice() {
            let traced = trace_family(&mut self.equations, &self.search_box, &self.newton, q, direction);
            if let Some(branch) = self.curved_branch(q, direction, traced)? {
                return Ok(Some(branch));
            }
        }
        // The point of a straight family nearest the origin (angles as their normalized values).
        let mut scaled_q = DVector::from_fn(n, |a, _| {
            let c = &self.search_box.coords[a];
            (if c.is_angle { normalize_angle(q[a]) } else { q[a] }) / c.scale
        });
        for t in &tangent {
            let along = t.dot(&scaled_q);
            scaled_q -= t * along;
        }
        let mut representative: Vec<f64> = (0..n).map(|a| scaled_q[a] * scales[a]).collect();
        self.search_box.normalize(&mut representative);
        self.snap(&mut representative, SNAP_TOLERANCE);
        if self.equations.scaled_residual(&representative) > VERIFY_TOLERANCE {
            representative = q.to_vec();
        }
        let Some(analysis) = self.degenerate_analysis(&representative, tangent.len())? else { return Ok(None) };
        Ok(Some(Branch { q: representative, analysis, tangent, curve: None }))
    }

    /// A curved family from its trace through `q`; `None` when the trace stays on
    /// the line through `q` along `direction` (a straight family).
    fn curved_branch(
        &mut self,
        q: &[f64],
        direction: &DVector<f64>,
        traced: Trace,
    ) -> Result<Option<Branch>, AnalysisError> {
        let straight = traced.points.iter().all(|p| {
            let mut delta = DVector::from_vec(self.search_box.scaled_difference(p, q));
            let along = direction.dot(&delta);
            delta -= direction * along;
            delta.amax() <= DEGENERATE_TOLERANCE
        });
        if straight {
            return Ok(None);
        }
        // The representative: the traced point nearest the origin (angles as
        // their normalized values), each coordinate's origin moved into its
        // search range when the range leaves 0 out (a unit quaternion's q.w
        // searched in 0.9..1.1 is nearest its origin at q.w = 1).
        let size = |p: &[f64]| -> f64 {
            p.iter()
                .zip(&self.search_box.coords)
                .map(|(&x, c)| {
                    let origin = if c.is_angle || !c.given { 0.0 } else { 0.0_f64.clamp(c.lo, c.hi) };
                    ((normalize_angle_if(x, c.is_angle) - origin) / c.scale).powi(2)
                })
                .sum()
        };
        let nearest = traced.points.iter().min_by(|a, b| size(a).total_cmp(&size(b))).cloned();
        let mut representative = nearest.unwrap_or_else(|| q.to_vec());
        self.snap(&mut representative, SNAP_TOLERANCE);
        let tangent = match self.null_structure(&representative) {
            Some(null) if null.directions.len() == 1 => null.directions,
            _ => vec![direction.clone()],
        };
        let Some(analysis) = self.degenerate_analysis(&representative, tangent.len())? else { return Ok(None) };
        let curve = Curve { points: traced.points, closed: traced.closed };
        Ok(Some(Branch { q: representative, analysis, tangent, curve: Some(curve) }))
    }

    /// Sorts and packages the results.
    fn finish(self) -> EquilibriumSet {
        let Search { mut points, mut branches, mut singular, search_box, .. } = self;
        points.sort_by(|a, b| order(&a.q, a.analysis.stability, &b.q, b.analysis.stability));
        branches.sort_by(|a, b| order(&a.q, a.analysis.stability, &b.q, b.analysis.stability));
        singular.sort_by(|a, b| lexicographic(a, b));
        let continuum = (!branches.is_empty()).then(|| {
            let branches: Vec<ContinuumBranch> = branches
                .into_iter()
                .map(|b| {
                    let free_coords: Vec<usize> =
                        (0..b.q.len()).filter(|&a| b.tangent.iter().map(|t| t[a] * t[a]).sum::<f64>() > 1e-6).collect();
                    let tangent = b
                        .tangent
                        .iter()
                        .map(|t| {
                            let v: Vec<f64> = (0..t.len()).map(|a| t[a] * search_box.coords[a].scale).collect();
                            let largest = v.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
                            let lead = v.iter().position(|x| x.abs() >= (1.0 - 1e-9) * largest).unwrap_or(0);
                            let pivot = v.get(lead).copied().filter(|p| *p != 0.0).unwrap_or(1.0);
                            v.iter().map(|x| x / pivot).collect()
                        })
                        .collect();
                    ContinuumBranch {
                        representative: equilibrium(b.q, b.analysis),
                        free_coords,
                        tangent,
                        curve: b.curve,
                    }
                })
                .collect();
            let mut free_coords: Vec<usize> = branches.iter().flat_map(|b| b.free_coords.iter().copied()).collect();
            free_coords.sort_unstable();
            free_coords.dedup();
            Continuum { free_coords, branches }
        });
        EquilibriumSet {
            points: points.into_iter().map(|c| equilibrium(c.q, c.analysis)).collect(),
            continuum,
            singular,
        }
    }
}

/// Whether two analyses have the same eigenvalues (to 10⁻⁶ of their scale):
/// the points of a family related by a symmetry do.
fn same_eigenvalues(a: &StabilityAnalysis, b: &StabilityAnalysis) -> bool {
    let scale = a.eigenvalues.iter().chain(&b.eigenvalues).fold(0.0_f64, |m, &(re, im)| m.max(re.hypot(im)));
    a.eigenvalues.len() == b.eigenvalues.len()
        && a.eigenvalues
            .iter()
            .zip(&b.eigenvalues)
            .all(|(x, y)| (x.0 - y.0).hypot(x.1 - y.1) <= 1e-6 * scale.max(1e-300))
}

/// An angle mapped into (−π, π]; any other coordinate as it is.
/// Newton from `start` on the scaled static equations; the normalized,
/// verified solution inside the box, if any.
fn converge<S: MechanicalSystem + ?Sized>(
    equations: &mut StaticForcing<'_, S>,
    search_box: &SearchBox,
    newton: &NewtonOptions,
    start: &[f64],
) -> Option<Vec<f64>> {
    let solution = newton::solve(equations, start, newton).ok()?;
    let mut q = solution.x;
    search_box.normalize(&mut q);
    let verified = equations.scaled_residual(&q) <= VERIFY_TOLERANCE;
    (verified && search_box.accepts(&q)).then_some(q)
}

/// What one start gives on its own, whatever the other starts found: the
/// point Newton converges to and that point snapped ([`SNAP_TOLERANCE`]),
/// with the linearization and analysis at the snapped point when
/// `with_analysis` (else they are left to [`Search::record`], which needs
/// them only for a new point). `None` when Newton finds no point.
pub(super) fn refine<S: MechanicalSystem + ?Sized>(
    equations: &mut StaticForcing<'_, S>,
    search_box: &SearchBox,
    newton: &NewtonOptions,
    start: &[f64],
    with_analysis: bool,
) -> Option<Refined> {
    let converged = converge(equations, search_box, newton, start)?;
    let mut snapped = converged.clone();
    snap(equations, search_box, &mut snapped, SNAP_TOLERANCE);
    let analysis = with_analysis.then(|| analyzed(&mut *equations.system, &snapped));
    Some(Refined { converged, snapped, analysis })
}

/// The linearization at `q` and its analysis (whose failure, such as a
/// singular M, is for the caller to judge).
fn analyzed<S: MechanicalSystem + ?Sized>(system: &mut S, q: &[f64]) -> Result<Analyzed, AnalysisError> {
    let linearization = linearize(system, q)?;
    let analysis = analyze(&linearization);
    Ok((linearization, analysis))
}

/// Snaps coordinates within `tolerance` scales of 0 (or an angle of π) onto it,
/// keeping the snap only if the residual stays verified: all at once when
/// that works, otherwise one coordinate at a time.
fn snap<S: MechanicalSystem + ?Sized>(
    equations: &mut StaticForcing<'_, S>,
    search_box: &SearchBox,
    q: &mut [f64],
    tolerance: f64,
) {
    let mut snaps: Vec<(usize, f64)> = Vec::new();
    for (a, c) in search_box.coords.iter().enumerate() {
        let targets: &[f64] = if c.is_angle { &[0.0, PI] } else { &[0.0] };
        for &target in targets {
            let offset = coordinate_difference(q[a], target, c.is_angle) / c.scale;
            if q[a] != target && offset.abs() <= tolerance {
                snaps.push((a, target));
            }
        }
    }
    if snaps.is_empty() {
        return;
    }
    let original = q.to_vec();
    for &(a, target) in &snaps {
        q[a] = target;
    }
    if equations.scaled_residual(q) <= VERIFY_TOLERANCE {
        return;
    }
    q.copy_from_slice(&original);
    for &(a, target) in &snaps {
        let old = q[a];
        q[a] = target;
        if equations.scaled_residual(q) > VERIFY_TOLERANCE {
            q[a] = old;
        }
    }
}

fn normalize_angle_if(x: f64, is_angle: bool) -> f64 {
    if is_angle { normalize_angle(x) } else { x }
}

/// Packages a configuration and its analysis.
fn equilibrium(q: Vec<f64>, analysis: StabilityAnalysis) -> Equilibrium {
    Equilibrium {
        q,
        stability: analysis.stability,
        eigenvalues: analysis.eigenvalues,
        frequencies: analysis.frequencies,
    }
}

/// Stable before marginal before unstable, then lexicographic by coordinates.
fn order(p: &[f64], p_stability: Stability, q: &[f64], q_stability: Stability) -> std::cmp::Ordering {
    p_stability.cmp(&q_stability).then_with(|| lexicographic(p, q))
}

/// Lexicographic order of coordinate vectors.
fn lexicographic(p: &[f64], q: &[f64]) -> std::cmp::Ordering {
    p.iter().zip(q).map(|(a, b)| a.total_cmp(b)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
}

/// The natural size of each searched coordinate: the largest parameter
/// magnitude, or the coordinate's initial value if that is larger, or 1
/// (what [`SearchOptions`]' default region is scaled by).
pub fn coordinate_scales(params: &[f64], init: impl Iterator<Item = f64>) -> Vec<f64> {
    let largest = params.iter().filter(|p| p.is_finite()).fold(0.0_f64, |acc, p| acc.max(p.abs()));
    init.map(|x| {
        let s = if x.is_finite() { largest.max(x.abs()) } else { largest };
        if s > 0.0 { s } else { 1.0 }
    })
    .collect()
}
