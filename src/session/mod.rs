//! The command language shared by script files and the REPL: a
//! [`Session`] holds the model statements typed or loaded so far, the
//! derived system, parameter and initial-value overrides (`set`), and the
//! last trajectory; [`Session::run_source`] executes a text statement by
//! statement and returns one [`Report`] per command.

pub mod analysis;
mod animate;
pub mod canonical;
pub mod commands;
pub mod interrupt;
pub mod output;
mod plot;
mod portrait;
mod potential;
pub mod report;
pub mod simulate;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::derive::System;
use crate::model::{Model, SourceLoader};
use crate::syntax::ast::{Command, Energy, Item, ItemKind, Stmt};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::source::{SourceId, Sources};

pub use potential::{PotentialCurve, StationaryPoint};
pub use report::Report;

/// How redefinitions are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A script: defining a name twice is an error.
    Script,
    /// The REPL: redefining `L`, a parameter or `init` replaces the old one.
    Interactive,
}

/// Reads `use`d files relative to the file that uses them.
pub struct FileLoader;

impl SourceLoader for FileLoader {
    fn load(&mut self, sources: &mut Sources, path: &str, from: SourceId) -> Result<SourceId, String> {
        let base = Path::new(&sources.get(from).name).parent().map(Path::to_path_buf).unwrap_or_default();
        let mut candidates = vec![base.join(path)];
        if !path.ends_with(".mech") {
            candidates.push(base.join(format!("{path}.mech")));
        }
        for c in &candidates {
            let name = c.display().to_string();
            if let Some(id) = sources.find(&name) {
                return Ok(id);
            }
            if let Ok(bytes) = std::fs::read(c) {
                let text = String::from_utf8(bytes).map_err(|_| format!("`{name}` is not valid UTF-8"))?;
                return Ok(sources.add(name, text));
            }
        }
        Err(format!(
            "no such file (looked for {})",
            candidates.iter().map(|c| format!("`{}`", c.display())).collect::<Vec<_>>().join(", ")
        ))
    }
}

/// The state of one session.
pub struct Session {
    /// Every text seen (files, stdlib, REPL lines), for diagnostics.
    pub sources: Sources,
    mode: Mode,
    items: Vec<Item>,
    system: Option<System>,
    /// Parameter values given with `set` or `--set`.
    param_overrides: HashMap<String, f64>,
    /// Initial values given with `set`: (coordinate, is velocity) → value.
    init_overrides: HashMap<(String, bool), f64>,
    /// Files loaded with `:load` or `run`, for `:reload`.
    pub loaded: Vec<PathBuf>,
    /// The JIT-compiled kernels of the current system (compiled on first use).
    compiled: Option<crate::simulation::CompiledSystem>,
    /// The last simulation, kept also when it stopped early.
    last_run: Option<crate::simulation::Simulation>,
    /// The Hamiltonian of the current system (derived on first use).
    hamiltonian: Option<crate::derive::Hamiltonian>,
    /// Its canonical kernels (compiled on first use).
    compiled_hamiltonian: Option<crate::simulation::CompiledHamiltonian>,
    /// Seconds spent per stage, for `timing` in JSON.
    timing: report::Timing,
    /// In the REPL, why the statements so far do not make a model yet (no
    /// coordinate, no Lagrangian, a coordinate without kinetic energy).
    incomplete: Option<Diagnostics>,
    /// Compiled analysis kernels and the last `equilibria` settings.
    analysis: analysis::AnalysisCache,
    /// Plots written under default names (`plot1.png`, `plot2.png`, …).
    plots_written: usize,
}

impl Session {
    /// An empty session.
    pub fn new(mode: Mode) -> Session {
        Session {
            sources: Sources::new(),
            mode,
            items: Vec::new(),
            system: None,
            param_overrides: HashMap::new(),
            init_overrides: HashMap::new(),
            loaded: Vec::new(),
            compiled: None,
            last_run: None,
            hamiltonian: None,
            compiled_hamiltonian: None,
            timing: report::Timing::default(),
            incomplete: None,
            analysis: analysis::AnalysisCache::default(),
            plots_written: 0,
        }
    }

    /// Adds a text under a display name (a path, or `<repl:N>`).
    pub fn add_source(&mut self, name: impl Into<String>, text: impl Into<String>) -> SourceId {
        self.sources.add(name, text)
    }

    /// Parses and runs every statement of a source in order. Model
    /// statements accumulate; each command derives what it needs and
    /// returns its report through `on_report` as soon as it is done, so a
    /// failing command keeps the output of those before it.
    pub fn run_source(&mut self, id: SourceId, on_report: &mut dyn FnMut(&Session, Report)) -> Result<(), Diagnostics> {
        let start = std::time::Instant::now();
        let ast = crate::syntax::parse(&self.sources, id)?;
        self.timing.parse = start.elapsed().as_secs_f64();
        if ast.stmts.is_empty() && self.mode == Mode::Script {
            let name = self.sources.get(id).name.clone();
            return Err(Diagnostics::from(
                crate::syntax::diagnostic::Diagnostic::error_unlocated(format!("`{name}` is empty: no model to load"))
                    .with_hint("a model declares `coord …` and `L = …` (or particles); see examples/pendulum.mech"),
            ));
        }
        // A simulation that stops early fails its command, but the commands
        // after it still run (so `export` and `plot` can show what went
        // wrong); the failures are returned at the end.
        let mut failures = Diagnostics::new();
        let with_failures = |failures: &Diagnostics, mut errors: Diagnostics| {
            errors.0.splice(0..0, failures.0.iter().cloned());
            errors
        };
        let mut pending: Vec<Item> = Vec::new();
        for stmt in ast.stmts {
            match stmt {
                Stmt::Item(item) => pending.push(item),
                Stmt::Command(cmd) => {
                    self.take_items(std::mem::take(&mut pending)).map_err(|e| with_failures(&failures, e))?;
                    let report = self.execute(&cmd).map_err(|e| with_failures(&failures, e))?;
                    let failure = report.failure().map(str::to_string);
                    on_report(self, report);
                    if let Some(message) = failure {
                        failures.push(
                            crate::syntax::diagnostic::Diagnostic::error(cmd.span, message).with_hint(
                                "the trajectory up to that point is kept: `export` writes it, `plot` shows it",
                            ),
                        );
                    }
                }
            }
        }
        if !pending.is_empty() {
            let described = describe(&pending);
            self.take_items(pending).map_err(|e| with_failures(&failures, e))?;
            if self.mode == Mode::Interactive {
                on_report(self, Report::Defined(described));
            }
        }
        if failures.is_empty() { Ok(()) } else { Err(failures) }
    }

    /// Adds model statements (replacing redefinitions in interactive mode)
    /// and re-derives; on error the session is left as it was.
    pub fn take_items(&mut self, new: Vec<Item>) -> Result<(), Diagnostics> {
        if new.is_empty() {
            return Ok(());
        }
        let interactive = self.mode == Mode::Interactive;
        let mut items = self.items.clone();
        let mut redefined = Vec::new();
        for item in new {
            if interactive {
                replace_redefinition(&mut items, &item);
                redefined.extend(overridden_by(&item));
            }
            items.push(item);
        }
        let start = std::time::Instant::now();
        let derived = match Model::build_items(&items, &mut self.sources, &mut FileLoader) {
            Ok(model) => System::derive(model).map_err(|e| {
                let unfinished = matches!(e, crate::derive::DeriveError::SingularMassMatrix { .. });
                (Diagnostics::from(e.to_diagnostic()), unfinished)
            }),
            // In the REPL a real error is reported alone: that the model is
            // unfinished too is a consequence, not news.
            Err(d) if interactive => {
                let error = crate::syntax::diagnostic::Severity::Error;
                if d.0.iter().any(|e| e.severity == error && !is_unfinished(e)) {
                    Err((Diagnostics(d.0.into_iter().filter(|e| !is_unfinished(e)).collect()), false))
                } else {
                    Err((d, true))
                }
            }
            Err(d) => Err((d, false)),
        };
        self.timing.derive = start.elapsed().as_secs_f64();
        match derived {
            Ok(system) => {
                self.system = Some(system);
                self.incomplete = None;
            }
            // A model typed line by line is incomplete for a while: keep its
            // statements and say why when a command needs the model.
            Err((d, true)) if interactive => {
                self.system = None;
                self.incomplete = Some(d);
            }
            Err((d, _)) => return Err(d),
        }
        // A value given anew in a statement replaces one given with `set`.
        for (name, velocity) in redefined {
            self.param_overrides.remove(&name);
            self.init_overrides.remove(&(name, velocity));
        }
        self.items = items;
        self.compiled = None;
        self.hamiltonian = None;
        self.compiled_hamiltonian = None;
        self.analysis = analysis::AnalysisCache::default();
        Ok(())
    }

    /// In the REPL, why the statements typed so far are not a complete
    /// model yet (`None` when they are, or when there are none).
    pub fn incomplete(&self) -> Option<&Diagnostics> {
        self.incomplete.as_ref()
    }

    /// The names the model defines (coordinates, parameters, `let`s, `fn`s,
    /// multipliers…), sorted; from the statements alone while the model is
    /// incomplete. For completion in the REPL.
    pub fn names(&self) -> Vec<String> {
        if let Some(system) = &self.system {
            return system.model.names();
        }
        let mut names: Vec<String> = Vec::new();
        for item in &self.items {
            match &item.kind {
                ItemKind::Param(defs) => names.extend(defs.iter().map(|d| d.name.name.clone())),
                ItemKind::Coord(defs) => names.extend(defs.iter().map(|d| d.name.name.clone())),
                ItemKind::Let { name, .. } | ItemKind::Fn { name, .. } | ItemKind::Particle { name, .. } => {
                    names.push(name.name.clone())
                }
                _ => {}
            }
        }
        names.sort();
        names.dedup();
        names
    }

    /// Loads the model statements of `ast` only (the CLI shortcuts ignore commands).
    pub fn load_model_only(&mut self, id: SourceId) -> Result<(), Diagnostics> {
        let start = std::time::Instant::now();
        let ast = crate::syntax::parse(&self.sources, id)?;
        self.timing.parse = start.elapsed().as_secs_f64();
        let items = ast
            .stmts
            .into_iter()
            .filter_map(|s| match s {
                Stmt::Item(i) => Some(i),
                Stmt::Command(_) => None,
            })
            .collect::<Vec<Item>>();
        if items.is_empty() {
            // Derive nothing: the model stage says what is missing.
            let system = derive_items(&items, &mut self.sources)?;
            self.system = Some(system);
            self.hamiltonian = None;
            self.compiled_hamiltonian = None;
            return Ok(());
        }
        self.take_items(items)
    }

    /// Applies `--set NAME=VALUE` from the command line.
    pub fn set_override(&mut self, name: &str, value: f64) -> Result<(), String> {
        let system = self.system.as_ref().ok_or("no model is loaded")?;
        let (base, velocity) = match name.strip_suffix('\'') {
            Some(b) => (b, true),
            None => (name, false),
        };
        if !velocity && system.model.param_index(name).is_some() {
            self.param_overrides.insert(name.to_string(), value);
            Ok(())
        } else if system.model.coord_index(base).is_some() {
            self.init_overrides.insert((base.to_string(), velocity), value);
            Ok(())
        } else {
            Err(format!("`{name}` is neither a parameter nor a coordinate of the model"))
        }
    }

    /// The derived system, if a model is loaded.
    pub fn system(&self) -> Option<&System> {
        self.system.as_ref()
    }

    /// Mutable access to the derived system.
    pub fn system_mut(&mut self) -> Option<&mut System> {
        self.system.as_mut()
    }

    /// The current parameter values (definitions with `set` overrides).
    pub fn parameter_values(&self) -> Vec<f64> {
        self.system.as_ref().map(|s| s.model.parameter_values(&self.param_overrides)).unwrap_or_default()
    }

    /// The initial state (q, q') with `set` overrides applied.
    pub fn initial_state(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let system = self.system.as_ref()?;
        let model = &system.model;
        let params = self.parameter_values();
        let mut q = Vec::with_capacity(model.coords.len());
        let mut v = Vec::with_capacity(model.coords.len());
        for (c, init) in model.coords.iter().zip(&model.init) {
            let value = |e: Option<crate::symbolic::ExprId>, velocity: bool| {
                self.init_overrides
                    .get(&(c.name.clone(), velocity))
                    .copied()
                    .unwrap_or_else(|| e.map_or(0.0, |e| model.eval_constant(e, &params)))
            };
            q.push(value(init.position, false));
            v.push(value(init.velocity, true));
        }
        Some((q, v))
    }

    /// Runs one command.
    pub fn execute(&mut self, cmd: &Command) -> Result<Report, Diagnostics> {
        commands::execute(self, cmd).map_err(Diagnostics::from)
    }

    pub(crate) fn param_overrides_mut(&mut self) -> &mut HashMap<String, f64> {
        &mut self.param_overrides
    }

    pub(crate) fn init_overrides_mut(&mut self) -> &mut HashMap<(String, bool), f64> {
        &mut self.init_overrides
    }

    /// Forgets the model (for `:reload`).
    pub fn clear_model(&mut self) {
        self.items.clear();
        self.incomplete = None;
        self.system = None;
        self.compiled = None;
        self.last_run = None;
        self.hamiltonian = None;
        self.compiled_hamiltonian = None;
        self.analysis = analysis::AnalysisCache::default();
    }

    /// The last simulation, if any.
    pub fn last_run(&self) -> Option<&crate::simulation::Simulation> {
        self.last_run.as_ref()
    }
}

/// Every function an expression may call, for completion in the REPL.
pub fn function_names() -> impl Iterator<Item = &'static str> {
    crate::symbolic::func::FUNCTIONS.iter().map(|f| f.name).chain(crate::model::BUILTINS.iter().copied())
}

/// Builds and derives a model from statements.
fn derive_items(items: &[Item], sources: &mut Sources) -> Result<System, Diagnostics> {
    let model = Model::build_items(items, sources, &mut FileLoader)?;
    System::derive(model).map_err(|e| Diagnostics::from(e.to_diagnostic()))
}

/// True when an error of building the model says only that it is not
/// finished (no coordinate, no Lagrangian yet): what a model typed line by
/// line goes through before it is complete. The model stage reports these
/// as diagnostics, so they are recognised by their errors' messages.
fn is_unfinished(d: &crate::syntax::diagnostic::Diagnostic) -> bool {
    use crate::model::ModelError;
    d.code == Some(ModelError::NO_COORDINATES) || d.code == Some(ModelError::NO_LAGRANGIAN)
}

/// The parameters and initial values an item gives (name, is a velocity),
/// whose `set` overrides it replaces in the REPL.
fn overridden_by(item: &Item) -> Vec<(String, bool)> {
    match &item.kind {
        ItemKind::Param(defs) => defs.iter().map(|d| (d.name.name.clone(), false)).collect(),
        ItemKind::Init(assigns) => assigns.iter().map(|a| (a.name.name.clone(), a.velocity)).collect(),
        _ => Vec::new(),
    }
}

/// In the REPL, a new `L`/`T`/`V`, parameter or `coord` of the same name
/// replaces the old statement (or the old definition inside a list).
fn replace_redefinition(items: &mut Vec<Item>, new: &Item) {
    match &new.kind {
        ItemKind::Energy { which, .. } => {
            let which = *which;
            items.retain(|i| !matches!(&i.kind, ItemKind::Energy { which: w, .. } if *w == which));
            if which == Energy::Lagrangian {
                items.retain(|i| !matches!(&i.kind, ItemKind::Energy { .. }));
            }
        }
        ItemKind::Param(defs) => {
            for d in defs {
                for i in items.iter_mut() {
                    if let ItemKind::Param(old) = &mut i.kind {
                        old.retain(|o| o.name.name != d.name.name);
                    }
                }
            }
            items.retain(|i| !matches!(&i.kind, ItemKind::Param(v) if v.is_empty()));
        }
        ItemKind::Let { name, .. } | ItemKind::Fn { name, .. } => {
            let n = name.name.clone();
            items.retain(|i| match &i.kind {
                ItemKind::Let { name, .. } | ItemKind::Fn { name, .. } => name.name != n,
                _ => true,
            });
        }
        ItemKind::Gravity(_) => items.retain(|i| !matches!(i.kind, ItemKind::Gravity(_))),
        ItemKind::Constraint { name: Some(name), .. } => {
            let n = name.name.clone();
            items.retain(|i| !matches!(&i.kind, ItemKind::Constraint { name: Some(old), .. } if old.name == n));
        }
        ItemKind::Body { name, .. } => {
            let n = name.name.clone();
            items.retain(|i| !matches!(&i.kind, ItemKind::Body { name: old, .. } if old.name == n));
        }
        _ => {}
    }
}

fn describe(items: &[Item]) -> String {
    let mut names = Vec::new();
    for i in items {
        match &i.kind {
            ItemKind::Param(defs) => names.extend(defs.iter().map(|d| format!("parameter {}", d.name.name))),
            ItemKind::Coord(defs) => names.extend(defs.iter().map(|d| format!("coordinate {}", d.name.name))),
            ItemKind::Let { name, .. } => names.push(format!("let {}", name.name)),
            ItemKind::Fn { name, .. } => names.push(format!("fn {}", name.name)),
            ItemKind::Energy { which, .. } => names.push(match which {
                Energy::Kinetic => "T".into(),
                Energy::Potential => "V".into(),
                Energy::Lagrangian => "L".into(),
            }),
            ItemKind::Particle { name, .. } => names.push(format!("particle {}", name.name)),
            ItemKind::Init(_) => names.push("initial state".into()),
            ItemKind::Body { name, .. } => names.push(format!("body {}", name.name)),
            ItemKind::Constraint { name: Some(name), .. } => names.push(format!("constraint {}", name.name)),
            ItemKind::Constraint { name: None, .. } => names.push("constraint".into()),
            _ => names.push("statement".into()),
        }
    }
    format!("defined {}", names.join(", "))
}
