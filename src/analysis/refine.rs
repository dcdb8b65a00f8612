//! The equilibrium search's starts refined on every core: each start's own
//! work — Newton, snapping, the linearization and analysis at the point it
//! finds — depends on no other start, so it is done for all of them at once
//! on copies of the system ([`MechanicalSystem::fork_at_rest`]), and the
//! search then records the results in start order exactly as it would have
//! computed them one after another ([`super::equilibria`]: duplicates,
//! families and degenerate points are decided there). The result is the
//! same; only points that turn out to be duplicates are analyzed in vain.

use rayon::prelude::*;

use super::AnalysisError;
use super::equilibria::{SearchBox, StaticForcing, refine};
use super::stability::{Linearization, StabilityAnalysis};
use super::system::MechanicalSystem;
use crate::numeric::newton::NewtonOptions;

/// A linearization with the outcome of its analysis.
pub(super) type Analyzed = (Linearization, Result<StabilityAnalysis, AnalysisError>);

/// What one start gives on its own (see [`refine`]).
pub(super) struct Refined {
    /// The point Newton converged to, normalized and verified.
    pub(super) converged: Vec<f64>,
    /// That point with coordinates near 0 (or π) snapped onto them.
    pub(super) snapped: Vec<f64>,
    /// The linearization and analysis at `snapped`, when already done.
    pub(super) analysis: Option<Result<Analyzed, AnalysisError>>,
}

/// Pieces of work per thread: enough to even out starts whose Newton runs
/// differ in length.
const PIECES_PER_THREAD: usize = 4;

/// Each start refined with its analysis, in start order, on every core;
/// `None` when there is one core, too few starts to share, or a system that
/// cannot be copied (the search then refines them one by one).
pub(super) fn refine_in_parallel<S: MechanicalSystem + ?Sized>(
    equations: &StaticForcing<'_, S>,
    search_box: &SearchBox,
    newton: &NewtonOptions,
    starts: &[Vec<f64>],
) -> Option<Vec<Option<Refined>>> {
    let threads = rayon::current_num_threads();
    if threads < 2 || starts.len() < 2 * threads {
        return None;
    }
    let pieces = (threads * PIECES_PER_THREAD).min(starts.len());
    let size = starts.len().div_ceil(pieces);
    let forks: Vec<Box<dyn MechanicalSystem + Send>> =
        starts.chunks(size).map(|_| equations.system().fork_at_rest()).collect::<Option<_>>()?;
    let scale = equations.residual_scale();
    let refined: Vec<Vec<Option<Refined>>> = forks
        .into_par_iter()
        .zip(starts.par_chunks(size))
        .map(|(mut system, piece)| {
            let mut equations = StaticForcing::new(&mut *system, scale.to_vec());
            piece.iter().map(|start| refine(&mut equations, search_box, newton, start, true)).collect()
        })
        .collect();
    Some(refined.into_iter().flatten().collect())
}
