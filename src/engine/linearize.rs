//! `linearize` and `modes … full`: the linearized equations in every
//! coordinate of the model (cyclic ones included) about an equilibrium, a
//! steady motion, or any state named, from the model compiled whole (not
//! Routh-reduced); and the initial state in the normal coordinates of the modes.
//!
//! The whole model's kernels are compiled on first use and kept with the
//! analyses' other kernels until the model changes.

use crate::Error;
use crate::analysis::system::coordinate_difference;
use crate::analysis::{
    self, AnalysisError, CompiledMechanics, FrequencyScale, LinearMethod, MechanicalSystem, ModalDecomposition,
    NormalModes,
};
use crate::derive::System;

use super::Engine;
use super::analysis::{choose_equilibrium, on_manifold};
use super::error::EngineError;
use super::report::{LinearizeReport, LinearizedAbout, ModesReport};
use crate::analysis::StateResidual;
use crate::simulation::flow::linearized_flow;

/// Eigenvalues of a state-space linearization smaller than this times the
/// largest are round-off of the differences (see [`crate::simulation::flow`]).
const FLOW_RESOLUTION: f64 = 1e-6;
use super::settings::SearchSettings;

impl Engine {
    /// The linearized equations about equilibrium `number` (1-based) of the
    /// search with `settings`, or about the first stable one (else the
    /// first marginal one), in every coordinate: a steady motion is
    /// linearized with its cyclic coordinates moving at their steady velocities.
    ///
    /// # Errors
    ///
    /// As [`Engine::modes`].
    pub fn linearize(&mut self, settings: &SearchSettings, number: Option<usize>) -> Result<LinearizeReport, Error> {
        self.require_autonomous("linearize")?;
        let report = self.equilibria(settings)?;
        let (index, _, on_family) = choose_equilibrium(&report, number)?;
        let (q, v, _) = self.equilibrium_state(settings, index + 1)?;
        let about = LinearizedAbout::Equilibrium { number: index + 1, on_family };
        self.linearize_state(about, q, v, report.cyclic, report.momenta)
    }

    /// The linearized equations about the state with the coordinates and
    /// velocities named (`theta`, `theta'`); other coordinates keep their
    /// initial values, other velocities are 0. The state need not be at
    /// rest or balanced: the report gives the residual force.
    ///
    /// # Errors
    ///
    /// [`EngineError::UnknownCoordinate`] for a name that is not a
    /// coordinate or a velocity, [`EngineError::NotFinite`] for a value,
    /// [`EngineError::ConstraintsUnsupported`] for a moving state of a model
    /// with constraints, and as [`Engine::modes`].
    pub fn linearize_at(&mut self, values: &[(String, f64)]) -> Result<LinearizeReport, Error> {
        self.require_autonomous("linearize")?;
        let (mut q, _) = self.initial_state()?;
        let mut v = vec![0.0; q.len()];
        let model = &self.loaded()?.system.model;
        for (name, value) in values {
            let unknown = || EngineError::UnknownCoordinate {
                name: name.trim_end_matches('\'').to_string(),
                coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
            };
            if !value.is_finite() {
                return Err(EngineError::NotFinite { value: *value }.into());
            }
            match name.strip_suffix('\'') {
                Some(base) => v[model.coord_index(base).ok_or_else(unknown)?] = *value,
                None => q[model.coord_index(name).ok_or_else(unknown)?] = *value,
            }
        }
        self.linearize_state(LinearizedAbout::State, q, v, Vec::new(), Vec::new())
    }

    /// The normal modes about equilibrium `number` (as [`Engine::modes`]) in
    /// every coordinate: cyclic coordinates are kept, and give zero modes
    /// (free motion A + B t along them) instead of being reduced away.
    ///
    /// # Errors
    ///
    /// As [`Engine::modes`], and [`AnalysisError::NotAnEquilibrium`] when the
    /// whole model is not balanced there.
    pub fn modes_full(&mut self, settings: &SearchSettings, number: Option<usize>) -> Result<ModesReport, Error> {
        self.require_autonomous("modes")?;
        let report = self.equilibria(settings)?;
        let (index, _, on_family) = choose_equilibrium(&report, number)?;
        let velocities = if on_family {
            report.families[index - report.points.len()].velocities.clone()
        } else {
            report.points[index].velocities.clone()
        };
        let (q, v, _) = self.equilibrium_state(settings, index + 1)?;
        let (q0, v0) = self.initial_state()?;
        let coordinates = self.coordinate_names();
        let mechanics = self.whole_mechanics()?;
        let modes = on_manifold(mechanics, |system| -> Result<NormalModes, AnalysisError> {
            let (linearization, residual) = analysis::jacobians_at(system, &q, &v)?;
            if !residual.balanced() {
                return Err(AnalysisError::NotAnEquilibrium {
                    q: q.clone(),
                    residual: residual.largest,
                    tolerance: residual.tolerance,
                });
            }
            analysis::normal_modes_of(&linearization)
        })?;
        let decomposition = decompose(mechanics, &modes, (&q0, &v0), &v, |a| a)?;
        Ok(ModesReport {
            number: index + 1,
            on_family,
            cyclic: report.cyclic,
            momenta: report.momenta,
            velocities,
            modes,
            full: true,
            units: self.units_of(coordinates.iter().cloned()),
            coordinates,
            decomposition,
        })
    }

    /// The names of every coordinate of the model, in order.
    fn coordinate_names(&self) -> Vec<String> {
        self.loaded.as_ref().map(|l| l.system.model.coords.iter().map(|c| c.name.clone()).collect()).unwrap_or_default()
    }

    /// Linearizes the whole model about (q, v), with the frequency scale.
    fn linearize_state(
        &mut self,
        about: LinearizedAbout,
        q: Vec<f64>,
        v: Vec<f64>,
        cyclic: Vec<String>,
        momenta: Vec<f64>,
    ) -> Result<LinearizeReport, Error> {
        let params = self.parameter_values();
        let coordinates = self.coordinate_names();
        let loaded = self.loaded()?;
        let model = &loaded.system.model;
        let parameters: Vec<String> = model.params.iter().map(|p| p.name.clone()).collect();
        let inputs: Vec<String> = model.params.iter().filter(|p| p.input).map(|p| p.name.clone()).collect();
        if !loaded.system.constraints.is_empty() && v.iter().any(|&x| x != 0.0) {
            return self.linearize_flow(about, q, v);
        }
        let (init_q, _) = self.initial_state()?;
        let scales = analysis::coordinate_scales(&params, init_q.iter().copied());
        let mechanics = self.whole_mechanics()?;
        let linear = on_manifold(mechanics, |system| analysis::linearize_state(system, &q, &v))?;
        let scale = if linear.method == LinearMethod::Natural {
            let tolerance = linear.residual.tolerance;
            let scale = analysis::frequency_scale(&params, tolerance, |trial| {
                mechanics.set_values(trial.to_vec(), scales.clone());
                let (linearization, residual) =
                    on_manifold(mechanics, |system| analysis::jacobians_at(system, &q, &v)).ok()?;
                let restricted = linearization.restricted();
                Some((restricted.mass, restricted.stiffness, residual.largest))
            });
            mechanics.set_values(params.clone(), scales);
            scale
        } else {
            None
        };
        let lambda = scale.as_ref().map(|s| linear.omega_squared.iter().map(|w2| w2 / s.value).collect());
        let names = |s: FrequencyScale| s.powers.iter().map(|&(i, p)| (parameters[i].clone(), p)).collect();
        Ok(LinearizeReport {
            about,
            coordinates,
            cyclic,
            momenta,
            directions: linear.basis.as_ref().map(rows),
            mass: rows(&linear.mass),
            stiffness: rows(&linear.stiffness),
            damping: rows(&linear.damping),
            gyroscopic: rows(&linear.gyroscopic),
            first_order: rows(&linear.first_order),
            eigenvalues: linear.eigenvalues,
            stability: linear.stability,
            natural: linear.method == LinearMethod::Natural,
            omega_squared: linear.omega_squared,
            residual: linear.residual,
            scale: scale.map(names),
            lambda: lambda.unwrap_or_default(),
            input_forces: linear.input.as_ref().map(rows).unwrap_or_default(),
            input_matrix: linear.input_first_order.as_ref().map(rows).unwrap_or_default(),
            inputs,
            q,
            v,
            state_space: false,
        })
    }

    /// A moving state of a constrained model linearized in state space (see
    /// [`crate::simulation::flow`]): A over a basis of the allowed
    /// (δq, δq'), its eigenvalues and stability.
    fn linearize_flow(&mut self, about: LinearizedAbout, q: Vec<f64>, v: Vec<f64>) -> Result<LinearizeReport, Error> {
        let coordinates = self.coordinate_names();
        let inputs: Vec<String> =
            self.loaded()?.system.model.params.iter().filter(|p| p.input).map(|p| p.name.clone()).collect();
        let compiled = self.compiled()?;
        let mut y = q.clone();
        y.extend(&v);
        let flow =
            linearized_flow(compiled, 0.0, &y).map_err(EngineError::SingularPhaseSpace)?.ok_or(EngineError::NoModel)?;
        let mut analysis = analysis::analyze_flow(&flow.first_order)?;
        // Central differences resolve A to about 1e-10 of its size, its
        // eigenvalues to about 1e-7 (more near a defective zero): below
        // that they are zero.
        let size = analysis.eigenvalues.iter().fold(0.0_f64, |m, &(re, im)| m.max(re.hypot(im)));
        for (re, im) in &mut analysis.eigenvalues {
            if re.hypot(*im) <= FLOW_RESOLUTION * size {
                (*re, *im) = (0.0, 0.0);
            } else if re.abs() <= FLOW_RESOLUTION * size {
                *re = 0.0;
            }
        }
        // Steady when the accelerations vanish (to round-off of their scale).
        let scale = flow.first_order.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
            * y.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        let residual = StateResidual { largest: flow.largest_acceleration, tolerance: 1e-9 * scale.max(1.0) };
        Ok(LinearizeReport {
            about,
            coordinates,
            cyclic: Vec::new(),
            momenta: Vec::new(),
            directions: Some(rows(&flow.basis)),
            mass: Vec::new(),
            stiffness: Vec::new(),
            damping: Vec::new(),
            gyroscopic: Vec::new(),
            first_order: rows(&flow.first_order),
            eigenvalues: analysis.eigenvalues,
            stability: analysis.stability,
            natural: false,
            omega_squared: analysis.frequencies.iter().map(|w| w * w).collect(),
            residual,
            scale: None,
            lambda: Vec::new(),
            input_forces: Vec::new(),
            input_matrix: Vec::new(),
            inputs,
            q,
            v,
            state_space: true,
        })
    }

    /// The whole model compiled for the analyses (not reduced by its cyclic
    /// coordinates), with the current parameters and coordinate scales.
    fn whole_mechanics(&mut self) -> Result<&mut CompiledMechanics, Error> {
        let params = self.parameter_values();
        let (init_q, _) = self.initial_state()?;
        let scales = analysis::coordinate_scales(&params, init_q.iter().copied());
        let loaded = self.loaded.as_mut().ok_or(EngineError::NoModel)?;
        let system: &System = &loaded.system;
        let whole = &mut loaded.derived.analysis.whole;
        if whole.is_none() {
            *whole = Some(CompiledMechanics::compile(system, params.clone(), scales.clone())?);
        }
        let mechanics = whole.as_mut().ok_or(EngineError::NoModel)?;
        mechanics.set_values(params, scales);
        Ok(mechanics)
    }
}

/// The initial state `(q0, v0)` of the whole model in the normal coordinates
/// of `modes` (over the coordinates `kept(a)` of the whole model, a = 0, 1, …
/// of the modes), about the equilibrium with velocities `v_star` (of the
/// modes' coordinates).
pub(super) fn decompose<S: MechanicalSystem + ?Sized>(
    system: &mut S,
    modes: &NormalModes,
    (q0, v0): (&[f64], &[f64]),
    v_star: &[f64],
    kept: impl Fn(usize) -> usize,
) -> Result<ModalDecomposition, AnalysisError> {
    let n = modes.equilibrium.len();
    let mut deviation = Vec::with_capacity(n);
    let mut velocity_deviation = Vec::with_capacity(n);
    for a in 0..n {
        let full = kept(a);
        let (Some(&x), Some(&w)) = (q0.get(full), v0.get(full)) else {
            return Err(AnalysisError::WrongLength { expected: n, found: q0.len() });
        };
        deviation.push(coordinate_difference(x, modes.equilibrium[a], system.is_angle(a)));
        velocity_deviation.push(w - v_star.get(a).copied().unwrap_or(0.0));
    }
    analysis::modal_decomposition(system, modes, deviation, velocity_deviation)
}

/// A matrix as rows (−0.0 written as 0).
fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().map(|&x| x + 0.0).collect()).collect()
}
