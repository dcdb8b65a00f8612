//! Poincaré sections (`poincare EXPR = c rising`): the crossings of a
//! surface in state space, located on the dense output of a run with the
//! settings of the last `simulate` (the events machinery), optionally until a
//! number of them is found, with the energy there and any expressions of
//! the state evaluated at each point.

use std::time::Instant;

use crate::Error;
use crate::numeric::ode::{EventSpec, Method, Monitor};
use crate::simulation::{CompiledEvents, EventCondition};

use crate::syntax::ast::{Expr, ExprKind};

use super::Engine;
use super::error::EngineError;
use super::report::{RunSummary, SectionEnergy, SectionPoint, SectionReport};
use super::run::TrajectoryTable;
use super::settings::{EventSetting, RunSettings};

/// The final time of a section's run when there was no `simulate` before it.
pub const DEFAULT_SECTION_TIME: f64 = 100.0;
/// With a number of points asked for, the run goes on past the final time
/// of the settings until it has them, but never past this many times it.
pub const SECTION_TIME_CAP: f64 = 1000.0;

/// What `poincare` asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionSettings {
    /// The surface: an expression crossing a level, in a direction (`terminal` is ignored).
    pub section: EventSetting,
    /// Run until this many points (up to the time cap); `None`: every point
    /// of a run to the final time of the settings.
    pub count: Option<usize>,
    /// Scalar expressions of the state evaluated at every point (the axes of a plot).
    pub values: Vec<Expr>,
}

impl Engine {
    /// The Poincaré section of the motion from the initial state: the
    /// states where `settings.section` crosses its level. The run takes the
    /// settings of the last `simulate` (method, tolerances, its final time
    /// T, its terminal events), or those of `simulate 100` before any; it
    /// is taken on the equations in (q, q'), also after a canonical run.
    /// With a count it goes on past T until that many points, up to
    /// [`SECTION_TIME_CAP`]·T. The last run is not changed. An interrupted
    /// run (the monitor) keeps the points found so far; the report's `stop` says why it ended.
    ///
    /// # Errors
    ///
    /// As [`Engine::simulate`]; [`EngineError::NotANumber`] for a vector
    /// expression; [`EngineError::UndefinedOnTrajectory`] when one of
    /// `values` is undefined at a point.
    pub fn poincare(&mut self, settings: &SectionSettings, monitor: &mut dyn Monitor) -> Result<SectionReport, Error> {
        let base = self.last_settings.clone().unwrap_or_else(|| RunSettings::new(DEFAULT_SECTION_TIME));
        let run_settings = replay(&base, settings.count.map(|_| SECTION_TIME_CAP * base.t_end));
        let mut events: Vec<EventSetting> = base.events.iter().filter(|e| e.terminal).cloned().collect();
        events.push(EventSetting { terminal: false, ..settings.section.clone() });
        let mut plan = self.event_plan(&events)?;
        let section = plan.conditions.len() - 1;
        plan.conditions[section].spec =
            EventSpec { direction: settings.section.direction, stop_after: settings.count.filter(|&n| n > 0) };
        let run = self.integrate(&run_settings, &plan, monitor)?;
        let state_names: Vec<String> = (0..run.y0.len()).map(|i| (run.state_name)(i)).collect();
        let crossings: Vec<_> = run.sim.outcome.crossings.iter().filter(|c| c.event == section).collect();

        let start = Instant::now();
        let evaluated = self.values_at(&settings.values, crossings.iter().map(|c| (c.t, c.y.as_slice())))?;
        let compiled = self.compiled()?;
        let mut vars = vec![0.0; 1 + run.y0.len()];
        let energy = compiled.energy_conserved.then(|| {
            let initial = compiled.energy_at(0.0, &run.y0, &mut vars);
            let deviation = crossings
                .iter()
                .map(|c| (compiled.energy_at(c.t, &c.y, &mut vars) - initial).abs())
                .fold(0.0, f64::max);
            SectionEnergy { initial, max_deviation: deviation }
        });
        let energy = energy.filter(|e| e.initial.is_finite() && e.max_deviation.is_finite());
        let points = crossings
            .iter()
            .zip(evaluated)
            .map(|(c, values)| SectionPoint { t: c.t, state: c.y.clone(), values })
            .collect();
        let mut timing = run.timing;
        timing.integrate += start.elapsed().as_secs_f64();
        let traj = &run.sim.outcome.trajectory;
        Ok(SectionReport {
            label: settings.section.label.clone(),
            direction: settings.section.direction,
            state_names,
            points,
            asked: settings.count,
            run: RunSummary {
                t_end: run_settings.t_end,
                t: traj.last().map_or(0.0, |(t, _)| t),
                stop: run.sim.outcome.stop.clone(),
                method: run.sim.method,
                rtol: run_settings.rtol,
                atol: run_settings.atol,
                steps: run.sim.outcome.steps,
                rhs_evals: run.sim.outcome.rhs_evals,
                timing,
            },
            energy,
        })
    }

    /// Scalar expressions of the state at the states `at` (t, (q, q')):
    /// one row per state, compiled like events (so momenta and
    /// accelerations may appear).
    ///
    /// # Errors
    ///
    /// [`EngineError::NotANumber`] for a vector, [`EngineError::UndefinedOnTrajectory`]
    /// where one is not finite, and as [`Engine::expressions`].
    fn values_at<'y>(
        &mut self,
        exprs: &[Expr],
        at: impl Iterator<Item = (f64, &'y [f64])>,
    ) -> Result<Vec<Vec<f64>>, Error> {
        if exprs.is_empty() {
            return Ok(at.map(|_| Vec::new()).collect());
        }
        let lowered = self.expressions(&exprs.iter().collect::<Vec<_>>())?;
        let mut conditions = Vec::with_capacity(exprs.len());
        for i in 0..exprs.len() {
            let Some(g) = lowered.scalar(i) else {
                return Err(EngineError::NotANumber { what: "a plotted expression".into() }.into());
            };
            conditions.push(EventCondition { g, spec: EventSpec::recorded(crate::numeric::ode::Direction::Either) });
        }
        let kernel = CompiledEvents::compile(&self.loaded()?.system, &lowered.arena, &conditions)?;
        let compiled = self.compiled()?;
        let mut functions = kernel.at(compiled);
        let mut rows = Vec::new();
        for (t, y) in at {
            let mut row = vec![0.0; exprs.len()];
            crate::numeric::ode::EventFunctions::eval(&mut functions, t, y, &mut row);
            if let Some(index) = row.iter().position(|v| !v.is_finite()) {
                return Err(EngineError::UndefinedOnTrajectory { index, t }.into());
            }
            rows.push(row);
        }
        Ok(rows)
    }
}

impl SectionReport {
    /// The points as a table: t, the state, then the values asked for
    /// (headed by `labels`, commas replaced so the header stays CSV).
    pub fn table(&self, labels: &[String]) -> TrajectoryTable {
        let mut header = vec!["t".to_string()];
        header.extend(self.state_names.iter().cloned());
        header.extend(labels.iter().map(|l| l.replace(',', ";")));
        let rows = self.points.iter().map(|p| [&[p.t][..], &p.state, &p.values].concat()).collect();
        TrajectoryTable { header, rows }
    }
}

impl Engine {
    /// The axes of a section's figure when none are given, with their
    /// labels: the velocity of the first coordinate that `surface` does not
    /// name, against that coordinate (`y'` against `y` for `x = 0`).
    pub fn default_section_axes(&self, surface: &Expr) -> Vec<(Expr, String)> {
        let Some(system) = self.system() else { return Vec::new() };
        let mut named = Vec::new();
        names_in(surface, &mut named);
        let coords = &system.model.coords;
        let Some(coord) = coords.iter().find(|c| !named.contains(&c.name)).or(coords.first()) else {
            return Vec::new();
        };
        let q = Expr { kind: ExprKind::Name(coord.name.clone()), span: surface.span };
        let velocity = Expr { kind: ExprKind::Prime(Box::new(q.clone()), 1), span: surface.span };
        vec![(velocity, format!("{}'", coord.name)), (q, coord.name.clone())]
    }
}

/// Every name an expression uses, as written.
fn names_in(e: &Expr, out: &mut Vec<String>) {
    match &e.kind {
        ExprKind::Name(name) => out.push(name.clone()),
        ExprKind::Number { .. } => {}
        ExprKind::Neg(a) | ExprKind::Component(a, _) | ExprKind::Abs(a) | ExprKind::Prime(a, _) => names_in(a, out),
        ExprKind::Binary(_, a, b) => {
            names_in(a, out);
            names_in(b, out);
        }
        ExprKind::Call { args, .. } | ExprKind::Vector(args) => args.iter().for_each(|a| names_in(a, out)),
        ExprKind::Matrix(..) | ExprKind::Index(..) | ExprKind::Inertia(..) | ExprKind::BodyQuantity { .. } => {
            e.children().into_iter().for_each(|a| names_in(a, out))
        }
    }
}

/// The settings of a run that takes the last `simulate`'s again (a
/// section's, an exponent's): in (q, q'), to `t_end` when given. The
/// steps are those the settings take: an adaptive method's do not depend on
/// the sampling, which is dropped (only crossings or tangent vectors are
/// wanted); a fixed step stays what it was (`dt`, else T/1000).
pub(super) fn replay(base: &RunSettings, t_end: Option<f64>) -> RunSettings {
    let mut run = base.clone();
    run.canonical = false;
    run.events.clear();
    // A canonical run with `dt` and no method was symplectic: Gauss4 applies to every model.
    let method = match base.method {
        Some(method) => method,
        None if base.canonical && base.dt.is_some() => Method::Gauss4,
        None => Method::Dop853,
    };
    run.method = Some(method);
    if method.is_adaptive() {
        run.dt = None;
    } else if run.dt.is_none() {
        run.dt = Some(base.t_end / 1000.0);
    }
    if let Some(t_end) = t_end {
        run.t_end = t_end;
    }
    run
}
