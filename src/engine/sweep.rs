//! `sweep`: one request (equilibria, modes, a run, a run and its period)
//! at many values of a parameter, in parallel on every core, one row per
//! value; for equilibria, the branches through the rows and their
//! bifurcations ([`crate::analysis::continuation`]).
//!
//! The kernels are compiled once, before the values are shared out: each
//! worker thread takes a clone of the engine (clones share the machine code,
//! [`crate::jit::Kernel`] being `Send` and `Sync`) and changes only the swept
//! parameter, which kernels read from their parameter buffer. Rows come
//! back in parameter order whatever the scheduling, and each row depends
//! only on its value, so slices (`Shard`) concatenate to the whole sweep.
//! The caller's thread meanwhile reports progress to the caller's
//! [`Monitor`] (values done out of values asked) and stops the workers when
//! it says so, keeping the rows already finished.

use std::sync::Arc;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::Error;
use crate::analysis::{self, CompiledMechanics, Continuation, Family, GridValue, MechanicalSystem};
use crate::numeric::ode::{CancelToken, Monitor};

use super::analysis::on_manifold;
use super::error::EngineError;
use super::report::{EquilibriaReport, LyapunovReport, ModesReport, PeriodReport, SimReport};
use super::settings::{RunSettings, SearchSettings};
use super::{Engine, Target};

/// What a sweep asks at each value.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepTask {
    /// `equilibria …`.
    Equilibria(SearchSettings),
    /// `modes [N]`.
    Modes {
        /// The search the equilibrium comes from.
        search: SearchSettings,
        /// The 1-based equilibrium; `None`: the first stable one.
        number: Option<usize>,
    },
    /// `simulate T …`: the final state and the energy bookkeeping.
    Simulate(RunSettings),
    /// `simulate T … period [q]`: the run, then the period of a coordinate along it.
    Period {
        /// The run.
        run: RunSettings,
        /// The coordinate; `None`: the first.
        coordinate: Option<String>,
    },
    /// `lyapunov [T] [spectrum]`: the exponents, with the last `simulate`'s settings.
    Lyapunov {
        /// The time; `None`: the default.
        t_end: Option<f64>,
        /// Every exponent, not only the largest.
        spectrum: bool,
    },
}

/// Which command a sweep ran, whatever each value gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepKind {
    /// `equilibria`.
    Equilibria,
    /// `modes`.
    Modes,
    /// `simulate`.
    Simulate,
    /// `simulate … period`.
    Period,
    /// `lyapunov`.
    Lyapunov,
}

impl SweepTask {
    /// Which command this is.
    pub fn kind(&self) -> SweepKind {
        match self {
            SweepTask::Equilibria(_) => SweepKind::Equilibria,
            SweepTask::Modes { .. } => SweepKind::Modes,
            SweepTask::Simulate(_) => SweepKind::Simulate,
            SweepTask::Period { .. } => SweepKind::Period,
            SweepTask::Lyapunov { .. } => SweepKind::Lyapunov,
        }
    }
}

/// Slice `index` (1-based) of `count` equal contiguous slices of a sweep's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, from 1.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

/// A sweep: the parameter, its values and what is asked at each.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// The swept parameter.
    pub parameter: String,
    /// The first value.
    pub from: f64,
    /// The last value.
    pub to: f64,
    /// The number of values, ends included (evenly spaced).
    pub steps: usize,
    /// Only this slice of the values.
    pub shard: Option<Shard>,
    /// What is asked at each value.
    pub task: SweepTask,
}

/// The default number of values of a sweep.
pub const DEFAULT_STEPS: usize = 50;

impl SweepSettings {
    /// Value `k` of the sweep: `from + (to − from)·k/(steps − 1)`, the last exactly `to`.
    pub fn value(&self, k: usize) -> f64 {
        if self.steps <= 1 || k == 0 {
            self.from
        } else if k + 1 >= self.steps {
            self.to
        } else {
            self.from + (self.to - self.from) * (k as f64) / ((self.steps - 1) as f64)
        }
    }

    /// The indices of the values this sweep (or its slice) covers: slice i
    /// of N holds indices ⌊(i−1)·steps/N⌋ up to ⌊i·steps/N⌋, so the slices
    /// in order are the whole sweep.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoSuchShard`] for a slice outside 1..=N.
    pub fn indices(&self) -> Result<std::ops::Range<usize>, EngineError> {
        let Some(shard) = self.shard else { return Ok(0..self.steps) };
        if shard.index == 0 || shard.index > shard.count {
            return Err(EngineError::NoSuchShard { index: shard.index, count: shard.count });
        }
        let bound = |i: usize| i * self.steps / shard.count;
        Ok(bound(shard.index - 1)..bound(shard.index))
    }
}

/// What a sweep found.
#[derive(Clone, Debug)]
pub struct SweepReport {
    /// The swept parameter.
    pub parameter: String,
    /// The command run at each value.
    pub kind: SweepKind,
    /// The number of values of the whole sweep.
    pub steps: usize,
    /// The slice run, if only one.
    pub shard: Option<Shard>,
    /// The coordinates and velocities by name, as the rows list them
    /// (equilibria: the searched coordinates; runs: the state's names).
    pub names: Vec<String>,
    /// One row per value, in parameter order.
    pub rows: Vec<SweepRow>,
    /// How many values were asked for (the slice's size).
    pub asked: usize,
    /// The sweep was stopped (Ctrl-C) before every value was done: `rows` holds those finished.
    pub interrupted: bool,
    /// The worker threads.
    pub threads: usize,
    /// Seconds of wall time for the rows.
    pub seconds: f64,
    /// For `equilibria`: the branches and bifurcations through the rows.
    pub continuation: Option<Continuation>,
}

/// One value of a sweep and what was found there.
#[derive(Clone, Debug)]
pub struct SweepRow {
    /// The index of the value in the whole sweep.
    pub index: usize,
    /// The parameter value.
    pub value: f64,
    /// What was found.
    pub outcome: SweepOutcome,
}

/// What one value of a sweep gave.
#[derive(Clone, Debug)]
pub enum SweepOutcome {
    /// The equilibria.
    Equilibria(EquilibriaReport),
    /// The normal modes.
    Modes(Box<ModesReport>),
    /// The run.
    Simulation(Box<SimReport>),
    /// The run and the period along it.
    Period(Box<SimReport>, PeriodReport),
    /// The Lyapunov exponents.
    Lyapunov(Box<LyapunovReport>),
    /// The request failed at this value (the other rows stand).
    Failed(Arc<Error>),
}

impl Engine {
    /// Runs `settings.task` at each value of the sweep (or of its slice), in
    /// parallel, one row per value in parameter order; for `equilibria`,
    /// follows the branches through the rows and locates their
    /// bifurcations. The engine's own parameter values are left as they were.
    ///
    /// # Errors
    ///
    /// [`EngineError::NotAParameter`], [`EngineError::NoSuchShard`], and
    /// what the task's request gives before any value is tried (a model
    /// that depends on time for `equilibria`, a kernel that does not compile).
    /// A failure at one value is that row's [`SweepOutcome::Failed`].
    pub fn sweep(&mut self, settings: &SweepSettings, monitor: &mut dyn Monitor) -> Result<SweepReport, Error> {
        let model = &self.loaded()?.system.model;
        let Some(parameter) = model.param_index(&settings.parameter) else {
            let parameters = model.params.iter().map(|p| p.name.clone()).collect();
            return Err(EngineError::NotAParameter { name: settings.parameter.clone(), parameters }.into());
        };
        let indices = settings.indices()?;
        let names = self.prepare_sweep(&settings.task)?;
        let values: Vec<(usize, f64)> = indices.map(|k| (k, settings.value(k))).collect();
        let start = Instant::now();
        let (rows, interrupted) = self.sweep_rows(Target::Parameter(parameter), &values, &settings.task, monitor);
        let seconds = start.elapsed().as_secs_f64();
        let continuation = match &settings.task {
            SweepTask::Equilibria(_) if !interrupted => self.continuation(parameter, &rows)?,
            _ => None,
        };
        Ok(SweepReport {
            parameter: settings.parameter.clone(),
            kind: settings.task.kind(),
            steps: settings.steps,
            shard: settings.shard,
            names,
            asked: values.len(),
            rows,
            interrupted,
            threads: rayon::current_num_threads(),
            seconds,
            continuation,
        })
    }

    /// Compiles what the task needs, so that the workers' clones share it,
    /// and checks the request; returns the names the rows list.
    fn prepare_sweep(&mut self, task: &SweepTask) -> Result<Vec<String>, Error> {
        match task {
            SweepTask::Equilibria(search) | SweepTask::Modes { search, .. } => {
                self.require_autonomous(if matches!(task, SweepTask::Modes { .. }) { "modes" } else { "equilibria" })?;
                self.check_search(search)?;
                let momenta = self.held_momenta(search)?;
                self.prepare(&momenta)?;
                let loaded = self.loaded()?;
                let prepared = loaded.derived.analysis.system.as_ref().ok_or(EngineError::NoModel)?;
                Ok(prepared.coordinates.clone())
            }
            SweepTask::Simulate(run) | SweepTask::Period { run, .. } => {
                if let SweepTask::Period { coordinate: Some(name), .. } = task {
                    let model = &self.loaded()?.system.model;
                    if model.coord_index(name).is_none() {
                        let coordinates = model.coords.iter().map(|c| c.name.clone()).collect();
                        return Err(EngineError::UnknownCoordinate { name: name.clone(), coordinates }.into());
                    }
                }
                if run.canonical {
                    if !run.inputs.is_empty() {
                        return Err(EngineError::CanonicalInputs.into());
                    }
                    let compiled = self.compiled_hamiltonian()?;
                    Ok((0..2 * compiled.n).map(|i| compiled.state_name(i)).collect())
                } else {
                    self.drive(&run.inputs)?;
                    let compiled = self.compiled()?;
                    Ok((0..2 * compiled.n).map(|i| compiled.state_name(i)).collect())
                }
            }
            SweepTask::Lyapunov { spectrum, .. } => {
                let inputs = self.last_settings.as_ref().map(|s| s.inputs.clone()).unwrap_or_default();
                self.drive(&inputs)?;
                let k = if *spectrum { self.phase_dimension()? } else { 1 };
                Ok((1..=k).map(|i| format!("lambda_{i}")).collect())
            }
        }
    }

    /// The rows, computed by the worker threads while this thread watches
    /// the monitor; whether the sweep was stopped before the end.
    fn sweep_rows(
        &self,
        target: Target,
        values: &[(usize, f64)],
        task: &SweepTask,
        monitor: &mut dyn Monitor,
    ) -> (Vec<SweepRow>, bool) {
        let (rows, interrupted) = self.in_parallel(values, monitor, |engine, &(index, value), token| SweepRow {
            index,
            value,
            outcome: engine.sweep_value(target, value, task, token),
        });
        (rows.into_iter().map(|(_, row)| row).collect(), interrupted)
    }

    /// `work` on each item, shared out over the rayon workers (each with its
    /// own clone of this engine, without its last run, and a cancel token),
    /// while this thread tells `monitor` how many items are done and stops
    /// the workers when it says so: the results finished, with the indices
    /// of their items, in item order, and whether some were left undone.
    pub(super) fn in_parallel<I: Sync, T: Send>(
        &self,
        items: &[I],
        monitor: &mut dyn Monitor,
        work: impl Fn(&mut Engine, &I, &mut CancelToken) -> T + Sync,
    ) -> (Vec<(usize, T)>, bool) {
        let mut base = self.clone();
        base.last_run = None;
        let base = &base;
        let work = &work;
        let stop = CancelToken::new();
        let (sender, receiver) = mpsc::channel::<(usize, T)>();
        let mut done = Vec::with_capacity(items.len());
        monitor.begin_values(items.len());
        std::thread::scope(|scope| {
            let token = stop.clone();
            scope.spawn(move || {
                items.par_iter().enumerate().for_each_init(
                    || (base.clone(), token.clone()),
                    |(engine, token), (index, item)| {
                        if token.is_cancelled() {
                            return;
                        }
                        let result = work(engine, item, token);
                        if !token.is_cancelled() {
                            let _ = sender.send((index, result));
                        }
                    },
                );
                drop(sender);
            });
            loop {
                match receiver.recv_timeout(Duration::from_millis(50)) {
                    Ok(result) => done.push(result),
                    Err(RecvTimeoutError::Timeout) => {}
                    Err(RecvTimeoutError::Disconnected) => break,
                }
                if !stop.is_cancelled() && !monitor.on_step(done.len() as f64) {
                    stop.cancel();
                }
            }
        });
        monitor.end();
        done.sort_by_key(|(index, _)| *index);
        let interrupted = done.len() < items.len();
        (done, interrupted)
    }

    /// The task at one value (on a worker's own engine).
    fn sweep_value(&mut self, target: Target, value: f64, task: &SweepTask, token: &mut CancelToken) -> SweepOutcome {
        if let Err(e) = self.set_target(target, value) {
            return SweepOutcome::Failed(Arc::new(e.into()));
        }
        let outcome = match task {
            SweepTask::Equilibria(search) => self.equilibria(search).map(SweepOutcome::Equilibria),
            SweepTask::Modes { search, number } => {
                self.modes(search, *number).map(|m| SweepOutcome::Modes(Box::new(m)))
            }
            SweepTask::Simulate(run) => self.simulate(run, token).map(|r| SweepOutcome::Simulation(Box::new(r))),
            SweepTask::Period { run, coordinate } => self.simulate(run, token).and_then(|r| {
                let period = self.period(coordinate.as_deref(), token)?;
                Ok(SweepOutcome::Period(Box::new(r), period))
            }),
            SweepTask::Lyapunov { t_end, spectrum } => {
                self.lyapunov(*t_end, *spectrum, token).map(|l| SweepOutcome::Lyapunov(Box::new(l)))
            }
        };
        outcome.unwrap_or_else(|e| SweepOutcome::Failed(Arc::new(e)))
    }

    /// The branches through the rows' equilibria, on this engine's compiled
    /// system with the swept parameter changed; `None` when the rows hold
    /// different momenta (the reduced system changes along the sweep).
    fn continuation(&mut self, parameter: usize, rows: &[SweepRow]) -> Result<Option<Continuation>, Error> {
        let mut grid = Vec::with_capacity(rows.len());
        let mut momenta: Option<&[f64]> = None;
        for row in rows {
            let SweepOutcome::Equilibria(report) = &row.outcome else { continue };
            if momenta.is_some_and(|m| m != report.momenta.as_slice()) {
                return Ok(None);
            }
            momenta = Some(&report.momenta);
            let points = report.points.iter().map(|p| p.point.clone()).collect();
            grid.push(GridValue { p: row.value, points });
        }
        // Families of equilibria are listed by their representatives but not continued.
        if grid.iter().all(|value| value.points.is_empty()) {
            return Ok(None);
        }
        let params = self.parameter_values();
        let (init_q, _) = self.initial_state()?;
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        let domains = super::domains::coordinate_domains(&loaded.system, &params)?;
        let prepared = loaded.derived.analysis.system.as_mut().ok_or(EngineError::NoModel)?;
        let kept: Vec<usize> = match &prepared.reduction {
            Some(r) => r.kept.clone(),
            None => (0..init_q.len()).collect(),
        };
        let Some(mechanics) = prepared.mechanics.as_mut() else { return Ok(None) };
        // The coordinate scales stay those of the engine's own values along the
        // whole continuation (Newton's steps are measured in them).
        let scales = super::analysis::search_scales(&domains, &params, &kept, &init_q);
        let mut family = ParameterFamily { mechanics, params: params.clone(), parameter, scales: scales.clone() };
        let continuation = analysis::continue_branches(&mut family, &grid);
        // The engine's kernels get the engine's own values back.
        family.mechanics.set_values(params, scales);
        Ok(Some(continuation))
    }
}

/// The compiled system with one parameter free.
struct ParameterFamily<'a> {
    /// The kernels.
    mechanics: &'a mut CompiledMechanics,
    /// Every parameter value; the free one is overwritten.
    params: Vec<f64>,
    /// The index of the free parameter.
    parameter: usize,
    /// The natural size of each coordinate.
    scales: Vec<f64>,
}

impl Family for ParameterFamily<'_> {
    fn at<T>(&mut self, p: f64, f: impl FnOnce(&mut dyn MechanicalSystem) -> T) -> T {
        self.params[self.parameter] = p;
        self.mechanics.set_values(self.params.clone(), self.scales.clone());
        on_manifold(self.mechanics, f)
    }
}
