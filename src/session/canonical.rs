//! Hamiltonian commands: `hamiltonian` (H and Hamilton's equations) and
//! `simulate … canonical` (integration in phase space). The Hamiltonian is
//! derived on first use and kept until the model changes.

use std::time::Instant;

use crate::derive::Hamiltonian;
use crate::derive::hamiltonian::{HamiltonianForm, MAX_EXACT_BLOCK};
use crate::numeric::ode::{Method, Options};
use crate::simulation::canonical::CanonicalError;
use crate::simulation::{CompiledHamiltonian, simulate_canonical};
use crate::syntax::ast;
use crate::syntax::diagnostic::Diagnostic;
use crate::syntax::span::Span;

use super::Session;
use super::report::{CanonicalRow, HamiltonianReport, Report};
use super::simulate::{CANONICAL_HINT, Progress, RunSettings, method_of, sim_report};

impl Session {
    /// The Hamiltonian of the loaded model, derived on first use (which
    /// also makes the names `p_<coord>` known to commands). `span` is the
    /// command that needs it, for the error label.
    pub fn hamiltonian(&mut self, span: Option<Span>) -> Result<&Hamiltonian, Diagnostic> {
        if self.hamiltonian.is_none() {
            self.refuse_constraints(span, "the Hamiltonian (`hamiltonian`, `canonical`)", CANONICAL_HINT)?;
            let system = self.system.as_mut().ok_or_else(|| no_model(span))?;
            let start = Instant::now();
            let h = Hamiltonian::derive(system).map_err(|e| {
                let d = e.to_diagnostic();
                match span {
                    Some(s) => d.with_label(s, "the Hamiltonian is needed here"),
                    None => d,
                }
            })?;
            self.timing.derive += start.elapsed().as_secs_f64();
            self.hamiltonian = Some(h);
        }
        self.hamiltonian.as_ref().ok_or_else(|| no_model(span))
    }

    /// The canonical kernels, compiled on first use after the model
    /// changed, with the current parameter values.
    pub fn compiled_hamiltonian(&mut self, span: Option<Span>) -> Result<&CompiledHamiltonian, Diagnostic> {
        self.hamiltonian(span)?;
        let params = self.parameter_values();
        if self.compiled_hamiltonian.is_none() {
            let start = Instant::now();
            let (Some(system), Some(h)) = (self.system.as_ref(), self.hamiltonian.as_ref()) else {
                return Err(no_model(span));
            };
            let c = CompiledHamiltonian::compile(system, h, params.clone())
                .map_err(|e| Diagnostic::error_unlocated(e.to_string()))?;
            self.timing.compile = start.elapsed().as_secs_f64();
            self.compiled_hamiltonian = Some(c);
        }
        let c = self.compiled_hamiltonian.as_mut().ok_or_else(|| no_model(span))?;
        c.params = params;
        Ok(c)
    }

    /// `hamiltonian`: H (or its structured form) and Hamilton's equations.
    pub(crate) fn hamiltonian_command(&mut self, span: Span) -> Result<Report, Diagnostic> {
        self.hamiltonian(Some(span))?;
        let (Some(system), Some(h)) = (self.system.as_ref(), self.hamiltonian.as_ref()) else {
            return Err(no_model(Some(span)));
        };
        let n = system.n_coords();
        let arena = &mut h.arena.scratch();
        let coordinates: Vec<String> = system.model.coords.iter().map(|c| c.name.clone()).collect();
        let momenta: Vec<String> = h.momenta.iter().map(|&p| arena.symbol_name(p).to_string()).collect();
        let text = |e| arena.to_text(e);
        let mass_matrix = (0..n).map(|a| (0..n).map(|b| text(h.mass_matrix[a * n + b])).collect()).collect();
        let offset = h.offset.iter().map(|&b| text(b)).collect();
        let effective_potential = text(h.effective_potential);
        let (hamiltonian, latex, equations) = match &h.form {
            HamiltonianForm::Exact(e) => {
                let rows = (0..n)
                    .map(|a| CanonicalRow {
                        coord: coordinates[a].clone(),
                        momentum: momenta[a].clone(),
                        coordinate_rate: Some(arena.to_text(e.coordinate_rates[a])),
                        momentum_rate: arena.to_text(e.momentum_rates[a]),
                    })
                    .collect();
                (Some(arena.to_text(e.h)), Some(arena.to_latex(e.h)), rows)
            }
            HamiltonianForm::Structured { .. } => {
                let rows = (0..n)
                    .map(|a| {
                        let rate = arena.simplify(h.momentum_rates_at_velocities[a]);
                        CanonicalRow {
                            coord: coordinates[a].clone(),
                            momentum: momenta[a].clone(),
                            coordinate_rate: None,
                            momentum_rate: arena.to_text(rate),
                        }
                    })
                    .collect();
                (None, None, rows)
            }
        };
        let blocks = h.blocks.iter().map(|b| b.iter().map(|&a| coordinates[a].clone()).collect()).collect();
        Ok(Report::Hamiltonian(HamiltonianReport {
            coordinates,
            momenta,
            hamiltonian,
            latex,
            mass_matrix,
            offset,
            effective_potential,
            blocks,
            max_exact_block: MAX_EXACT_BLOCK,
            equations,
            separable: h.separable,
            verlet: h.verlet_applies(),
            energy_conserved: h.energy_conserved,
        }))
    }

    /// The integrator of `simulate … canonical`: as given, else a symplectic
    /// one for a conservative system with a step (`dt`) — Störmer–Verlet
    /// when H is separable, Gauss4 otherwise — else DOP853.
    pub(crate) fn canonical_method(
        &mut self,
        s: &ast::Simulate,
        dt: Option<f64>,
        span: Span,
    ) -> Result<Method, Diagnostic> {
        let h = self.hamiltonian(Some(span))?;
        match s.method {
            Some((m, method_span)) => {
                let method = method_of(m);
                if method == Method::Verlet && !h.verlet_applies() {
                    let why = if h.separable {
                        "a force or the dissipation depends on the velocities"
                    } else {
                        "the kinetic part of H depends on the coordinates (M or b is not constant)"
                    };
                    return Err(Diagnostic::error(
                        method_span,
                        format!("`verlet` needs a separable Hamiltonian H = T(p) + V(q), but {why}"),
                    )
                    .with_hint("use `method gauss4` for a symplectic method on any conservative system"));
                }
                Ok(method)
            }
            None if h.energy_conserved && dt.is_some() => {
                Ok(if h.verlet_applies() { Method::Verlet } else { Method::Gauss4 })
            }
            None => Ok(Method::Dop853),
        }
    }

    /// Integrates Hamilton's equations from the initial state (its momenta
    /// from `init`'s q and q'), keeping the (q, p) trajectory.
    pub fn run_canonical(&mut self, settings: &RunSettings, span: Option<Span>) -> Result<Report, Diagnostic> {
        let located = |msg: String| match span {
            Some(s) => Diagnostic::error(s, msg),
            None => Diagnostic::error_unlocated(msg),
        };
        self.refuse_constraints(span, "`canonical`", CANONICAL_HINT)?;
        let (q, v) = self.initial_state().ok_or_else(|| no_model(span))?;
        let mut options = Options::new(0.0, settings.t_end).with_tolerances(settings.rtol, settings.atol);
        if let Some(dt) = settings.dt {
            options = options.with_dt(dt);
        }
        let compiled = self.compiled_hamiltonian(span)?.clone();
        let y0 = compiled.phase_point(0.0, &q, &v);
        if let Some(i) = y0.iter().position(|x| !x.is_finite()) {
            return Err(located(format!(
                "the initial momentum `{}` is not finite (the velocity map is singular at the initial state)",
                compiled.state_name(i)
            )));
        }
        let start = Instant::now();
        let mut progress = Progress::new(settings.t_end);
        let sim =
            simulate_canonical(&compiled, &y0, settings.method, &options, &mut |t| progress.step(t)).map_err(|e| {
                match e {
                    CanonicalError::Singular(e) => located(e.to_string()),
                    e => located(format!("cannot start the simulation: {e}")),
                }
            })?;
        progress.finish();
        self.timing.integrate = start.elapsed().as_secs_f64();
        let report = sim_report(&|i| compiled.state_name(i), &sim, &y0, settings, self.timing.clone(), true);
        self.last_run = Some(sim);
        Ok(Report::Simulation(report))
    }
}

fn no_model(span: Option<Span>) -> Diagnostic {
    let d = match span {
        Some(s) => Diagnostic::error(s, "no model is loaded"),
        None => Diagnostic::error_unlocated("no model is loaded"),
    };
    d.with_hint("declare coordinates and a Lagrangian first, or `:load FILE`")
}
