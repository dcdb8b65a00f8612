//! `plot potential`: the potential along one coordinate, or the effective
//! potential of the reduced system when the model has cyclic coordinates,
//! with its stationary points (the sampling is
//! [`crate::analysis::potential`]'s).
//!
//! - Without cyclic coordinates: V along q, the other coordinates at their
//!   initial values, t = 0 (or V − T₀, or −L at rest; see
//!   [`crate::analysis::static_potential`]).
//! - With cyclic coordinates (and no constraints): each cyclic momentum is
//!   held at its value in the initial state, or as given, exactly as in
//!   `equilibria`; the model is Routh-reduced and the curve is the
//!   effective potential V_eff = −R at zero kept velocities. For a natural
//!   system that is V + ½ pᵀ M_cc⁻¹ p (the centrifugal barrier of a central
//!   force); its stationary points are exactly the steady motions
//!   `equilibria` reports.

use std::f64::consts::PI;

use crate::Error;
use crate::analysis::{self, PotentialKind};

use super::Engine;
use super::domains::coordinate_domains;
use super::equations::refuse_constraints;
use super::error::{ConstrainedFeature, EngineError};
use super::report::PotentialCurve;
use super::settings::{PotentialSettings, SearchSettings};

impl Engine {
    /// The potential along a coordinate, as `plot potential` draws it.
    ///
    /// # Errors
    ///
    /// [`EngineError::UnknownCoordinate`], [`EngineError::CyclicPotential`]
    /// along a cyclic coordinate, [`EngineError::EmptyRange`],
    /// [`EngineError::NotCyclicMomentum`], [`EngineError::ConstraintsUnsupported`]
    /// for held momenta on a constrained model, [`EngineError::PotentialUndefined`]
    /// when it is nowhere finite on the range, and [`Error::Reduction`].
    pub fn potential(&mut self, settings: &PotentialSettings) -> Result<PotentialCurve, Error> {
        let loaded = self.loaded()?;
        let system = loaded.system.clone();
        let model = &system.model;
        let name = &settings.coordinate;
        let Some(c) = model.coord_index(name) else {
            return Err(EngineError::UnknownCoordinate {
                name: name.clone(),
                coordinates: model.coords.iter().map(|c| c.name.clone()).collect(),
            }
            .into());
        };
        if let Some((lo, hi)) = settings.range.filter(|(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo < hi)) {
            return Err(EngineError::EmptyRange { lo, hi }.into());
        }
        if !settings.momenta.is_empty() {
            refuse_constraints(loaded, ConstrainedFeature::HeldMomenta)?;
        }
        let cyclic_names = self.cyclic_coordinates();
        if let Some((momentum, _)) = settings.momenta.iter().find(|(m, _)| !cyclic_names.contains(m)) {
            return Err(EngineError::NotCyclicMomentum { name: format!("p_{momentum}"), cyclic: cyclic_names }.into());
        }
        let params = self.parameter_values();
        let (q0, _) = self.initial_state()?;
        // A constrained model is not reduced (as in `equilibria`): it gets V.
        let cyclic = analysis::reducible_coordinates(&system);
        if cyclic.contains(&c) {
            return Err(EngineError::CyclicPotential { name: name.clone() }.into());
        }
        let traj_range = self
            .last_run
            .as_ref()
            .filter(|sim| sim.outcome.trajectory.dim == 2 * q0.len())
            .and_then(|sim| crate::plot::padded_range(sim.outcome.trajectory.iter().map(|(_, y)| y[c]), 0.5));
        let domain = coordinate_domains(&system, &params)?[c];
        let range = settings.range.unwrap_or_else(|| {
            let window = if model.coords[c].angle {
                (-1.25 * PI, 1.25 * PI)
            } else {
                traj_range.unwrap_or((q0[c] - q0[c].abs().max(1.0), q0[c] + q0[c].abs().max(1.0)))
            };
            // The default window stays inside the coordinate's domain.
            domain.and_then(|d| d.fit(window.0, window.1)).unwrap_or(window)
        });
        let kept: Vec<usize> = (0..q0.len()).filter(|a| !cyclic.contains(a)).collect();
        let held: Vec<(String, f64)> =
            kept.iter().filter(|&&a| a != c).map(|&a| (model.coords[a].name.clone(), q0[a])).collect();
        let mut state: Vec<f64> = kept.iter().map(|&a| q0[a]).collect();
        state.extend(std::iter::repeat_n(0.0, kept.len()));
        let index = kept.iter().position(|&a| a == c).unwrap_or(0);
        let (sampled, kind, held_momenta) = if cyclic.is_empty() {
            let mut arena = model.arena.scratch();
            let (v, kind) = analysis::static_potential(model, &mut arena);
            (analysis::sample_along(&system, &mut arena, v, index, &state, &params, range), kind, Vec::new())
        } else {
            let search = SearchSettings { ranges: Vec::new(), momenta: settings.momenta.clone() };
            let values = self.held_momenta(&search)?;
            let held_momenta: Vec<(String, f64)> =
                cyclic.iter().zip(&values).map(|(&a, &p)| (model.coords[a].name.clone(), p)).collect();
            let reduction = analysis::reduce(&system, &cyclic, &values)?;
            let Some(reduced) = reduction.system.as_ref() else { return Err(EngineError::NoPotential.into()) };
            let mut arena = reduced.model.arena.scratch();
            let v = analysis::effective_potential(reduced, &mut arena);
            let sampled = analysis::sample_along(reduced, &mut arena, v, index, &state, &params, range);
            (sampled, PotentialKind::Effective, held_momenta)
        };
        let Some(sampled) = sampled else {
            return Err(EngineError::PotentialUndefined { kind, coordinate: name.clone(), range }.into());
        };
        Ok(PotentialCurve {
            coordinate: name.clone(),
            kind,
            momenta: held_momenta,
            held,
            range,
            pieces: sampled.pieces,
            stationary: sampled.stationary,
        })
    }
}
