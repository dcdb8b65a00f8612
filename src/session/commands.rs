//! Executing commands (SPEC §4): each command's arguments are evaluated and
//! checked where they are written, the engine is asked, and what it refuses
//! is put at the command (or at the part of it at fault).

use crate::Error;
use crate::engine::{EngineError, NoEquilibrium, PrintPlace, RunSettings, SearchSettings, TrajectoryUse};
use crate::numeric::ode::{self, CancelToken, Monitor};
use crate::syntax::ast::{self, Assign, Command, CommandKind, Expr, SearchRange, StrLit};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::span::Span;

use super::Session;
use super::error::CommandError;
use super::report::{Report, Written};

impl Session {
    /// Runs one command.
    pub fn execute(&mut self, cmd: &Command) -> Result<Report, Diagnostics> {
        if let (None, Some(reason)) = (self.engine.system(), self.incomplete()) {
            let first = reason.0.first();
            let what = first.map_or_else(|| "it is not finished".to_string(), |d| d.message.clone());
            let hints = first.map(|d| d.hints.clone()).unwrap_or_default();
            return Err(CommandError::ModelNotComplete { what, hints }.at(cmd.span).into());
        }
        let span = cmd.span;
        if self.engine.system().is_none() && self.incomplete().is_none() {
            // Nothing declared yet: the command sees a model of constants.
            self.take_constants()?;
        }
        if cmd.kind.needs_coordinates() && self.engine.system().is_some_and(|s| s.model.coords.is_empty()) {
            return Err(CommandError::NeedsCoordinates { command: cmd.kind.keyword() }.at(span).into());
        }
        match &cmd.kind {
            CommandKind::Eom => self.engine.eom().map(Report::Eom).map_err(|e| at(e.into(), span)),
            CommandKind::Lagrangian => self.engine.lagrangian().map(Report::Lagrangian).map_err(|e| at(e.into(), span)),
            CommandKind::Momenta => self.engine.momenta().map(Report::Momenta).map_err(|e| at(e.into(), span)),
            CommandKind::Conserved => self.engine.conserved().map(Report::Conserved).map_err(|e| at(e.into(), span)),
            CommandKind::Fictitious => self.engine.fictitious().map(Report::Fictitious).map_err(|e| at(e.into(), span)),
            CommandKind::Hamiltonian => self.engine.hamiltonian().map(Report::Hamiltonian).map_err(|e| {
                let mut d = at(e, span);
                for diagnostic in &mut d.0 {
                    if diagnostic.span.is_some_and(|s| s != span) && diagnostic.labels.is_empty() {
                        diagnostic.labels.push(crate::syntax::diagnostic::Label {
                            span,
                            message: "the Hamiltonian is needed here".into(),
                        });
                    }
                }
                d
            }),
            CommandKind::Set(assigns) => self.set(assigns),
            CommandKind::Print { expr, at: place } => self.print(expr, place.as_ref(), span),
            CommandKind::Integral(e) => self.engine.integral(e).map(Report::Integral).map_err(|err| match err {
                err @ Error::Engine(EngineError::NotANumber { .. } | EngineError::UndefinedOnTrajectory { .. }) => {
                    at(err, e.span)
                }
                err => at(err, span),
            }),
            CommandKind::Simulate(s) => self.simulate(s, span),
            CommandKind::Export { file, exprs } => self.export(file, exprs, span),
            CommandKind::Equilibria { ranges, momenta } => self.equilibria(ranges, momenta, span),
            CommandKind::Modes { number, full } => self.modes(number.as_ref(), *full, span),
            CommandKind::Linearize(about) => self.linearize(about, span),
            CommandKind::Plot { kind, to } => self.plot(kind, to.as_ref(), span),
            CommandKind::Animate { file, fps, duration } => self.animate(file, fps.as_ref(), duration.as_ref(), span),
            CommandKind::Events(conditions) => self.events(conditions),
            CommandKind::Period(coordinate) => self.period(coordinate.as_ref(), span),
            CommandKind::Poincare(section) => self.poincare(section, span),
            CommandKind::Lyapunov { t_end, spectrum } => self.lyapunov(t_end.as_ref(), *spectrum, span),
            CommandKind::Sweep(sweep) => self.sweep(sweep, span),
            CommandKind::Inertia(inertia) => self.engine.inertia(inertia).map(Report::Inertia).map_err(|e| at(e, span)),
            CommandKind::Principal(e) => self.engine.principal(e).map(Report::Principal).map_err(|err| at(err, e.span)),
            CommandKind::Extremize(x) => self.extremize(x, span),
        }
    }

    /// The value of a constant command argument (`simulate 10`, `dt 0.01`).
    pub(super) fn constant(&self, e: &Expr, what: &str) -> Result<f64, Diagnostics> {
        self.engine.constant(e, what).map_err(|err| at(err, e.span))
    }

    /// `set g = 1.62, theta' = 0`, `set top.omega = (0, 0, 3)`.
    fn set(&mut self, assigns: &[Assign]) -> Result<Report, Diagnostics> {
        let mut done = Vec::new();
        for a in assigns {
            if let Some(member) = &a.member {
                let values = self.engine.set_body(&a.name, member, &a.value).map_err(|e| at(e, a.value.span))?;
                done.extend(values);
                continue;
            }
            let value = self.engine.constant(&a.value, "a value given with `set`").map_err(|e| match e {
                Error::Engine(EngineError::NotANumber { .. }) => CommandError::SetVector.at(a.value.span).into(),
                e => at(e, a.value.span),
            })?;
            let name = if a.velocity { format!("{}'", a.name.name) } else { a.name.name.clone() };
            let value = match &a.unit {
                Some(unit) => self
                    .engine
                    .value_in_si(&name, value, unit, (a.name.span, a.value.span.to(unit.span)))
                    .map_err(|e| Diagnostics::from(e.to_diagnostic()))?,
                None => value,
            };
            let target = self.engine.resolve(&name).map_err(|e| at(e.into(), a.name.span))?;
            self.engine.set_target(target, value).map_err(|e| at(e.into(), a.value.span))?;
            done.push((name, value));
        }
        Ok(Report::Set(done))
    }

    /// `simulate T [dt …] [method …] [rtol …] [atol …] [canonical]`.
    fn simulate(&mut self, s: &ast::Simulate, span: Span) -> Result<Report, Diagnostics> {
        let mut settings = self.run_settings(s)?;
        // The events of `events` are for the next run that starts.
        settings.events.splice(0..0, self.pending_events.iter().cloned());
        let method_span = s.method.map_or(span, |(_, sp)| sp);
        let (engine, mut watch) = self.engine_and_watch();
        let simulated = engine.simulate(&settings, &mut watch);
        if simulated.is_ok() {
            self.pending_events.clear();
        }
        match simulated {
            Ok(report) => Ok(Report::Simulation(report)),
            Err(
                e @ Error::Engine(
                    EngineError::VerletWithConstraints
                    | EngineError::VerletNotSeparable
                    | EngineError::VerletHamiltonianNotSeparable { .. }
                    | EngineError::TaylorNotApplicable(_),
                ),
            ) => Err(at(e, method_span)),
            Err(e) => {
                let given = |name: &str| s.inputs.iter().find(|a| a.name.name == name);
                let place = match &e {
                    Error::Engine(EngineError::NotAnInput { name, .. }) => given(name).map(|a| a.name.span),
                    Error::Engine(EngineError::InputNotOfTime { name }) => given(name).map(|a| a.value.span),
                    _ => None,
                };
                Err(at(e, place.unwrap_or(span)))
            }
        }
    }

    /// The settings of `simulate T …` as written (with its `until`, not the armed `events`).
    pub(super) fn run_settings(&self, s: &ast::Simulate) -> Result<RunSettings, Diagnostics> {
        let t_end = self.constant(&s.t_end, "the final time")?;
        if t_end < 0.0 {
            return Err(CommandError::NegativeFinalTime.at(s.t_end.span).into());
        }
        let positive = |session: &Session, e: &Option<Expr>, what: &str| -> Result<Option<f64>, Diagnostics> {
            let Some(e) = e else { return Ok(None) };
            let x = session.constant(e, what)?;
            if x > 0.0 { Ok(Some(x)) } else { Err(CommandError::NotPositive { what: what.into() }.at(e.span).into()) }
        };
        let dt = positive(self, &s.dt, "`dt`")?;
        let rtol = positive(self, &s.rtol, "`rtol`")?.unwrap_or(1e-9);
        let atol = positive(self, &s.atol, "`atol`")?.unwrap_or(1e-9);
        let inputs = s.inputs.iter().map(|a| (a.name.name.clone(), a.value.clone())).collect();
        let mut events = Vec::new();
        if let Some(until) = &s.until {
            events.push(self.event_setting(until, true)?);
        }
        Ok(RunSettings {
            t_end,
            dt,
            method: s.method.map(|(m, _)| method_of(m)),
            rtol,
            atol,
            canonical: s.canonical,
            events,
            inputs,
        })
    }

    /// `export "FILE.csv" [expr, …]`: the last trajectory with a header row.
    fn export(&mut self, file: &StrLit, exprs: &[Expr], span: Span) -> Result<Report, Diagnostics> {
        if self.engine.last_run().is_none() {
            return Err(at(EngineError::NoTrajectory(TrajectoryUse::Export).into(), file.span));
        }
        let lowered = self.engine.expressions(&exprs.iter().collect::<Vec<_>>()).map_err(|e| at(e, span))?;
        for (i, e) in exprs.iter().enumerate() {
            if !lowered.is_scalar(i) {
                return Err(CommandError::ExportedVector.at(e.span).into());
            }
        }
        let mut table = self.engine.trajectory_table(&lowered).map_err(|e| match e {
            e @ Error::Engine(EngineError::UndefinedOnTrajectory { index, .. }) => at(e, exprs[index].span),
            e => at(e, span),
        })?;
        self.engine.in_shown_units(&mut table);
        table.header.extend(exprs.iter().map(|e| self.source_text(e).replace(',', ";")));
        let samples = table.rows.len();
        super::files::write_text(&file.value, &super::output::csv::render(&table))
            .map_err(|e| Diagnostics::from(e.at(file.span)))?;
        Ok(Report::Wrote { path: file.value.clone(), content: Written::Trajectory { samples } })
    }

    /// The last trajectory as CSV (what `export` writes, and `mech simulate --csv`).
    pub fn trajectory_csv(&mut self, exprs: &[Expr]) -> Result<String, Diagnostics> {
        let lowered = self.engine.expressions(&exprs.iter().collect::<Vec<_>>()).map_err(|e| e.to_diagnostics(None))?;
        let mut table = self.engine.trajectory_table(&lowered).map_err(|e| e.to_diagnostics(None))?;
        self.engine.in_shown_units(&mut table);
        table.header.extend(exprs.iter().map(|e| self.source_text(e).replace(',', ";")));
        Ok(super::output::csv::render(&table))
    }

    /// `equilibria [x in a..b, …] [p_phi = v, …]`.
    fn equilibria(&mut self, ranges: &[SearchRange], momenta: &[Assign], span: Span) -> Result<Report, Diagnostics> {
        self.engine.require_autonomous("equilibria").map_err(|e| at(e.into(), span))?;
        let settings = self.search_settings(ranges, momenta)?;
        self.last_search = settings.clone();
        self.engine.equilibria(&settings).map(Report::Equilibria).map_err(|e| at(e, span))
    }

    /// The settings of `equilibria [x in a..b, …] [p_phi = v, …]`, checked where written.
    pub(super) fn search_settings(
        &self,
        ranges: &[SearchRange],
        momenta: &[Assign],
    ) -> Result<SearchSettings, Diagnostics> {
        let cyclic = self.engine.cyclic_coordinates();
        let mut settings = SearchSettings::default();
        for range in ranges {
            let name = &range.coord.name;
            self.engine.check_searchable(name, &cyclic).map_err(|e| at(e.into(), range.coord.span))?;
            let lo = self.constant(&range.from, "a range end")?;
            let hi = self.constant(&range.to, "a range end")?;
            if lo >= hi {
                let error = CommandError::EmptySearchRange { coordinate: name.clone(), lo, hi };
                return Err(error.at(range.from.span.to(range.to.span)).into());
            }
            settings.ranges.push((name.clone(), lo, hi));
        }
        settings.momenta = self.held_momenta(momenta, &cyclic)?;
        Ok(settings)
    }

    /// The cyclic coordinates and values of `p_<coord> = …` in a command.
    pub(super) fn held_momenta(
        &self,
        momenta: &[Assign],
        cyclic: &[String],
    ) -> Result<Vec<(String, f64)>, Diagnostics> {
        let mut held = Vec::new();
        for assign in momenta {
            let name = &assign.name.name;
            let coord = name.strip_prefix("p_").filter(|c| cyclic.iter().any(|x| x == c));
            let Some(coord) = coord.filter(|_| !assign.velocity) else {
                let error = EngineError::NotCyclicMomentum { name: name.clone(), cyclic: cyclic.to_vec() };
                return Err(at(error.into(), assign.name.span));
            };
            let value = self.constant(&assign.value, "a momentum")?;
            held.push((coord.to_string(), value));
        }
        Ok(held)
    }

    /// `print EXPR [at start | at end | at t = T | at equilibrium N]`.
    fn print(&mut self, expr: &Expr, place: Option<&ast::PrintAt>, span: Span) -> Result<Report, Diagnostics> {
        let (place, place_span) = match place {
            None => (None, span),
            Some(ast::PrintAt::Start) => (Some(PrintPlace::Start), span),
            Some(ast::PrintAt::End) => (Some(PrintPlace::End), span),
            Some(ast::PrintAt::Time { variable, value }) => {
                let independent = self.engine.independent();
                if variable.name != independent {
                    let error = CommandError::PrintAtNotIndependent { found: variable.name.clone(), independent };
                    return Err(error.at(variable.span).into());
                }
                (Some(PrintPlace::Time(self.constant(value, "the time")?)), value.span)
            }
            Some(ast::PrintAt::Equilibrium(number)) => {
                let number = self.equilibrium_number(number)?;
                (Some(PrintPlace::Equilibrium { number, search: self.last_search.clone() }), span)
            }
        };
        let mut report = self.engine.print(expr, place.as_ref()).map_err(|e| match e {
            e @ Error::Engine(EngineError::TimeOutsideRun { .. }) => at(e, place_span),
            e => at(e, span),
        })?;
        // A body's quantity is shown as written: its expansion in the
        // quaternion or the Euler angles says less than its name.
        let written = self.source_text(expr);
        match &expr.kind {
            ast::ExprKind::BodyQuantity { .. } if report.expr.len() == 3 => {
                report.expr = ["x", "y", "z"].map(|c| format!("{written}.{c}")).to_vec();
            }
            ast::ExprKind::Component(inner, _)
                if matches!(inner.kind, ast::ExprKind::BodyQuantity { .. }) && report.expr.len() == 1 =>
            {
                report.expr = vec![written];
            }
            _ => {}
        }
        Ok(Report::Print(report))
    }

    /// The value of `N` in `modes N` or `at equilibrium N`: a whole number from 1.
    pub(super) fn equilibrium_number(&self, e: &Expr) -> Result<usize, Diagnostics> {
        let x = self.constant(e, "the equilibrium number")?;
        if x < 1.0 || x.fract() != 0.0 || x > 1e9 {
            return Err(CommandError::NotAnEquilibriumNumber { number: x }.at(e.span).into());
        }
        Ok(x as usize)
    }

    /// `modes [N] [full]`.
    fn modes(&mut self, number: Option<&Expr>, full: bool, span: Span) -> Result<Report, Diagnostics> {
        self.engine.require_autonomous("modes").map_err(|e| at(e.into(), span))?;
        let number = match number {
            None => None,
            Some(e) => Some((self.equilibrium_number(e)?, e.span)),
        };
        let settings = self.last_search.clone();
        let n = number.map(|(n, _)| n);
        let result = if full { self.engine.modes_full(&settings, n) } else { self.engine.modes(&settings, n) };
        result.map(Report::Modes).map_err(|e| number_error(e, number, span))
    }

    /// `linearize [N]` or `linearize at q = …, q' = …`.
    fn linearize(&mut self, about: &ast::LinearizeAbout, span: Span) -> Result<Report, Diagnostics> {
        self.engine.require_autonomous("linearize").map_err(|e| at(e.into(), span))?;
        match about {
            ast::LinearizeAbout::Equilibrium(number) => {
                let number = match number {
                    None => None,
                    Some(e) => Some((self.equilibrium_number(e)?, e.span)),
                };
                let settings = self.last_search.clone();
                self.engine
                    .linearize(&settings, number.map(|(n, _)| n))
                    .map(Report::Linearize)
                    .map_err(|e| number_error(e, number, span))
            }
            ast::LinearizeAbout::State(assigns) => {
                let mut values: Vec<(String, f64)> = Vec::with_capacity(assigns.len());
                for a in assigns {
                    let value =
                        self.engine.constant(&a.value, "a value of the state").map_err(|e| at(e, a.value.span))?;
                    values.push((if a.velocity { format!("{}'", a.name.name) } else { a.name.name.clone() }, value));
                }
                self.engine.linearize_at(&values).map(Report::Linearize).map_err(|e| match e {
                    Error::Engine(EngineError::UnknownCoordinate { ref name, .. }) => {
                        let named = assigns.iter().find(|a| a.name.name == *name).map_or(span, |a| a.name.span);
                        at(e, named)
                    }
                    e => at(e, span),
                })
            }
        }
    }

    /// The source text of an expression (for labels and headers).
    pub(super) fn source_text(&self, e: &Expr) -> String {
        self.sources().get(e.span.source).text.get(e.span.range()).unwrap_or("expr").trim().to_string()
    }

    /// A monitor for a long computation of this session (its cancel token
    /// and progress display), with the engine to run it on.
    pub(super) fn engine_and_watch(&mut self) -> (&mut crate::Engine, Watch<'_>) {
        let Session { engine, cancel, progress, .. } = self;
        (engine, Watch { cancel, progress: progress.as_deref_mut() })
    }
}

/// An engine error of `modes N` or `linearize N`: a number beyond the list at the number, others at the command.
fn number_error(e: Error, number: Option<(usize, Span)>, span: Span) -> Diagnostics {
    match (e, number) {
        (e @ Error::Engine(EngineError::NoEquilibrium(NoEquilibrium::NoSuchNumber(..))), Some((_, at_number))) => {
            at(e, at_number)
        }
        (e, _) => at(e, span),
    }
}

/// An engine error as diagnostics, those without a place in the source at `span`.
pub(super) fn at(e: Error, span: Span) -> Diagnostics {
    e.to_diagnostics(Some(span))
}

/// The integrator for a method named in the language.
pub fn method_of(m: ast::Method) -> ode::Method {
    match m {
        ast::Method::Dop853 => ode::Method::Dop853,
        ast::Method::Rk45 => ode::Method::Dopri5,
        ast::Method::Rk4 => ode::Method::Rk4,
        ast::Method::Verlet => ode::Method::Verlet,
        ast::Method::Gauss4 => ode::Method::Gauss4,
        ast::Method::Taylor => ode::Method::Taylor,
    }
}

/// The monitor of a session's long computations: stops when its token is
/// cancelled, and shows progress on the front end's display, if any.
pub(super) struct Watch<'a> {
    cancel: &'a CancelToken,
    progress: Option<&'a mut (dyn Monitor + Send + 'static)>,
}

impl Monitor for Watch<'_> {
    fn begin(&mut self, t0: f64, t_end: f64) {
        if let Some(p) = self.progress.as_mut() {
            p.begin(t0, t_end);
        }
    }

    fn begin_values(&mut self, count: usize) {
        if let Some(p) = self.progress.as_mut() {
            p.begin_values(count);
        }
    }

    fn on_step(&mut self, t: f64) -> bool {
        let shown = self.progress.as_mut().is_none_or(|p| p.on_step(t));
        shown && !self.cancel.is_cancelled()
    }

    fn end(&mut self) {
        if let Some(p) = self.progress.as_mut() {
            p.end();
        }
    }
}
