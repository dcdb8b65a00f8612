//! The command language shared by script files and the REPL: a [`Session`]
//! holds the model statements typed or loaded so far over an
//! [`Engine`], and [`Session::run_source`] executes a text
//! statement by statement, returning one [`Report`] per command.
//!
//! The session is a thin layer: it parses, keeps the statements (replacing
//! redefinitions in the REPL), checks what a command names against the
//! model so that errors point at the right word, calls the engine, and puts
//! the engine's errors at the command. It reads and writes the files
//! commands name (`use`, `export`, `plot … to`); it does no numerics.

mod chaos;
mod commands;
pub mod error;
mod events;
mod extremize;
mod files;
pub mod output;
mod plot;
pub mod report;
mod sweep;

use std::path::PathBuf;
use std::time::Instant;

use crate::Engine;
use crate::derive::{DeriveError, System};
use crate::engine::SearchSettings;
use crate::model::ModelError;
use crate::numeric::ode::{CancelToken, Monitor};
use crate::syntax::ast::{Energy, Item, ItemKind, Stmt};
use crate::syntax::diagnostic::{Diagnostic, Diagnostics, Severity};
use crate::syntax::source::{SourceId, Sources};

pub use error::CommandError;
pub use files::FileLoader;
pub use report::{Definition, Report, Written};

/// How redefinitions are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A script: defining a name twice is an error.
    Script,
    /// The REPL: redefining `L`, a parameter or `init` replaces the old one.
    Interactive,
}

/// The state of one session.
pub struct Session {
    /// The model and everything known about it.
    engine: Engine,
    mode: Mode,
    /// The model statements so far.
    items: Vec<Item>,
    /// In the REPL, why the statements so far do not make a model yet (no
    /// coordinate, no Lagrangian, a coordinate without kinetic energy).
    incomplete: Option<Diagnostics>,
    /// Files loaded with `:load` or `run`, for `:reload`.
    pub loaded: Vec<PathBuf>,
    /// The settings of the last `equilibria` command, so that `modes`
    /// numbers equilibria as it printed them.
    last_search: SearchSettings,
    /// The events of an `events` command, watched by the next `simulate`.
    pending_events: Vec<crate::engine::EventSetting>,
    /// Plots written under default names (`plot1.png`, `plot2.png`, …).
    plots_written: usize,
    /// Cancels this session's long computations (and no other's).
    cancel: CancelToken,
    /// Shows the progress of long computations, when the front end has a display.
    progress: Option<Box<dyn Monitor + Send>>,
    /// The slice of every sweep's values this session runs (`mech sweep --shard i/N`).
    shard: Option<crate::engine::Shard>,
}

impl Session {
    /// An empty session.
    pub fn new(mode: Mode) -> Session {
        Session {
            engine: Engine::new(),
            mode,
            items: Vec::new(),
            incomplete: None,
            loaded: Vec::new(),
            last_search: SearchSettings::default(),
            pending_events: Vec::new(),
            plots_written: 0,
            cancel: CancelToken::new(),
            progress: None,
            shard: None,
        }
    }

    /// The engine the commands run on.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine, to call its methods directly (the model statements stay the session's).
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }

    /// Every text seen (files, stdlib, REPL lines), for diagnostics.
    pub fn sources(&self) -> &Sources {
        self.engine.sources()
    }

    /// Adds a text under a display name (a path, or `<repl:N>`).
    pub fn add_source(&mut self, name: impl Into<String>, text: impl Into<String>) -> SourceId {
        self.engine.add_source(name, text)
    }

    /// The token that cancels this session's long computations (clones
    /// share it): a simulation stops, keeping what it computed.
    pub fn cancel_token(&self) -> CancelToken {
        self.cancel.clone()
    }

    /// Makes `token` the one that cancels this session's long computations
    /// (a front end sharing one token among the sessions it starts).
    pub fn set_cancel_token(&mut self, token: CancelToken) {
        self.cancel = token;
    }

    /// Shows the progress of long computations on `display` (a front end's
    /// progress line); cancellation still goes through [`Session::cancel_token`].
    pub fn set_progress(&mut self, display: Box<dyn Monitor + Send>) {
        self.progress = Some(display);
    }

    /// Parses and runs every statement of a source in order. Model
    /// statements accumulate; each command derives what it needs and
    /// returns its report through `on_report` as soon as it is done, so a
    /// failing command keeps the output of those before it.
    pub fn run_source(&mut self, id: SourceId, on_report: &mut dyn FnMut(&Session, Report)) -> Result<(), Diagnostics> {
        let start = Instant::now();
        let ast = crate::syntax::parse(self.sources(), id)?;
        self.engine.record_parse_time(start.elapsed().as_secs_f64());
        if ast.stmts.is_empty() && self.mode == Mode::Script {
            return Err(self.empty_file(id));
        }
        // A simulation (or a section's run) that stops early fails its command, but the commands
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
                    let failure = output::text::stopped_early(&report);
                    on_report(self, report);
                    if let Some((message, hint)) = failure {
                        failures.push(Diagnostic::error(cmd.span, message).with_code(STOPPED_EARLY).with_hint(hint));
                    }
                }
            }
        }
        if !pending.is_empty() {
            let defined = definitions(&pending);
            self.take_items(pending).map_err(|e| with_failures(&failures, e))?;
            if self.mode == Mode::Interactive {
                on_report(self, Report::Defined(defined));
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
        match self.engine.load(&items, &mut FileLoader) {
            Ok(()) => self.incomplete = None,
            Err(e) => {
                let unfinished = match &e {
                    crate::Error::Derive(DeriveError::SingularMassMatrix { .. }) => true,
                    crate::Error::Invalid { diagnostics, .. } => {
                        diagnostics.0.iter().all(|d| d.severity != Severity::Error || is_unfinished(d))
                    }
                    _ => false,
                };
                let mut diagnostics = e.to_diagnostics(None);
                if interactive && !unfinished {
                    // In the REPL a real error is reported alone: that the model is
                    // unfinished too is a consequence, not news.
                    diagnostics.0.retain(|d| !is_unfinished(d));
                    return Err(diagnostics);
                }
                if !interactive {
                    return Err(diagnostics);
                }
                // A model typed line by line is incomplete for a while: keep its
                // statements and say why when a command needs the model.
                self.engine.clear_model();
                self.incomplete = Some(diagnostics);
            }
        }
        // A value given anew in a statement replaces one given with `set`.
        for name in redefined {
            self.engine.forget(&name);
        }
        self.items = items;
        Ok(())
    }

    /// Loads the model of no statements (constants only: the stdlib's
    /// functions and shapes), for a command given before any statement.
    pub(super) fn take_constants(&mut self) -> Result<(), Diagnostics> {
        self.engine.load(&[], &mut FileLoader).map_err(|e| e.to_diagnostics(None))
    }

    /// In the REPL, why the statements typed so far are not a complete
    /// model yet (`None` when they are, or when there are none).
    pub fn incomplete(&self) -> Option<&Diagnostics> {
        self.incomplete.as_ref()
    }

    /// The names the model defines (coordinates, parameters, `let`s, `fn`s,
    /// multipliers, momenta…), sorted; from the statements alone while the
    /// model is incomplete. For completion in the REPL.
    pub fn names(&self) -> Vec<String> {
        if let Some(system) = self.engine.system() {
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

    /// Loads the model statements of a source only (the CLI shortcuts ignore commands).
    pub fn load_model_only(&mut self, id: SourceId) -> Result<(), Diagnostics> {
        if crate::syntax::parse(self.sources(), id).is_ok_and(|ast| ast.stmts.is_empty()) {
            return Err(self.empty_file(id));
        }
        self.engine.load_source(id, &mut FileLoader).map_err(|e| e.to_diagnostics(None))
    }

    /// For a command-line shortcut about motion (`mech eom`, `mech simulate`
    /// …): the error, at the start of source `id`, when the model loaded has
    /// no coordinates (a file of constants runs with `mech run` only).
    pub fn require_coordinates(&self, id: SourceId, command: &'static str) -> Result<(), Diagnostics> {
        match self.engine.system() {
            Some(system) if system.model.coords.is_empty() => {
                Err(CommandError::NeedsCoordinates { command }.at(crate::syntax::span::Span::new(id, 0, 0)).into())
            }
            _ => Ok(()),
        }
    }

    /// The error for a source without statements, naming it.
    fn empty_file(&self, id: SourceId) -> Diagnostics {
        let name = self.sources().get(id).name.clone();
        let span = crate::syntax::span::Span::new(id, 0, 0);
        CommandError::EmptyFile { name }.at(span).into()
    }

    /// Applies `--set NAME=VALUE` from the command line.
    pub fn set_override(&mut self, name: &str, value: f64) -> Result<(), Diagnostics> {
        self.engine.set(name, value).map(|_| ()).map_err(|e| crate::Error::from(e).to_diagnostics(None))
    }

    /// The derived system, if a model is loaded.
    pub fn system(&self) -> Option<&System> {
        self.engine.system()
    }

    /// The current parameter values (definitions with `set` overrides).
    pub fn parameter_values(&self) -> Vec<f64> {
        self.engine.parameter_values()
    }

    /// The initial state (q, q') with `set` values applied, if a model is loaded.
    pub fn initial_state(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        self.engine.initial_state().ok()
    }

    /// The last simulation, if any.
    pub fn last_run(&self) -> Option<&crate::simulation::Simulation> {
        self.engine.last_run()
    }

    /// Forgets the model statements, keeping the values given with `set`
    /// (for the next model that has their names) and the last run.
    pub fn clear_model(&mut self) {
        self.items.clear();
        self.incomplete = None;
        self.engine.clear_model();
    }
}

/// The code of a run that stopped before its final time.
pub const STOPPED_EARLY: crate::syntax::diagnostic::Code = crate::syntax::diagnostic::Code("stopped-early");

/// Every function an expression may call, for completion in the REPL.
pub fn function_names() -> impl Iterator<Item = &'static str> {
    crate::symbolic::func::FUNCTIONS.iter().map(|f| f.name).chain(crate::model::BUILTINS.iter().copied())
}

/// True when an error of building the model says only that it is not
/// finished (no coordinate, no Lagrangian yet): what a model typed line by
/// line goes through before it is complete, recognised by their codes.
fn is_unfinished(d: &Diagnostic) -> bool {
    d.code == Some(ModelError::NO_COORDINATES) || d.code == Some(ModelError::NO_LAGRANGIAN)
}

/// The parameters and initial values an item gives (`name`, or `name'` for
/// a velocity), whose `set` values it replaces in the REPL.
fn overridden_by(item: &Item) -> Vec<String> {
    match &item.kind {
        ItemKind::Param(defs) => defs.iter().map(|d| d.name.name.clone()).collect(),
        ItemKind::Init(assigns) => assigns
            .iter()
            .map(|a| match (&a.member, a.velocity) {
                (Some(member), _) => format!("{}.{}", a.name.name, member.name),
                (None, true) => format!("{}'", a.name.name),
                (None, false) => a.name.name.clone(),
            })
            .collect(),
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
        ItemKind::Gravity { .. } => items.retain(|i| !matches!(i.kind, ItemKind::Gravity { .. })),
        ItemKind::Frame { name, .. } => {
            let n = name.name.clone();
            items.retain(|i| !matches!(&i.kind, ItemKind::Frame { name: old, .. } if old.name == n));
        }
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

/// What model statements define, for the REPL's feedback.
fn definitions(items: &[Item]) -> Vec<Definition> {
    let mut out = Vec::new();
    for i in items {
        match &i.kind {
            ItemKind::Param(defs) => out.extend(defs.iter().map(|d| Definition::Parameter(d.name.name.clone()))),
            ItemKind::Input(names) => out.extend(names.iter().map(|n| Definition::Parameter(n.name.clone()))),
            ItemKind::Coord(defs) => out.extend(defs.iter().map(|d| Definition::Coordinate(d.name.name.clone()))),
            ItemKind::Let { name, .. } => out.push(Definition::Let(name.name.clone())),
            ItemKind::Fn { name, .. } => out.push(Definition::Function(name.name.clone())),
            ItemKind::Energy { which, .. } => out.push(match which {
                Energy::Kinetic => Definition::Kinetic,
                Energy::Potential => Definition::Potential,
                Energy::Lagrangian => Definition::Lagrangian,
            }),
            ItemKind::Particle { name, .. } => out.push(Definition::Particle(name.name.clone())),
            ItemKind::Init(_) => out.push(Definition::InitialState),
            ItemKind::Body { name, .. } => out.push(Definition::Body(name.name.clone())),
            ItemKind::Constraint { name, .. } => {
                out.push(Definition::Constraint(name.as_ref().map(|n| n.name.clone())))
            }
            _ => out.push(Definition::Statement),
        }
    }
    out
}
