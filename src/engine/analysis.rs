//! `equilibria` and `modes`: the model, or its Routh reduction when it has
//! cyclic coordinates, compiled into a
//! [`MechanicalSystem`](crate::analysis::MechanicalSystem), searched for
//! equilibria (steady motions), and linearized for normal modes. A model
//! with constraints is analyzed on its constraint manifold
//! ([`OnManifold`]).
//!
//! The compiled kernels are kept until the model or a held momentum
//! changes (parameters are passed at each call, so a new `g` recompiles
//! nothing), and so is the last search, so that `modes` after `equilibria`
//! does not search again.

use crate::Error;
use crate::analysis::{
    self, AnalysisError, CompiledMechanics, ConstrainedSystem, Equilibrium, EquilibriumSet, MechanicalSystem,
    OnManifold, Reduction, SearchOptions, Stability,
};
use crate::derive::conservation::{TimeDependent, time_dependence};
use crate::derive::{StateValues, System};
use crate::syntax::diagnostic::format_number;

use super::Engine;
use super::domains::coordinate_domains;
use super::error::{EngineError, NoEquilibrium, TimeDependence};
use super::report::{EquilibriaReport, EquilibriumRow, FamilyRow, ModesReport};
use super::settings::SearchSettings;

/// What the analyses keep between requests; dropped with the model.
#[derive(Clone, Default)]
pub(super) struct Prepared {
    /// The reduced and compiled system for the held momenta last asked for.
    pub(super) system: Option<PreparedSystem>,
    /// The whole model compiled (cyclic coordinates kept), for `linearize` and `modes … full`.
    pub(super) whole: Option<CompiledMechanics>,
}

/// A model ready for analysis: reduced (if it has cyclic coordinates) and compiled.
#[derive(Clone)]
pub(super) struct PreparedSystem {
    /// The held momenta it was built for, bit for bit.
    key: Vec<u64>,
    /// The Routh reduction, when there are cyclic coordinates.
    pub(super) reduction: Option<Reduction>,
    /// The compiled kernels; `None` when every coordinate is cyclic.
    pub(super) mechanics: Option<CompiledMechanics>,
    /// The names of the searched coordinates.
    pub(super) coordinates: Vec<String>,
    /// The names of the cyclic coordinates.
    cyclic: Vec<String>,
    /// The parameter values and coordinate scales the kernels were last given, bit for bit.
    values: Vec<u64>,
    /// The last search: its options, the `values` it ran with, and its result.
    last_search: Option<(SearchOptions, Vec<u64>, EquilibriumSet)>,
}

impl Engine {
    /// The equilibria of the model, or its steady motions when it has
    /// cyclic coordinates (their momenta held as in `settings`, else as in
    /// the initial state), with stability, frequencies and, for a model with
    /// constraints, the multipliers at rest.
    ///
    /// # Errors
    ///
    /// [`EngineError::NotAutonomous`] for a model that depends on time,
    /// [`EngineError::UnknownCoordinate`] or [`EngineError::CyclicSearched`]
    /// for a bad range, [`EngineError::NotCyclicMomentum`] or
    /// [`EngineError::UndefinedMomentum`] for a bad momentum, and
    /// [`Error::Analysis`], [`Error::Reduction`], [`Error::Jit`] when the
    /// search cannot be carried out.
    pub fn equilibria(&mut self, settings: &SearchSettings) -> Result<EquilibriaReport, Error> {
        self.require_autonomous("equilibria")?;
        self.check_search(settings)?;
        let params = self.parameter_values();
        let momenta = self.held_momenta(settings)?;
        self.prepare(&momenta)?;
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        let system = loaded.system.clone();
        let prepared = loaded.derived.analysis.system.as_mut().ok_or(EngineError::NoModel)?;
        let Some(mechanics) = prepared.mechanics.as_mut() else {
            // Every coordinate is cyclic: the one steady motion is uniform motion.
            let velocities = prepared.reduction.as_ref().map(|r| r.velocities_at(&[], &params)).unwrap_or_default();
            let point = Equilibrium {
                q: Vec::new(),
                stability: Stability::Stable,
                eigenvalues: Vec::new(),
                frequencies: Vec::new(),
            };
            return Ok(EquilibriaReport {
                coordinates: Vec::new(),
                cyclic: prepared.cyclic.clone(),
                momenta,
                constraints: Vec::new(),
                points: vec![EquilibriumRow { point, velocities, multipliers: Vec::new() }],
                families: Vec::new(),
                singular: Vec::new(),
                units: None,
            });
        };
        let mut options = SearchOptions::default();
        for (name, lo, hi) in &settings.ranges {
            if let Some(a) = prepared.coordinates.iter().position(|c| c == name) {
                options = options.with_range(a, *lo, *hi);
            }
        }
        let domains = coordinate_domains(&system, &params)?;
        for (a, name) in prepared.coordinates.iter().enumerate() {
            let Some(c) = system.model.coord_index(name) else { continue };
            let (Some(domain), Some(declared)) = (domains[c], &system.model.coords[c].domain) else { continue };
            if let Some((_, lo, hi)) = settings.ranges.iter().find(|(n, _, _)| n == name)
                && domain.cut(*lo, *hi).is_none()
            {
                let (lo, hi) = (domain.lo, domain.hi);
                let name = name.clone();
                return Err(EngineError::EmptyDomain { name, lo, hi, range_given: true, span: declared.span }.into());
            }
            options = options.with_domain(a, domain);
        }
        let set = match &prepared.last_search {
            Some((o, values, set)) if *o == options && *values == prepared.values => set.clone(),
            _ => {
                let set = on_manifold(mechanics, |system| analysis::find_equilibria(system, &options)).map_err(
                    |e| match e {
                        AnalysisError::UndefinedEverywhere { kernel, q } => {
                            EngineError::UndefinedEverywhere { kernel, at: assignments(&prepared.coordinates, &q) }
                                .into()
                        }
                        other => Error::from(other),
                    },
                )?;
                prepared.last_search = Some((options, prepared.values.clone(), set.clone()));
                set
            }
        };
        let forces = analysis::multipliers_at_rest(mechanics, &set);
        Ok(report_of(prepared, &system, set, forces, momenta, &params))
    }

    /// The normal modes about equilibrium `number` (1-based) of the search
    /// with `settings`, or about the first stable one (else the first
    /// marginal one).
    ///
    /// # Errors
    ///
    /// As [`Engine::equilibria`], and [`EngineError::NoEquilibrium`] when
    /// there is no such equilibrium or no default one,
    /// [`EngineError::EveryCoordinateCyclic`] when no coordinate is left.
    pub fn modes(&mut self, settings: &SearchSettings, number: Option<usize>) -> Result<ModesReport, Error> {
        self.require_autonomous("modes")?;
        let report = self.equilibria(settings)?;
        let (index, q, on_family) = choose_equilibrium(&report, number)?;
        let velocities = if on_family {
            report.families[index - report.points.len()].velocities.clone()
        } else {
            report.points[index].velocities.clone()
        };
        let (q0, v0) = self.initial_state()?;
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        let prepared = loaded.derived.analysis.system.as_mut().ok_or(EngineError::NoModel)?;
        let kept = prepared.reduction.as_ref().map(|r| r.kept.clone());
        let Some(mechanics) = prepared.mechanics.as_mut() else {
            return Err(EngineError::EveryCoordinateCyclic.into());
        };
        let modes = on_manifold(mechanics, |system| analysis::normal_modes(system, &q))?;
        let kept = |a: usize| kept.as_ref().and_then(|k| k.get(a).copied()).unwrap_or(a);
        let decomposition = super::linearize::decompose(mechanics, &modes, (&q0, &v0), &[], kept)?;
        Ok(ModesReport {
            number: index + 1,
            on_family,
            coordinates: report.coordinates,
            cyclic: report.cyclic,
            momenta: report.momenta,
            velocities,
            modes,
            full: false,
            decomposition,
            units: report.units,
        })
    }

    /// The full state (q, q') of equilibrium `number` (1-based) of the search
    /// with `settings`: the searched coordinates as listed, the cyclic ones
    /// at their initial positions moving with the steady velocities, every
    /// other velocity zero; with the multipliers at rest of a constrained model.
    ///
    /// # Errors
    ///
    /// As [`Engine::equilibria`], and [`EngineError::NoEquilibrium`] when
    /// there is no such equilibrium.
    pub(super) fn equilibrium_state(
        &mut self,
        settings: &SearchSettings,
        number: usize,
    ) -> Result<(Vec<f64>, Vec<f64>, Option<Vec<f64>>), Error> {
        self.require_autonomous("print … at equilibrium")?;
        let report = self.equilibria(settings)?;
        let (index, searched, on_family) = choose_equilibrium(&report, Some(number))?;
        let (velocities, multipliers) = if on_family {
            let family = &report.families[index - report.points.len()];
            (&family.velocities, &family.multipliers)
        } else {
            (&report.points[index].velocities, &report.points[index].multipliers)
        };
        let (mut q, _) = self.initial_state()?;
        let mut v = vec![0.0; q.len()];
        let model = &self.loaded()?.system.model;
        for (name, &x) in report.coordinates.iter().zip(&searched) {
            if let Some(c) = model.coord_index(name) {
                q[c] = x;
            }
        }
        for (name, &x) in report.cyclic.iter().zip(velocities) {
            if let Some(c) = model.coord_index(name) {
                v[c] = x;
            }
        }
        Ok((q, v, (!report.constraints.is_empty()).then(|| multipliers.clone())))
    }

    /// Fails when the model depends on time explicitly, naming what does
    /// (`command` is what needs it, for the message).
    ///
    /// # Errors
    ///
    /// [`EngineError::NotAutonomous`], [`EngineError::NoModel`].
    pub fn require_autonomous(&self, command: &'static str) -> Result<(), EngineError> {
        let system = &self.loaded()?.system;
        let cause = match time_dependence(system) {
            None => return Ok(()),
            Some(TimeDependent::Lagrangian) => TimeDependence::Lagrangian(system.model.lagrangian_span),
            Some(TimeDependent::Constraint(k)) => {
                let c = &system.constraints[k];
                TimeDependence::Constraint(c.name.clone(), c.span)
            }
            Some(TimeDependent::Force) => TimeDependence::Force(system.model.lagrangian_span),
        };
        Err(EngineError::NotAutonomous { command, cause })
    }

    /// The names of the coordinates reduced away for steady motions.
    pub fn cyclic_coordinates(&self) -> Vec<String> {
        let Some(loaded) = &self.loaded else { return Vec::new() };
        let system = &loaded.system;
        analysis::reducible_coordinates(system).into_iter().map(|c| system.model.coords[c].name.clone()).collect()
    }

    /// Checks the ranges and momenta of a search against the model.
    pub(super) fn check_search(&self, settings: &SearchSettings) -> Result<(), EngineError> {
        let cyclic = self.cyclic_coordinates();
        for (name, lo, hi) in &settings.ranges {
            self.check_searchable(name, &cyclic)?;
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(EngineError::EmptyRange { lo: *lo, hi: *hi });
            }
        }
        for (name, _) in &settings.momenta {
            if !cyclic.contains(name) {
                return Err(EngineError::NotCyclicMomentum { name: format!("p_{name}"), cyclic });
            }
        }
        Ok(())
    }

    /// Fails unless `name` is a coordinate that is searched (not one of `cyclic`).
    ///
    /// # Errors
    ///
    /// [`EngineError::UnknownCoordinate`], [`EngineError::CyclicSearched`].
    pub fn check_searchable(&self, name: &str, cyclic: &[String]) -> Result<(), EngineError> {
        let model = &self.loaded()?.system.model;
        if model.coord_index(name).is_none() {
            return Err(EngineError::UnknownCoordinate {
                name: name.to_string(),
                coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
            });
        }
        if cyclic.iter().any(|c| c == name) {
            return Err(EngineError::CyclicSearched { name: name.to_string() });
        }
        Ok(())
    }

    /// The momentum held for each cyclic coordinate: as given, else its value in the initial state.
    pub(super) fn held_momenta(&self, settings: &SearchSettings) -> Result<Vec<f64>, EngineError> {
        let params = self.parameter_values();
        let (q, v) = self.initial_state()?;
        let loaded = self.loaded()?;
        let system = &loaded.system;
        let at = StateValues { t: 0.0, params: &params, q: &q, v: &v, acc: None, multipliers: None };
        let mut momenta = Vec::new();
        for c in analysis::reducible_coordinates(system) {
            let name = &system.model.coords[c].name;
            let given = settings.momenta.iter().rev().find(|(n, _)| n == name).map(|(_, p)| *p);
            let value = given.unwrap_or_else(|| loaded.valuation.eval(&system.model.arena, system.momenta[c], &at));
            if !value.is_finite() {
                return Err(EngineError::UndefinedMomentum { coordinate: name.clone() });
            }
            momenta.push(value);
        }
        Ok(momenta)
    }

    /// Reduces and compiles the model for these held momenta, unless that is
    /// cached; in either case brings parameters and coordinate scales up to date.
    pub(super) fn prepare(&mut self, momenta: &[f64]) -> Result<(), Error> {
        let key: Vec<u64> = momenta.iter().map(|p| p.to_bits()).collect();
        let params = self.parameter_values();
        let (init_q, _) = self.initial_state()?;
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        let system = &loaded.system;
        if let Some(row) = system.multiplier_force_at_rest() {
            return Err(EngineError::MultiplierForceAtRest { constraint: row.name.clone(), span: row.span }.into());
        }
        let domains = coordinate_domains(system, &params)?;
        let analysis = &mut loaded.derived.analysis;
        if analysis.system.as_ref().is_none_or(|p| p.key != key) {
            let cyclic_indices = analysis::reducible_coordinates(system);
            let reduction = if cyclic_indices.is_empty() {
                None
            } else {
                Some(analysis::reduce(system, &cyclic_indices, momenta)?)
            };
            let searched: Option<&System> = match &reduction {
                Some(r) => r.system.as_ref(),
                None => Some(system),
            };
            let mechanics = match searched {
                Some(s) => Some(CompiledMechanics::compile(s, params.clone(), Vec::new())?),
                None => None,
            };
            let coordinates =
                searched.map(|s| s.model.coords.iter().map(|c| c.name.clone()).collect()).unwrap_or_default();
            let cyclic = cyclic_indices.iter().map(|&c| system.model.coords[c].name.clone()).collect();
            analysis.system = Some(PreparedSystem {
                key,
                reduction,
                mechanics,
                coordinates,
                cyclic,
                values: Vec::new(),
                last_search: None,
            });
        }
        let prepared = analysis.system.as_mut().ok_or(EngineError::NoModel)?;
        let kept: Vec<usize> = match &prepared.reduction {
            Some(r) => r.kept.clone(),
            None => (0..system.n_coords()).collect(),
        };
        let scales = search_scales(&domains, &params, &kept, &init_q);
        prepared.values = params.iter().chain(&scales).map(|x| x.to_bits()).collect();
        if let Some(m) = prepared.mechanics.as_mut() {
            m.set_values(params, scales);
        }
        Ok(())
    }
}

/// The natural size of each searched coordinate (`kept`, indices into the
/// model's): [`analysis::coordinate_scales`], except that a coordinate
/// confined to a bounded domain (a quaternion's component to −1..1) has no
/// scale larger than half its width.
pub(super) fn search_scales(
    domains: &[Option<crate::analysis::Domain>],
    params: &[f64],
    kept: &[usize],
    init_q: &[f64],
) -> Vec<f64> {
    let mut scales = analysis::coordinate_scales(params, kept.iter().map(|&a| init_q[a]));
    for (scale, &a) in scales.iter_mut().zip(kept) {
        if let Some(Some(d)) = domains.get(a)
            && d.lo.is_finite()
            && d.hi.is_finite()
            && d.hi > d.lo
        {
            *scale = scale.min(0.5 * (d.hi - d.lo));
        }
    }
    scales
}

/// Runs an analysis on the system as the analyses must see it: the compiled
/// model itself, or, when it has constraints, the model on its constraint
/// manifold.
pub(super) fn on_manifold<T>(
    mechanics: &mut CompiledMechanics,
    analysis: impl FnOnce(&mut dyn MechanicalSystem) -> T,
) -> T {
    if mechanics.n_constraints() > 0 { analysis(&mut OnManifold::new(mechanics)) } else { analysis(mechanics) }
}

/// Packages a search result with the steady-motion velocities and the
/// multipliers at rest; steady motions that do not carry the held momenta
/// are coordinate singularities.
fn report_of(
    prepared: &PreparedSystem,
    system: &System,
    set: EquilibriumSet,
    (point_forces, family_forces): (Vec<Vec<f64>>, Vec<Vec<f64>>),
    momenta: Vec<f64>,
    params: &[f64],
) -> EquilibriaReport {
    let velocities = |q: &[f64]| prepared.reduction.as_ref().map(|r| r.velocities_at(q, params)).unwrap_or_default();
    let mut singular = set.singular;
    let mut points = Vec::with_capacity(set.points.len());
    for (point, multipliers) in set.points.into_iter().zip(point_forces) {
        let v = velocities(&point.q);
        match &prepared.reduction {
            Some(reduction)
                if !reduction.carries_momenta(system, params, &point.q, &v)
                    || reduction.at_singularity(system, params, &point.q) =>
            {
                singular.push(point.q)
            }
            _ => points.push(EquilibriumRow { point, velocities: v, multipliers }),
        }
    }
    // One coordinate singularity found from many starts is listed once.
    let mut distinct: Vec<Vec<f64>> = Vec::with_capacity(singular.len());
    for q in singular {
        let same = |p: &Vec<f64>| {
            p.iter().zip(&q).all(|(a, b)| (a - b).abs() <= SAME_SINGULARITY * a.abs().max(b.abs()).max(1.0))
        };
        if !distinct.iter().any(same) {
            distinct.push(q);
        }
    }
    let singular = distinct;
    let branches = set.continuum.map(|c| c.branches).unwrap_or_default();
    let families = branches
        .into_iter()
        .zip(family_forces)
        .map(|(branch, multipliers)| FamilyRow {
            velocities: velocities(&branch.representative.q),
            branch,
            multipliers,
        })
        .collect();
    EquilibriaReport {
        coordinates: prepared.coordinates.clone(),
        cyclic: prepared.cyclic.clone(),
        momenta,
        constraints: system.constraints.iter().map(|c| c.name.clone()).collect(),
        points,
        families,
        singular,
        units: system.model.dimensions.as_ref().map(|d| {
            let velocities = prepared.cyclic.iter().map(|c| format!("{c}'"));
            d.units_of(prepared.coordinates.iter().cloned().chain(velocities))
        }),
    }
}

/// Coordinate singularities closer than this (relative to the coordinates'
/// size, or absolute below 1) are one point.
const SAME_SINGULARITY: f64 = 1e-6;

/// The equilibrium `modes` is about: (index in points-then-families, q, on a family).
pub(super) fn choose_equilibrium(
    report: &EquilibriaReport,
    number: Option<usize>,
) -> Result<(usize, Vec<f64>, bool), EngineError> {
    let n_points = report.points.len();
    let total = n_points + report.families.len();
    let at = |i: usize| -> (usize, Vec<f64>, bool) {
        if i < n_points {
            (i, report.points[i].point.q.clone(), false)
        } else {
            (i, report.families[i - n_points].branch.representative.q.clone(), true)
        }
    };
    let stability = |i: usize| {
        if i < n_points {
            report.points[i].point.stability
        } else {
            report.families[i - n_points].branch.representative.stability
        }
    };
    if let Some(n) = number {
        if n == 0 || n > total {
            return Err(EngineError::NoEquilibrium(NoEquilibrium::NoSuchNumber(n, total)));
        }
        return Ok(at(n - 1));
    }
    let chosen = (0..total)
        .find(|&i| stability(i) == Stability::Stable)
        .or_else(|| (0..total).find(|&i| stability(i) == Stability::Marginal));
    match chosen {
        Some(i) => Ok(at(i)),
        None if total == 0 && !report.singular.is_empty() => {
            let points = report.singular.iter().map(|q| assignments(&report.coordinates, q)).collect();
            Err(EngineError::NoEquilibrium(NoEquilibrium::OnlySingular(points)))
        }
        None if total == 0 => Err(EngineError::NoEquilibrium(NoEquilibrium::NoneFound)),
        None => Err(EngineError::NoEquilibrium(NoEquilibrium::AllUnstable)),
    }
}

/// `x = 1, y = 2`, with the numbers as tables print them.
fn assignments(names: &[String], values: &[f64]) -> String {
    names.iter().zip(values).map(|(n, &v)| format!("{n} = {}", format_number(v))).collect::<Vec<_>>().join(", ")
}
