//! `sweep P in a..b [steps N] COMMAND [to "FILE"] [plot … vs P [to "FILE"]]`:
//! the arguments evaluated and checked where written, the swept command
//! turned into the engine's task, the rows written and drawn.

use crate::Error;
use crate::engine::{DEFAULT_STEPS, EngineError, Shard, SweepKind, SweepSettings, SweepTask};
use crate::syntax::ast::{self, Command, CommandKind};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::span::Span;

use super::Session;
use super::commands::at;
use super::error::CommandError;
use super::output;
use super::report::{Report, Written};

impl Session {
    /// Runs every later sweep on slice `shard` of its values only (`mech sweep --shard i/N`).
    pub fn set_shard(&mut self, shard: Option<Shard>) {
        self.shard = shard;
    }

    /// `sweep P in a..b [steps N] COMMAND …`.
    pub(super) fn sweep(&mut self, sweep: &ast::Sweep, span: Span) -> Result<Report, Diagnostics> {
        let from = self.constant(&sweep.from, "the first value of a sweep")?;
        let to = self.constant(&sweep.to, "the last value of a sweep")?;
        let steps = match &sweep.steps {
            None => DEFAULT_STEPS,
            Some(e) => {
                let x = self.constant(e, "the number of values")?;
                if !(1.0..=1e7).contains(&x) || x.fract() != 0.0 {
                    return Err(CommandError::SweepSteps { steps: x }.at(e.span).into());
                }
                x as usize
            }
        };
        let task = self.sweep_task(&sweep.command, sweep.then.as_deref())?;
        let kind = task.kind();
        if let Some(plot) = &sweep.plot
            && let Some(against) = plot.against.as_ref().filter(|a| a.name != sweep.parameter.name)
        {
            let error =
                CommandError::SweepAgainst { name: against.name.clone(), parameter: sweep.parameter.name.clone() };
            return Err(error.at(against.span).into());
        }
        let plot_file = match &sweep.plot {
            Some(plot) => {
                Some(self.plot_file(plot.to.as_ref(), format!("sweep_{}.png", sweep.parameter.name), span)?)
            }
            None => None,
        };
        let settings =
            SweepSettings { parameter: sweep.parameter.name.clone(), from, to, steps, shard: self.shard, task };
        let (engine, mut watch) = self.engine_and_watch();
        let report = engine.sweep(&settings, &mut watch).map_err(|e| match e {
            e @ Error::Engine(EngineError::NotAParameter { .. }) => at(e, sweep.parameter.span),
            e @ Error::Engine(EngineError::UnknownCoordinate { .. }) => {
                at(e, sweep.then.as_ref().map_or(sweep.command.span, |c| c.span))
            }
            e => at(e, sweep.command.span),
        })?;
        let table = crate::engine::sweep_table::table(&report);
        let mut files = Vec::new();
        if let Some(csv) = &sweep.csv {
            super::files::write_text(&csv.value, &output::sweep::csv(&table))
                .map_err(|e| Diagnostics::from(e.at(csv.span)))?;
            files.push((csv.value.clone(), Written::SweepRows { rows: table.rows.len() }));
        }
        if let (Some(plot), Some(file)) = (&sweep.plot, plot_file) {
            let names: Vec<String> = plot.columns.iter().map(|c| c.name.clone()).collect();
            let figure = match (kind, &report.continuation) {
                (SweepKind::Equilibria, Some(continuation)) => {
                    for c in &plot.columns {
                        if !report.names.contains(&c.name) {
                            let columns = report.names.clone();
                            return Err(CommandError::UnknownSweepColumn { name: c.name.clone(), columns }
                                .at(c.span)
                                .into());
                        }
                    }
                    output::figure::bifurcation_diagram(&report, continuation, &names)
                }
                _ => {
                    let mut columns = Vec::new();
                    for c in &plot.columns {
                        match crate::engine::sweep_table::column(&table, &c.name).filter(|_| c.name != report.parameter)
                        {
                            Some(points) => columns.push(points),
                            None => {
                                let columns = table.header[1..table.header.len() - 1].to_vec();
                                return Err(CommandError::UnknownSweepColumn { name: c.name.clone(), columns }
                                    .at(c.span)
                                    .into());
                            }
                        }
                    }
                    output::figure::sweep_columns(&report.parameter, &names, columns)
                }
            };
            super::plot::write(&figure, &file, plot.to.as_ref(), span)?;
            if plot.to.is_none() {
                self.plots_written += 1;
            }
            files.push((file, Written::Series { title: figure.title, points: report.rows.len() }));
        }
        Ok(Report::Swept { sweep: report, files })
    }

    /// The engine's task for the swept command (and the `period` after a `simulate`).
    fn sweep_task(&mut self, command: &Command, then: Option<&Command>) -> Result<SweepTask, Diagnostics> {
        let not_sweepable = |c: &Command| -> Diagnostics {
            let text = self.sources().get(c.span.source).text.get(c.span.range()).unwrap_or_default();
            let word = text.split_whitespace().next().unwrap_or_default().to_string();
            at(EngineError::NotSweepable { command: word }.into(), c.span)
        };
        if let Some(then) = then
            && !matches!((&command.kind, &then.kind), (CommandKind::Simulate(_), CommandKind::Period(_)))
        {
            return Err(not_sweepable(then));
        }
        match &command.kind {
            CommandKind::Equilibria { ranges, momenta } => {
                self.engine.require_autonomous("equilibria").map_err(|e| at(e.into(), command.span))?;
                Ok(SweepTask::Equilibria(self.search_settings(ranges, momenta)?))
            }
            CommandKind::Modes { number, full: false } => {
                self.engine.require_autonomous("modes").map_err(|e| at(e.into(), command.span))?;
                let number = match number {
                    None => None,
                    Some(e) => Some(self.equilibrium_number(e)?),
                };
                Ok(SweepTask::Modes { search: self.last_search.clone(), number })
            }
            CommandKind::Simulate(s) => {
                let run = self.run_settings(s)?;
                match then.map(|c| &c.kind) {
                    Some(CommandKind::Period(coordinate)) => {
                        Ok(SweepTask::Period { run, coordinate: coordinate.as_ref().map(|c| c.name.clone()) })
                    }
                    _ => Ok(SweepTask::Simulate(run)),
                }
            }
            CommandKind::Lyapunov { t_end, spectrum } => {
                let t_end = match t_end {
                    None => None,
                    Some(e) => Some(self.engine.constant(e, "the time of `lyapunov`").map_err(|err| at(err, e.span))?),
                };
                Ok(SweepTask::Lyapunov { t_end, spectrum: *spectrum })
            }
            _ => Err(not_sweepable(command)),
        }
    }
}
