//! `equilibria` and `modes` (SPEC §4): the model, or its Routh reduction
//! when it has cyclic coordinates, compiled into a [`MechanicalSystem`],
//! searched for equilibria (steady motions), and linearized for normal
//! modes. A model with constraints is analyzed on its constraint manifold
//! ([`OnManifold`]).
//!
//! The compiled kernels are kept between commands until the model or a held
//! momentum changes (parameters are passed at each call, so `set g = …`
//! recompiles nothing). `modes` uses the search settings of the last
//! `equilibria` command, so that its numbering is the one printed.

use crate::analysis::{
    self, AnalysisError, CompiledMechanics, ConstrainedSystem, Equilibrium, EquilibriumSet, MechanicalSystem,
    OnManifold, Reduction, SearchOptions, Stability,
};
use crate::derive::System;
use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::syntax::ast::{Assign, Command, Expr, SearchRange};
use crate::syntax::diagnostic::Diagnostic;
use crate::syntax::span::Span;

use super::Session;
use super::report::{EquilibriaReport, EquilibriumRow, FamilyRow, ModesReport, Report};

/// The settings of an equilibrium search, by name (as given in an `equilibria` command).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchSettings {
    /// Search ranges: coordinate name, lower end, upper end.
    pub ranges: Vec<(String, f64, f64)>,
    /// Held momenta: cyclic coordinate name (without `p_`), value.
    pub momenta: Vec<(String, f64)>,
}

/// What the analyses keep between commands; reset whenever the model changes.
#[derive(Default)]
pub(crate) struct AnalysisCache {
    /// The settings of the last `equilibria` command (used by `modes`).
    pub(crate) settings: SearchSettings,
    /// The compiled (possibly reduced) system.
    prepared: Option<Prepared>,
}

/// A model ready for analysis: reduced (if it has cyclic coordinates) and compiled.
struct Prepared {
    /// The held momenta it was built for, bit for bit.
    key: Vec<u64>,
    /// The Routh reduction, when there are cyclic coordinates.
    reduction: Option<Reduction>,
    /// The compiled kernels; `None` when every coordinate is cyclic.
    mechanics: Option<CompiledMechanics>,
    /// The names of the searched coordinates.
    coordinates: Vec<String>,
    /// The names of the cyclic coordinates.
    cyclic: Vec<String>,
    /// The parameter values and coordinate scales the kernels were last given, bit for bit.
    values: Vec<u64>,
    /// The last search: its options, the `values` it ran with, and its result
    /// (so that `modes` after `equilibria` does not search again).
    last_search: Option<(SearchOptions, Vec<u64>, EquilibriumSet)>,
}

impl Session {
    /// Runs `equilibria [x in a..b, …] [p_phi = v, …]`.
    pub(crate) fn equilibria_command(
        &mut self,
        ranges: &[SearchRange],
        momenta: &[Assign],
        cmd: &Command,
    ) -> Result<Report, Diagnostic> {
        self.require_autonomous(Some(cmd.span), "equilibria")?;
        let cyclic = self.cyclic_names();
        let mut settings = SearchSettings::default();
        for range in ranges {
            let name = &range.coord.name;
            self.check_searchable(name, range.coord.span, &cyclic)?;
            let lo = self.constant(&range.from, "a range end")?;
            let hi = self.constant(&range.to, "a range end")?;
            if lo >= hi {
                return Err(Diagnostic::error(
                    range.from.span.to(range.to.span),
                    format!("the range {lo}..{hi} for `{name}` is empty"),
                )
                .with_hint("write the lower end first, e.g. `x in -5..5`"));
            }
            settings.ranges.push((name.clone(), lo, hi));
        }
        for assign in momenta {
            let coord = self.held_momentum_coordinate(assign, &cyclic)?;
            let value = self.constant(&assign.value, "a momentum")?;
            settings.momenta.push((coord, value));
        }
        self.analysis.settings = settings.clone();
        let report = self.equilibria_report(&settings, Some(cmd.span))?;
        Ok(Report::Equilibria(report))
    }

    /// Runs `modes [N]`.
    pub(crate) fn modes_command(&mut self, number: &Option<Expr>, cmd: &Command) -> Result<Report, Diagnostic> {
        self.require_autonomous(Some(cmd.span), "modes")?;
        let number = match number {
            None => None,
            Some(e) => {
                let x = self.constant(e, "the equilibrium number")?;
                if x < 1.0 || x.fract() != 0.0 || x > 1e9 {
                    return Err(Diagnostic::error(e.span, format!("`{x}` is not an equilibrium number"))
                        .with_hint("`modes N` takes the number printed by `equilibria` (1, 2, …)"));
                }
                Some((x as usize, e.span))
            }
        };
        let settings = self.analysis.settings.clone();
        Ok(Report::Modes(self.modes_report(&settings, number, Some(cmd.span))?))
    }

    /// The equilibria (or steady motions) of the loaded model with the given
    /// settings; `span` locates errors (the command, or `None` from the CLI).
    pub fn equilibria_report(
        &mut self,
        settings: &SearchSettings,
        span: Option<Span>,
    ) -> Result<EquilibriaReport, Diagnostic> {
        self.require_autonomous(span, "equilibria")?;
        let params = self.parameter_values();
        let momenta = self.held_momenta(settings, span)?;
        self.prepare(&momenta, span)?;
        let prepared = self.prepared(span)?;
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
            });
        };
        let mut options = SearchOptions::default();
        for (name, lo, hi) in &settings.ranges {
            if let Some(a) = prepared.coordinates.iter().position(|c| c == name) {
                options = options.with_range(a, *lo, *hi);
            }
        }
        let set = match &prepared.last_search {
            Some((o, values, set)) if *o == options && *values == prepared.values => set.clone(),
            _ => {
                let set = on_manifold(mechanics, |system| analysis::find_equilibria(system, &options))
                    .map_err(|e| analysis_error(span, &e))?;
                prepared.last_search = Some((options, prepared.values.clone(), set.clone()));
                set
            }
        };
        let forces = constraint_forces(mechanics, &set);
        let system = self.system.as_ref().ok_or_else(|| located(span, "no model is loaded"))?;
        let prepared = self.analysis.prepared.as_ref().ok_or_else(|| located(span, "no model is loaded"))?;
        Ok(report_of(prepared, system, set, forces, momenta, &params))
    }

    /// The normal modes about equilibrium `number` (1-based, with the span it
    /// was written at) of the search with `settings`, or about the first
    /// stable one.
    pub fn modes_report(
        &mut self,
        settings: &SearchSettings,
        number: Option<(usize, Span)>,
        span: Option<Span>,
    ) -> Result<ModesReport, Diagnostic> {
        self.require_autonomous(span, "modes")?;
        let report = self.equilibria_report(settings, span)?;
        let (index, q, on_family) = choose_equilibrium(&report, number, span)?;
        let velocities = if on_family {
            report.families[index - report.points.len()].velocities.clone()
        } else {
            report.points[index].velocities.clone()
        };
        let prepared = self.prepared(span)?;
        let Some(mechanics) = prepared.mechanics.as_mut() else {
            return Err(located(span, "every coordinate is cyclic: no coordinate is left to oscillate")
                .with_hint("the steady motion is uniform; `equilibria` shows its velocities"));
        };
        let modes = on_manifold(mechanics, |system| analysis::normal_modes(system, &q))
            .map_err(|e| analysis_error(span, &e))?;
        Ok(ModesReport {
            number: index + 1,
            on_family,
            coordinates: report.coordinates,
            cyclic: report.cyclic,
            momenta: report.momenta,
            velocities,
            modes,
        })
    }

    /// Fails, saying so plainly, when the model depends on time explicitly.
    fn require_autonomous(&mut self, span: Option<Span>, command: &str) -> Result<(), Diagnostic> {
        let system = self.system.as_mut().ok_or_else(|| {
            located(span, "no model is loaded").with_hint("declare coordinates and a Lagrangian first, or `:load FILE`")
        })?;
        if system.autonomous {
            return Ok(());
        }
        let model = &mut system.model;
        let rate = model.arena.diff(model.lagrangian, model.time);
        let mut rng = Rng::new(17);
        let lagrangian_steady = is_identically_zero(&model.arena, rate, &mut |_, r| r.uniform(0.5, 2.0), &mut rng);
        // A constraint that moves with time (a wire turned at a given rate).
        let moving = system.constraints.iter().find(|c| {
            let rate = model.arena.diff(c.function, model.time);
            !is_identically_zero(&model.arena, rate, &mut |_, r| r.uniform(0.5, 2.0), &mut rng)
        });
        let (what, culprit) = match moving {
            _ if !lagrangian_steady => ("L depends on t".to_string(), Some((model.lagrangian_span, "the Lagrangian"))),
            Some(c) => (format!("the constraint `{}` depends on t", c.name), Some((c.span, "the constraint"))),
            None => ("a force depends on t".to_string(), None),
        };
        let message = format!("`{command}` needs a model without explicit time dependence, but {what}");
        let diagnostic = match (span, culprit) {
            (Some(s), Some((at, label))) => Diagnostic::error(s, message).with_label(at, label),
            (Some(s), None) => Diagnostic::error(s, message),
            (None, Some((at, _))) => Diagnostic::error(at, message),
            (None, None) => Diagnostic::error(model.lagrangian_span, message),
        };
        Err(diagnostic.with_hint(
            "a driven system has no equilibria or steady motions (states that stay put); \
             follow its motion with `simulate T` instead",
        ))
    }

    /// The names of the coordinates reduced away for steady motions.
    pub(super) fn cyclic_names(&self) -> Vec<String> {
        let Some(system) = self.system.as_ref() else { return Vec::new() };
        analysis::reducible_coordinates(system).into_iter().map(|c| system.model.coords[c].name.clone()).collect()
    }

    /// Checks that a search range names a coordinate that is searched.
    fn check_searchable(&self, name: &str, span: Span, cyclic: &[String]) -> Result<(), Diagnostic> {
        let system = self.system.as_ref().ok_or_else(|| Diagnostic::error(span, "no model is loaded"))?;
        if system.model.coord_index(name).is_none() {
            return Err(Diagnostic::error(span, format!("`{name}` is not a coordinate of the model"))
                .with_hint(format!("the coordinates are {}", list(system.model.coords.iter().map(|c| &c.name)))));
        }
        if cyclic.iter().any(|c| c == name) {
            return Err(Diagnostic::error(span, format!("`{name}` is cyclic, so it is not searched"))
                .with_hint(format!("steady motions hold its momentum fixed instead: `equilibria p_{name} = …`")));
        }
        Ok(())
    }

    /// The cyclic coordinate named by `p_<coord> = …`.
    pub(super) fn held_momentum_coordinate(&self, assign: &Assign, cyclic: &[String]) -> Result<String, Diagnostic> {
        let name = &assign.name.name;
        let coord = name.strip_prefix("p_").filter(|c| cyclic.iter().any(|x| x == c));
        match coord {
            Some(c) if !assign.velocity => Ok(c.to_string()),
            _ => {
                let hint = if cyclic.is_empty() {
                    "this model has no cyclic coordinate, so no momentum can be held; leave the `p_… = …` out"
                        .to_string()
                } else {
                    format!("the conserved momenta are {}", list(cyclic.iter().map(|c| format!("p_{c}"))))
                };
                Err(Diagnostic::error(assign.name.span, format!("`{name}` is not the momentum of a cyclic coordinate"))
                    .with_hint(hint))
            }
        }
    }

    /// The momentum held for each cyclic coordinate: as given, else its value in the initial state.
    pub(super) fn held_momenta(
        &mut self,
        settings: &SearchSettings,
        span: Option<Span>,
    ) -> Result<Vec<f64>, Diagnostic> {
        let params = self.parameter_values();
        let (q, v) = self.initial_state().ok_or_else(|| located(span, "no model is loaded"))?;
        let system = self.system.as_ref().ok_or_else(|| located(span, "no model is loaded"))?;
        let model = &system.model;
        let mut momenta = Vec::new();
        for c in analysis::reducible_coordinates(system) {
            let name = &model.coords[c].name;
            let given = settings.momenta.iter().rev().find(|(n, _)| n == name).map(|(_, p)| *p);
            let value = given.unwrap_or_else(|| momentum_at(system, c, &params, &q, &v));
            if !value.is_finite() {
                return Err(located(span, format!("the momentum p_{name} is undefined in the initial state"))
                    .with_hint(format!("give it a value: `equilibria p_{name} = …`, or change `init`")));
            }
            momenta.push(value);
        }
        Ok(momenta)
    }

    /// Reduces and compiles the model for these held momenta, unless that is cached;
    /// in either case brings parameters and coordinate scales up to date.
    fn prepare(&mut self, momenta: &[f64], span: Option<Span>) -> Result<(), Diagnostic> {
        let key: Vec<u64> = momenta.iter().map(|p| p.to_bits()).collect();
        let params = self.parameter_values();
        let (init_q, _) = self.initial_state().ok_or_else(|| located(span, "no model is loaded"))?;
        let system = self.system.as_ref().ok_or_else(|| located(span, "no model is loaded"))?;
        if self.analysis.prepared.as_ref().is_none_or(|p| p.key != key) {
            let cyclic_indices = analysis::reducible_coordinates(system);
            let reduction =
                if cyclic_indices.is_empty() { None } else { Some(reduction(system, &cyclic_indices, momenta, span)?) };
            let searched: Option<&System> = match &reduction {
                Some(r) => r.system.as_ref(),
                None => Some(system),
            };
            let mechanics = match searched {
                Some(s) => Some(
                    CompiledMechanics::compile(s, params.clone(), Vec::new())
                        .map_err(|e| located(span, e.to_string()))?,
                ),
                None => None,
            };
            let coordinates =
                searched.map(|s| s.model.coords.iter().map(|c| c.name.clone()).collect()).unwrap_or_default();
            let cyclic = cyclic_indices.iter().map(|&c| system.model.coords[c].name.clone()).collect();
            self.analysis.prepared = Some(Prepared {
                key,
                reduction,
                mechanics,
                coordinates,
                cyclic,
                values: Vec::new(),
                last_search: None,
            });
        }
        let system = self.system.as_ref().ok_or_else(|| located(span, "no model is loaded"))?;
        let prepared = self.analysis.prepared.as_mut().ok_or_else(|| located(span, "no model is loaded"))?;
        let kept: Vec<usize> = match &prepared.reduction {
            Some(r) => r.kept.clone(),
            None => (0..system.n_coords()).collect(),
        };
        let scales = coordinate_scales(&params, kept.iter().map(|&a| init_q[a]));
        prepared.values = params.iter().chain(&scales).map(|x| x.to_bits()).collect();
        if let Some(m) = prepared.mechanics.as_mut() {
            m.set_values(params, scales);
        }
        Ok(())
    }

    /// The prepared system (after [`Session::prepare`]).
    fn prepared(&mut self, span: Option<Span>) -> Result<&mut Prepared, Diagnostic> {
        self.analysis.prepared.as_mut().ok_or_else(|| located(span, "no model is loaded"))
    }
}

/// Runs an analysis on the system as the analyses must see it: the compiled
/// model itself, or, when it has constraints, the model on its constraint
/// manifold.
fn on_manifold<T>(mechanics: &mut CompiledMechanics, analysis: impl FnOnce(&mut dyn MechanicalSystem) -> T) -> T {
    if mechanics.n_constraints() > 0 { analysis(&mut OnManifold::new(mechanics)) } else { analysis(mechanics) }
}

/// The Routh reduction of `system` by the coordinates `cyclic` with their
/// momenta held at `momenta`, its failures as diagnostics at `span`.
pub(super) fn reduction(
    system: &System,
    cyclic: &[usize],
    momenta: &[f64],
    span: Option<Span>,
) -> Result<Reduction, Diagnostic> {
    analysis::reduce(system, cyclic, momenta).map_err(|e| match e {
        analysis::ReductionError::Derive(d) => d.to_diagnostic(),
        other => located(span, other.to_string())
            .with_hint("steady motions need a Lagrangian quadratic in the cyclic velocities"),
    })
}

/// The natural size of each searched coordinate: the largest parameter
/// magnitude, or the coordinate's initial value if that is larger, or 1.
fn coordinate_scales(params: &[f64], init: impl Iterator<Item = f64>) -> Vec<f64> {
    let largest = params.iter().filter(|p| p.is_finite()).fold(0.0_f64, |acc, p| acc.max(p.abs()));
    init.map(|x| {
        let s = if x.is_finite() { largest.max(x.abs()) } else { largest };
        if s > 0.0 { s } else { 1.0 }
    })
    .collect()
}

/// The momentum p_c = ∂L/∂q_c' of the full model at configuration `q` and velocities `v`, t = 0.
fn momentum_at(system: &System, c: usize, params: &[f64], q: &[f64], v: &[f64]) -> f64 {
    let model = &system.model;
    crate::symbolic::eval::eval(&model.arena, system.momenta[c], &mut |s| {
        if s == model.time {
            return 0.0;
        }
        if let Some(i) = model.params.iter().position(|p| p.symbol == s) {
            return params[i];
        }
        for (i, coord) in model.coords.iter().enumerate() {
            if s == coord.q {
                return q[i];
            }
            if s == coord.velocity {
                return v[i];
            }
        }
        f64::NAN
    })
}

/// Whether a steady motion of the reduced system at `kept_q` with cyclic
/// velocities `velocities` carries the held momenta. It does not where the
/// coordinates are singular (z-x-z Euler angles at θ = 0, where φ and ψ turn
/// about one axis): the cyclic velocities are then not determined by the
/// momenta, and what the reduction gives for them does not reproduce them.
fn carries_momenta(reduction: &Reduction, system: &System, params: &[f64], kept_q: &[f64], velocities: &[f64]) -> bool {
    let n = system.n_coords();
    let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
    for (&a, &x) in reduction.kept.iter().zip(kept_q) {
        q[a] = x;
    }
    for (&c, &w) in reduction.cyclic.iter().zip(velocities) {
        v[c] = w;
    }
    reduction.cyclic.iter().zip(&reduction.momenta).all(|(&c, &held)| {
        let p = momentum_at(system, c, params, &q, &v);
        let size = held.abs().max(reduction.momenta.iter().fold(0.0_f64, |m, x| m.max(x.abs())));
        p.is_finite() && (p - held).abs() <= MOMENTUM_TOLERANCE * size.max(f64::MIN_POSITIVE)
    })
}

/// The relative mismatch of a held momentum above which a steady motion does not carry it.
const MOMENTUM_TOLERANCE: f64 = 1e-6;

/// The multipliers at each point of `set`, then at each family's
/// representative (empty vectors without constraints, or where they are
/// not determined).
fn constraint_forces(mechanics: &mut CompiledMechanics, set: &EquilibriumSet) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let representatives: Vec<&[f64]> =
        set.continuum.iter().flat_map(|c| c.branches.iter().map(|b| b.representative.q.as_slice())).collect();
    if mechanics.n_constraints() == 0 {
        return (vec![Vec::new(); set.points.len()], vec![Vec::new(); representatives.len()]);
    }
    let mut system = OnManifold::new(mechanics);
    let mut at = |q: &[f64]| system.constraint_forces(q).unwrap_or_default();
    let points = set.points.iter().map(|p| at(&p.q)).collect();
    let families = representatives.into_iter().map(&mut at).collect();
    (points, families)
}

/// Packages a search result with the steady-motion velocities and the
/// multipliers at rest; steady motions that do not carry the held momenta
/// are coordinate singularities.
fn report_of(
    prepared: &Prepared,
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
            Some(reduction) if !carries_momenta(reduction, system, params, &point.q, &v) => singular.push(point.q),
            _ => points.push(EquilibriumRow { point, velocities: v, multipliers }),
        }
    }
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
    }
}

/// The equilibrium `modes` is about: (index in points-then-families, q, on a family).
fn choose_equilibrium(
    report: &EquilibriaReport,
    number: Option<(usize, Span)>,
    span: Option<Span>,
) -> Result<(usize, Vec<f64>, bool), Diagnostic> {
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
    if let Some((n, number_span)) = number {
        if n > total {
            let found = match total {
                0 => "no equilibria were found".to_string(),
                1 => "there is only 1 equilibrium".to_string(),
                k => format!("there are only {k} equilibria"),
            };
            return Err(Diagnostic::error(number_span, format!("no equilibrium number {n}: {found}"))
                .with_hint("`equilibria` lists them with their numbers"));
        }
        return Ok(at(n - 1));
    }
    let chosen = (0..total)
        .find(|&i| stability(i) == Stability::Stable)
        .or_else(|| (0..total).find(|&i| stability(i) == Stability::Marginal));
    match chosen {
        Some(i) => Ok(at(i)),
        None if total == 0 && !report.singular.is_empty() => {
            let points: Vec<String> =
                report.singular.iter().map(|q| super::output::text::assignments(&report.coordinates, q)).collect();
            Err(located(
                span,
                format!(
                    "the coordinates are singular at the only rest {} found ({}): the mass matrix is singular there, \
                     so small motions about {} cannot be described in these coordinates",
                    if points.len() == 1 { "point" } else { "points" },
                    points.join("; "),
                    if points.len() == 1 { "it" } else { "them" },
                ),
            )
            .with_hint(
                "choose coordinates that are regular there: z-x-z Euler angles are singular at theta = 0 and pi \
                 (phi and psi then turn about the same axis), so measure the tilt from an axis the body does not \
                 point along at rest; polar angles are singular at r = 0",
            ))
        }
        None if total == 0 => Err(located(span, "the model has no equilibrium to oscillate about")
            .with_hint("`equilibria` searches for them; give a range (`equilibria x in a..b`) to look elsewhere")),
        None => Err(located(span, "every equilibrium is unstable, so there is no default one for `modes`")
            .with_hint("`modes N` linearizes about equilibrium N of the `equilibria` list")),
    }
}

/// An analysis failure as a diagnostic.
fn analysis_error(span: Option<Span>, error: &AnalysisError) -> Diagnostic {
    located(span, error.to_string())
}

/// An error at `span`, or unlocated.
pub(super) fn located(span: Option<Span>, message: impl Into<String>) -> Diagnostic {
    match span {
        Some(s) => Diagnostic::error(s, message),
        None => Diagnostic::error_unlocated(message),
    }
}

/// `a`, `a and b`, `a, b and c`, with backticks.
fn list<S: AsRef<str>>(names: impl Iterator<Item = S>) -> String {
    let names: Vec<String> = names.map(|n| format!("`{}`", n.as_ref())).collect();
    match names.len() {
        0 => "none".to_string(),
        1 => names[0].clone(),
        k => format!("{} and {}", names[..k - 1].join(", "), names[k - 1]),
    }
}
