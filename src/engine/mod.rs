//! The engine: one model and everything known about it, behind typed
//! methods that take plain values and return typed reports.
//!
//! An [`Engine`] owns the [`Sources`] its model came from, the derived
//! [`System`] — frozen: a value after derivation, never changed, so that
//! printing, compiling and the analyses build what they need in scratch
//! arenas laid over it — the values given with [`Engine::set`] (resolved to
//! parameter and coordinate indices once), one cache of what was derived
//! from the system on demand (compiled kernels, the Hamiltonian, the
//! analyses' reduced systems), replaced as a whole when the model changes,
//! and the last trajectory.
//!
//! Its methods know nothing of commands or source spans: [`Engine::eom`],
//! [`Engine::simulate`], [`Engine::equilibria`], [`Engine::modes`],
//! [`Engine::potential`], … Long computations report progress to, and are
//! cancelled through, the caller's [`Monitor`](crate::Monitor) (a
//! [`CancelToken`](crate::CancelToken), or a
//! progress display). The engine never prints and reads no global state.
//! The command language of scripts and the REPL (the `session` stage) is a
//! thin layer over it.

mod analysis;
mod domains;
mod equations;
pub mod error;
mod events;
mod expression;
pub mod extremize;
mod inertia;
mod linearize;
mod lyapunov;
mod overlay;
mod portrait;
mod potential;
mod query;
pub mod report;
pub mod run;
mod section;
pub mod settings;
pub mod sweep;
pub mod sweep_table;

use std::sync::Arc;
use std::time::Instant;

use crate::Error;
use crate::derive::{System, Valuation};
use crate::model::{Model, NoFiles, SourceLoader};
use crate::simulation::Simulation;
use crate::syntax::ast::{Expr, Ident, Item};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::source::{SourceId, Sources};

pub use error::{ConstrainedFeature, EngineError, NoEquilibrium, TimeDependence, TrajectoryUse};
pub use expression::Expressions;
pub use extremize::{
    DEFAULT_EXTREMIZE_TOL, DEFAULT_MESH, ExtremizeError, ExtremizeSettings, IntegralSetting, PathEndSetting,
};
pub use lyapunov::{DEFAULT_LYAPUNOV_TIME, LYAPUNOV_INTERVALS};
pub use overlay::{DEFAULT_OVERLAY_GRID, MAX_OVERLAY_GRID, OverlayOrbit, OverlayReport, OverlaySettings};
pub use portrait::{AnimationFrames, EnergyPortrait, PhaseAxis, Rod};
pub use query::PrintPlace;
pub use report::*;
pub use run::TrajectoryTable;
pub use section::{DEFAULT_SECTION_TIME, SECTION_TIME_CAP, SectionSettings};
pub use settings::{EventSetting, PotentialSettings, RunSettings, SearchSettings};
pub use sweep::{DEFAULT_STEPS, Shard, SweepKind, SweepOutcome, SweepReport, SweepRow, SweepSettings, SweepTask};

/// What a name given to [`Engine::set`] stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// Parameter `i`, in declaration order.
    Parameter(usize),
    /// The initial value of coordinate `i`.
    Position(usize),
    /// The initial velocity of coordinate `i`.
    Velocity(usize),
}

/// One model and what is known about it (see the module documentation).
#[derive(Clone, Default)]
pub struct Engine {
    /// Every text seen (files, the stdlib, REPL lines), for diagnostics.
    sources: Sources,
    /// The model, once one is loaded.
    loaded: Option<Box<Loaded>>,
    /// The last simulation, kept also when it stopped early (and across
    /// model changes, as long as the number of coordinates is the same).
    last_run: Option<Simulation>,
    /// The last Lyapunov exponents, for `plot lyapunov`.
    last_lyapunov: Option<LyapunovReport>,
    /// The settings of the last run (`period` runs it again, watching the
    /// coordinate's turning points).
    last_settings: Option<RunSettings>,
    /// Seconds spent per stage, for `timing` in reports.
    timing: Timing,
    /// Values set on a model that was cleared by [`Engine::clear_model`],
    /// by name (`x'` for a velocity), for the next model to take up.
    held_values: Vec<(String, f64)>,
}

/// A loaded model: the frozen system, the values set, the derived cache.
#[derive(Clone)]
struct Loaded {
    system: Arc<System>,
    /// The slot of every symbol of the system.
    valuation: Valuation,
    /// Values given with `set`, by index.
    values: SetValues,
    /// Everything derived from the system on demand, dropped with it.
    derived: Derived,
}

/// The values given with `set`: `None` where the model's own applies.
#[derive(Clone, Debug, Default)]
struct SetValues {
    params: Vec<Option<f64>>,
    positions: Vec<Option<f64>>,
    velocities: Vec<Option<f64>>,
    /// Per `rotation` body, the orientation and ω last given with `set`, as written.
    rotations: Vec<[Option<Expr>; 2]>,
}

/// What is derived from a system on first use and kept until the model
/// changes (then it is replaced as a whole, never reset piece by piece).
#[derive(Clone, Default)]
struct Derived {
    compiled: Option<crate::simulation::CompiledSystem>,
    /// The inputs `compiled` is driven by (name, expression of t as text); empty for the model itself.
    compiled_inputs: Vec<(String, String)>,
    /// The same inputs as written (name, expression of t), so that
    /// expressions read on the run see them (`print u` after `simulate …
    /// with u = sin(t)` is sin(t), not the constant).
    driven_by: Vec<(String, crate::syntax::ast::Expr)>,
    hamiltonian: Option<crate::derive::Hamiltonian>,
    compiled_hamiltonian: Option<crate::simulation::CompiledHamiltonian>,
    analysis: analysis::Prepared,
    /// The compiled Taylor expansion of `compiled` (`method taylor`), for
    /// the parameter values (as bits) and the order it was made for.
    series: Option<(Vec<u64>, usize, crate::jit::Kernel)>,
}

impl Engine {
    /// An engine with no model.
    pub fn new() -> Engine {
        Engine::default()
    }

    /// Loads a model from source text (`use` finds the embedded stdlib
    /// only; see [`Engine::from_source_with`]). The text's commands, if any,
    /// are ignored.
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] for a text that is not a valid model (its
    /// `Display` shows each error at `name:line:column` with the source
    /// underlined), [`Error::Derive`] when the equations cannot be derived.
    pub fn from_source(name: &str, text: &str) -> Result<Engine, Error> {
        Engine::from_source_with(name, text, &mut NoFiles)
    }

    /// As [`Engine::from_source`], with `use` resolved by `loader`.
    pub fn from_source_with(name: &str, text: &str, loader: &mut dyn SourceLoader) -> Result<Engine, Error> {
        let mut engine = Engine::new();
        let id = engine.sources.add(name, text);
        engine.load_source(id, loader)?;
        Ok(engine)
    }

    /// The sources seen so far.
    pub fn sources(&self) -> &Sources {
        &self.sources
    }

    /// Adds a text under a display name (a path, or `<repl:N>`).
    pub fn add_source(&mut self, name: impl Into<String>, text: impl Into<String>) -> SourceId {
        self.sources.add(name, text)
    }

    /// Parses source `id` and loads its model statements (commands are
    /// ignored), replacing the model.
    ///
    /// # Errors
    ///
    /// As [`Engine::from_source`].
    pub fn load_source(&mut self, id: SourceId, loader: &mut dyn SourceLoader) -> Result<(), Error> {
        let start = Instant::now();
        let ast = crate::syntax::parse(&self.sources, id).map_err(|d| self.invalid(d))?;
        self.timing.parse = start.elapsed().as_secs_f64();
        self.load(&ast.into_items(), loader)
    }

    /// Builds and derives a model from statements and makes it the engine's,
    /// keeping the values given with `set` whose names the new model still
    /// has. On error the engine is left as it was.
    ///
    /// # Errors
    ///
    /// As [`Engine::from_source`].
    pub fn load(&mut self, items: &[Item], loader: &mut dyn SourceLoader) -> Result<(), Error> {
        let start = Instant::now();
        let model = Model::build_items(items, &mut self.sources, loader).map_err(|d| self.invalid(d))?;
        let system = System::derive(model)?;
        self.timing.derive = start.elapsed().as_secs_f64();
        let values = self.carried_values(&system);
        let params = system.model.parameter_values_with(&values.params);
        self.check_body_tensors(&system.model, &params)?;
        self.held_values.clear();
        self.loaded = Some(Box::new(Loaded {
            valuation: Valuation::of(&system),
            system: Arc::new(system),
            values,
            derived: Derived::default(),
        }));
        Ok(())
    }

    /// Forgets the model, the values set and the last run.
    pub fn clear(&mut self) {
        self.loaded = None;
        self.last_run = None;
        self.last_settings = None;
        self.held_values.clear();
    }

    /// Forgets the model but keeps the values set (for the next model that
    /// has their names) and the last run: what a model typed line by line
    /// goes through while it is not complete.
    pub fn clear_model(&mut self) {
        self.held_values = self.values_by_name();
        self.loaded = None;
    }

    /// Drops the value set for `name` (`x'` for a velocity), if any, on the
    /// model or held for the next one.
    pub fn forget(&mut self, name: &str) {
        self.held_values.retain(|(n, _)| n != name);
        if let Ok(target) = self.resolve(name) {
            let _ = self.assign(target, None);
        }
        // `top.omega` or `top.orientation` (from `set`) set a `rotation` body's
        // four coordinates and their rates: all of them give way.
        let Some((body, member)) = name.split_once('.') else { return };
        let Some(loaded) = self.loaded.as_deref_mut() else { return };
        let rotations = &loaded.system.model.rotations;
        let Some(index) = rotations.iter().position(|r| r.body == body) else { return };
        if matches!(member, "omega" | "orientation") {
            for &a in &rotations[index].coords {
                loaded.values.positions[a] = None;
                loaded.values.velocities[a] = None;
            }
            loaded.values.rotations[index] = [None, None];
        }
    }

    /// The values set on the current model, by name (`x'` for a velocity),
    /// or those held since [`Engine::clear_model`].
    fn values_by_name(&self) -> Vec<(String, f64)> {
        let Some(loaded) = &self.loaded else { return self.held_values.clone() };
        let model = &loaded.system.model;
        let values = &loaded.values;
        let mut out = Vec::new();
        for (p, v) in model.params.iter().zip(&values.params) {
            out.extend(v.map(|v| (p.name.clone(), v)));
        }
        for (a, c) in model.coords.iter().enumerate() {
            out.extend(values.positions[a].map(|v| (c.name.clone(), v)));
            out.extend(values.velocities[a].map(|v| (format!("{}'", c.name), v)));
        }
        out
    }

    /// The values set so far that the new `system` also has, by name.
    fn carried_values(&self, system: &System) -> SetValues {
        let model = &system.model;
        let n = model.coords.len();
        let mut values = SetValues {
            params: vec![None; model.params.len()],
            positions: vec![None; n],
            velocities: vec![None; n],
            rotations: vec![[None, None]; model.rotations.len()],
        };
        for (name, v) in self.values_by_name() {
            match name.strip_suffix('\'') {
                Some(base) => {
                    if let Some(i) = model.coord_index(base) {
                        values.velocities[i] = Some(v);
                    }
                }
                None => {
                    if let Some(i) = model.param_index(&name) {
                        values.params[i] = Some(v);
                    } else if let Some(i) = model.coord_index(&name) {
                        values.positions[i] = Some(v);
                    }
                }
            }
        }
        values
    }

    /// Model diagnostics as an [`Error::Invalid`], rendered against the sources.
    pub(crate) fn invalid(&self, diagnostics: Diagnostics) -> Error {
        let rendered = crate::syntax::render::render(&self.sources, &diagnostics, false);
        Error::Invalid { diagnostics, rendered }
    }

    /// The derived system, if a model is loaded.
    pub fn system(&self) -> Option<&System> {
        self.loaded.as_ref().map(|l| l.system.as_ref())
    }

    /// The units of named quantities (coordinates, velocities, momenta) in a
    /// model with units; `None` for a model without.
    pub fn units_of(&self, names: impl IntoIterator<Item = String>) -> Option<crate::units::NamedUnits> {
        self.system()?.model.dimensions.as_ref().map(|d| d.units_of(names))
    }

    /// A value written with a unit for the quantity `name` (`set l = 50 cm`),
    /// in SI: the unit must be known and, in a model with units, of the
    /// quantity's dimension. `spans` are the name's and the value's (with its unit).
    pub fn value_in_si(
        &self,
        name: &str,
        value: f64,
        unit: &crate::syntax::ast::UnitExpr,
        spans: (crate::syntax::span::Span, crate::syntax::span::Span),
    ) -> Result<f64, crate::units::UnitsError> {
        use crate::units::{Side, UnitsError};
        let resolved = crate::units::Unit::resolve(unit)?;
        let wanted = self.system().and_then(|s| s.model.dimensions.as_ref()).and_then(|d| d.of_name(name));
        match wanted {
            Some(dimension) if dimension != resolved.dimension => Err(UnitsError::Set {
                name: name.to_string(),
                target: Side { span: spans.0, dimension },
                value: Side { span: spans.1, dimension: resolved.dimension },
            }),
            _ => Ok(resolved.scale.apply(value)),
        }
    }

    /// A trajectory table in the units its columns are shown in, in a model
    /// with units: the names with their units, `x [m]`, `t [s]`, and a
    /// coordinate declared in another unit (`x: cm`) converted to it, its
    /// velocity too (names without a unit, and every column of a model
    /// without units, are left as they are).
    pub fn in_shown_units(&self, table: &mut run::TrajectoryTable) {
        let Some(units) = self.units_of(table.header.iter().cloned()) else { return };
        for row in &mut table.rows {
            for (v, name) in row.iter_mut().zip(&table.header) {
                *v = units.shown(name, *v);
            }
        }
        let time = self.system().is_some_and(|s| !s.model.is_path());
        let unit = |n: &str| if n == "t" && time { Some("s") } else { units.get(n) };
        for name in &mut table.header {
            if let Some(u) = unit(name) {
                *name = format!("{name} [{u}]");
            }
        }
    }

    /// The name of the independent variable: `t`, or `x` for a model
    /// `along x` (also `t` without a model).
    pub fn independent(&self) -> String {
        self.system().map_or_else(|| "t".to_string(), |s| s.model.independent().to_string())
    }

    /// The loaded model, or [`EngineError::NoModel`].
    fn loaded(&self) -> Result<&Loaded, EngineError> {
        self.loaded.as_deref().ok_or(EngineError::NoModel)
    }

    /// The loaded model, mutably, or [`EngineError::NoModel`].
    fn loaded_mut(&mut self) -> Result<&mut Loaded, EngineError> {
        self.loaded.as_deref_mut().ok_or(EngineError::NoModel)
    }

    /// What a name stands for: a parameter, a coordinate (its initial
    /// value) or, with a trailing `'`, a coordinate's initial velocity.
    ///
    /// # Errors
    ///
    /// [`EngineError::UnknownName`] for any other name, [`EngineError::NoModel`].
    pub fn resolve(&self, name: &str) -> Result<Target, EngineError> {
        let model = &self.loaded()?.system.model;
        let unknown = || EngineError::UnknownName { name: name.to_string() };
        match name.strip_suffix('\'') {
            Some(base) => model.coord_index(base).map(Target::Velocity).ok_or_else(unknown),
            None => model
                .param_index(name)
                .map(Target::Parameter)
                .or_else(|| model.coord_index(name).map(Target::Position))
                .ok_or_else(unknown),
        }
    }

    /// Changes a parameter, or an initial value (`theta`, `theta'`); new
    /// parameter values take effect without recompiling.
    ///
    /// # Errors
    ///
    /// As [`Engine::resolve`], and [`EngineError::NotFinite`] for NaN or an infinity.
    pub fn set(&mut self, name: &str, value: f64) -> Result<Target, EngineError> {
        let target = self.resolve(name)?;
        self.set_target(target, value)?;
        Ok(target)
    }

    /// `set NAME.omega = (ω1, ω2, ω3)` or `set NAME.orientation = …` on a
    /// `rotation` body, as `init` takes them: the other of the two stays
    /// as given before (with `set`, else in `init`), and the quaternion's
    /// four coordinates and their rates get the values that `init` with
    /// both would give, with the parameters' current values. Returns the
    /// values set, by name (`q.w`, `q.w'`, …).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] (located) for a name that is no `rotation` body,
    /// another member, or a value of the wrong form;
    /// [`EngineError::NotFinite`]; [`EngineError::NoModel`].
    pub fn set_body(&mut self, body: &Ident, member: &Ident, value: &Expr) -> Result<Vec<(String, f64)>, Error> {
        let mut model = self.scratch_model()?;
        let previous = &self.loaded()?.values.rotations;
        let index = model.rotations.iter().position(|r| r.body == body.name);
        let before = index.and_then(|i| previous.get(i)).cloned().unwrap_or_default();
        let lowered =
            model.rotation_set(body, member, value, &before).map_err(|e| self.invalid(e.to_diagnostic().into()))?;
        let params = self.parameter_values();
        let mut done = Vec::with_capacity(8);
        for (k, &a) in lowered.coords.iter().enumerate() {
            let name = &model.coords[a].name;
            let (q, rate) =
                (model.eval_constant(lowered.position[k], &params), model.eval_constant(lowered.rate[k], &params));
            if !(q.is_finite() && rate.is_finite()) {
                return Err(EngineError::NotFinite { value: if q.is_finite() { rate } else { q } }.into());
            }
            done.push((name.clone(), q, format!("{name}'"), rate));
        }
        let values = &mut self.loaded_mut()?.values;
        for (&a, (_, q, _, rate)) in lowered.coords.iter().zip(&done) {
            values.positions[a] = Some(*q);
            values.velocities[a] = Some(*rate);
        }
        if let Some(slots) = values.rotations.get_mut(lowered.index) {
            slots[lowered.slot] = Some(value.clone());
        }
        Ok(done.into_iter().flat_map(|(n, q, v, rate)| [(n, q), (v, rate)]).collect())
    }

    /// Sets a resolved target (see [`Engine::set`]).
    ///
    /// # Errors
    ///
    /// [`EngineError::NotFinite`], [`EngineError::NoModel`].
    pub fn set_target(&mut self, target: Target, value: f64) -> Result<(), EngineError> {
        if !value.is_finite() {
            return Err(EngineError::NotFinite { value });
        }
        self.assign(target, Some(value))
    }

    /// Drops a value given with `set`, so that the model's own applies again.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn unset(&mut self, target: Target) -> Result<(), EngineError> {
        self.assign(target, None)
    }

    fn assign(&mut self, target: Target, value: Option<f64>) -> Result<(), EngineError> {
        let values = &mut self.loaded_mut()?.values;
        let slot = match target {
            Target::Parameter(i) => values.params.get_mut(i),
            Target::Position(i) => values.positions.get_mut(i),
            Target::Velocity(i) => values.velocities.get_mut(i),
        };
        if let Some(slot) = slot {
            *slot = value;
        }
        Ok(())
    }

    /// The current parameter values in declaration order: the definitions,
    /// each evaluated with the values before it, and values set taking
    /// precedence (empty without a model).
    pub fn parameter_values(&self) -> Vec<f64> {
        let Some(loaded) = &self.loaded else { return Vec::new() };
        loaded.system.model.parameter_values_with(&loaded.values.params)
    }

    /// The initial state (q, q'): `init` with the values set applied, as
    /// written (not yet moved onto any constraints).
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn initial_state(&self) -> Result<(Vec<f64>, Vec<f64>), EngineError> {
        let loaded = self.loaded()?;
        let model = &loaded.system.model;
        let params = self.parameter_values();
        let value = |e: Option<crate::symbolic::ExprId>, set: Option<f64>| {
            set.unwrap_or_else(|| e.map_or(0.0, |e| model.eval_constant(e, &params)))
        };
        let q = model.init.iter().zip(&loaded.values.positions).map(|(i, &s)| value(i.position, s)).collect();
        let v = model.init.iter().zip(&loaded.values.velocities).map(|(i, &s)| value(i.velocity, s)).collect();
        Ok((q, v))
    }

    /// The last simulation, if any.
    pub fn last_run(&self) -> Option<&Simulation> {
        self.last_run.as_ref()
    }

    /// Seconds spent in each stage of the last derivation, compilation and run.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// Records the time spent parsing (by a caller that parses itself).
    pub fn record_parse_time(&mut self, seconds: f64) {
        self.timing.parse = seconds;
    }
}
