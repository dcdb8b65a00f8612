//! The switching surfaces of a system whose forces use `sign`: each
//! argument s of a `sign(s)` in F, compiled with its gradient so that a run
//! crosses the surfaces s = 0 in Filippov's sense
//! ([`crate::numeric::ode::integrate_switched`]): dry friction sticks.

use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::numeric::ode::SwitchingSurfaces;
use crate::symbolic::{ExprArena, ExprId, Func, Node, SymbolId};

/// One kernel per surface over `[t, q, q']`: outputs s, ∂s/∂t, then ∂s/∂y
/// (2n entries).
#[derive(Clone, Debug)]
pub struct Switching {
    /// The kernels, one per surface.
    kernels: Vec<Kernel>,
    /// The length of the state.
    dim: usize,
}

impl Switching {
    /// The surfaces of the forcing `forcing`, whose `vars` are `[t, q, q']`
    /// (and whatever else its kernel reads: an argument that depends on
    /// anything but these, such as a constraint force, is not a surface);
    /// `None` when F has no `sign` of t or the state.
    ///
    /// # Errors
    ///
    /// [`JitError`] when the kernels do not compile.
    pub fn compile(
        arena: &mut ExprArena,
        forcing: &[ExprId],
        vars: &[SymbolId],
        params: &[SymbolId],
    ) -> Result<Option<Switching>, JitError> {
        let surfaces = sign_arguments(arena, forcing, vars, params);
        if surfaces.is_empty() {
            return Ok(None);
        }
        let outputs: Vec<Vec<ExprId>> = surfaces
            .iter()
            .map(|&s| {
                let mut row = vec![s];
                row.extend(vars.iter().map(|&v| arena.diff(s, v)));
                row
            })
            .collect();
        let specs: Vec<KernelSpec> =
            outputs.iter().map(|outputs| KernelSpec { name: "switching_surface", vars, params, outputs }).collect();
        let compiled = jit::compile(arena, &specs)?;
        let kernels = (0..specs.len()).map(|i| compiled.kernel(i).clone()).collect();
        Ok(Some(Switching { kernels, dim: vars.len() - 1 }))
    }

    /// The number of surfaces.
    pub fn count(&self) -> usize {
        self.kernels.len()
    }

    /// The surfaces with the parameter values `params`, ready to evaluate.
    pub fn with_params<'a>(&'a self, params: &'a [f64]) -> SurfacesAt<'a> {
        SurfacesAt { switching: self, params, vars: vec![0.0; 1 + self.dim], out: vec![0.0; 2 + self.dim] }
    }
}

/// Every distinct argument s of `sign(s)` in `roots` that depends on `vars`
/// (t or the state) and on nothing but them and `params`, in the arena's
/// order.
fn sign_arguments(arena: &ExprArena, roots: &[ExprId], vars: &[SymbolId], params: &[SymbolId]) -> Vec<ExprId> {
    let mut found = Vec::new();
    for e in arena.topological_order(roots) {
        let Node::Call(Func::Sign, args) = arena.node(e) else { continue };
        let s = args[0];
        let symbols = arena.free_symbols(s);
        let of_motion = symbols.iter().any(|x| vars.contains(x));
        let readable = symbols.iter().all(|x| vars.contains(x) || params.contains(x));
        if of_motion && readable && !found.contains(&s) {
            found.push(s);
        }
    }
    found
}

/// The surfaces of a [`Switching`] with parameter values, as the integrator
/// reads them.
pub struct SurfacesAt<'a> {
    switching: &'a Switching,
    params: &'a [f64],
    vars: Vec<f64>,
    out: Vec<f64>,
}

impl SwitchingSurfaces for SurfacesAt<'_> {
    fn count(&self) -> usize {
        self.switching.count()
    }

    fn eval(&mut self, k: usize, t: f64, y: &[f64], gradient: &mut [f64]) -> (f64, f64) {
        self.vars[0] = t;
        self.vars[1..].copy_from_slice(y);
        self.switching.kernels[k].call(&self.vars, self.params, &mut self.out);
        gradient.copy_from_slice(&self.out[2..]);
        (self.out[0], self.out[1])
    }
}
