//! The model stage: names resolved, expressions typed and lowered into the
//! symbolic arena, particles and gravity turned into `T` and `V`, and the
//! Lagrangian, generalized forces, dissipation, constraints and initial
//! state collected into one [`Model`]. Rigid bodies are lowered in
//! [`bodies`].
//!
//! Entry point: [`Model::build`] over the model statements of an AST. The
//! stage reads no files: `use` goes through the embedded stdlib or a
//! [`SourceLoader`] the caller provides.

pub mod bodies;
pub mod error;
pub mod frames;
pub mod inertia;
pub mod lower;
pub mod matrix;
pub mod quaternion;
pub mod stdlib;
pub mod ty;
pub mod units;

use std::collections::HashMap;

use crate::symbolic::{ExprArena, ExprId, SymbolId};
use crate::syntax::ast::{Ast, Energy, Expr, Ident, Item, ItemKind, Stmt};
use crate::syntax::diagnostic::{Diagnostic, Diagnostics};
use crate::syntax::source::{SourceId, Sources};
use crate::syntax::span::Span;

pub use bodies::RigidBody;
pub use error::ModelError;
pub use inertia::InertiaParts;
pub use lower::{BUILTINS, Binding, Lowerer, Scope};
pub use ty::Value;

/// Loads the text behind a `use` path that is not in the embedded stdlib.
pub trait SourceLoader {
    /// Adds the file `path` (as written, relative to the file `from`) to
    /// `sources` and returns its id, or says why it cannot.
    fn load(&mut self, sources: &mut Sources, path: &str, from: SourceId) -> Result<SourceId, String>;
}

/// A loader that finds nothing beyond the embedded stdlib.
pub struct NoFiles;

impl SourceLoader for NoFiles {
    fn load(&mut self, _: &mut Sources, path: &str, _: SourceId) -> Result<SourceId, String> {
        Err(format!("no file `{path}` is available here"))
    }
}

/// A generalized coordinate.
#[derive(Clone, Debug)]
pub struct Coord {
    /// Its name.
    pub name: String,
    /// `: angle`: 2π-periodic.
    pub angle: bool,
    /// `in LOW..HIGH`: where the coordinate has physical meaning.
    pub domain: Option<CoordDomain>,
    /// Position symbol `q`.
    pub q: SymbolId,
    /// Velocity symbol `q'`.
    pub velocity: SymbolId,
    /// Acceleration symbol `q''`.
    pub acceleration: SymbolId,
    /// Where it was declared.
    pub span: Span,
}

/// A coordinate's physical domain `LOW..HIGH`: constant expressions over
/// the parameters, `None` for an unbounded end (`inf`, `-inf`).
#[derive(Clone, Debug)]
pub struct CoordDomain {
    /// The lower end, if bounded.
    pub lo: Option<ExprId>,
    /// The upper end, if bounded.
    pub hi: Option<ExprId>,
    /// The `in LOW..HIGH` in the source.
    pub span: Span,
}

/// A parameter: a named constant that can be changed without re-deriving.
#[derive(Clone, Debug)]
pub struct Param {
    /// Its name.
    pub name: String,
    /// Its symbol.
    pub symbol: SymbolId,
    /// Its defining constant expression (over earlier parameters).
    pub definition: ExprId,
    /// Where it was declared.
    pub span: Span,
    /// Declared with `input`: a specified input, a function of time given
    /// to `simulate` (`with u = …`), elsewhere the constant (0 unless `set`).
    pub input: bool,
}

/// A point mass (for plots and animations, and for gravity).
#[derive(Clone, Debug)]
pub struct Point {
    /// The particle's name.
    pub name: String,
    /// Its mass.
    pub mass: ExprId,
    /// Its position components (in its frame's coordinates when it has one).
    pub position: Vec<ExprId>,
    /// The frame its position is written in; `None`: the inertial frame.
    pub frame: Option<frames::FrameId>,
}

/// A constraint `lhs = rhs` on the motion, with its Lagrange multiplier.
///
/// Holonomic when `function` involves no velocity; otherwise a velocity
/// constraint, which must be linear in the velocities (checked by `derive`).
#[derive(Clone, Debug)]
pub struct Constraint {
    /// The multiplier's name: the constraint's name, or `lambdaK` for the
    /// K-th constraint (counting from 1) when it has none.
    pub name: String,
    /// The multiplier's symbol (it may appear in commands and in forces, nowhere else in the model).
    pub multiplier: SymbolId,
    /// `lhs − rhs`, which vanishes on every allowed motion.
    pub function: ExprId,
    /// The statement.
    pub span: Span,
}

/// Initial position and velocity expressions of one coordinate (constants).
#[derive(Clone, Debug, Default)]
pub struct Initial {
    /// `init q = …`.
    pub position: Option<ExprId>,
    /// `init q' = …`.
    pub velocity: Option<ExprId>,
}

/// A resolved model: everything `derive` needs, as expressions in one arena.
#[derive(Clone, Debug)]
pub struct Model {
    /// All expression nodes.
    pub arena: ExprArena,
    /// The independent variable: the time symbol `t`, or the variable of
    /// `along x` (whose name the symbol then has), for a model that is a
    /// functional of paths. Every stage treats both alike; only the words
    /// of reports differ.
    pub time: SymbolId,
    /// The `along x` statement, when the model is a functional ∫L dx of
    /// paths rather than a motion in time.
    pub along: Option<Span>,
    /// Generalized coordinates, in declaration order.
    pub coords: Vec<Coord>,
    /// Parameters, in declaration order.
    pub params: Vec<Param>,
    /// L(q, q', t).
    pub lagrangian: ExprId,
    /// T, when the model gives energies rather than `L`.
    pub kinetic: Option<ExprId>,
    /// V, when the model gives energies rather than `L`.
    pub potential: Option<ExprId>,
    /// Generalized forces Q_a from `force on` and `force at`, per coordinate.
    /// They may depend on constraint multipliers (friction μ|N|); then the
    /// multipliers and accelerations are found together (`derive::System::is_coupled`).
    pub forces: Vec<ExprId>,
    /// The Rayleigh dissipation function R (zero when absent).
    pub dissipation: ExprId,
    /// Initial values per coordinate.
    pub init: Vec<Initial>,
    /// Particles.
    pub points: Vec<Point>,
    /// Rigid bodies.
    pub bodies: Vec<RigidBody>,
    /// Moving reference frames, in declaration order.
    pub frames: Vec<frames::Frame>,
    /// The `rotation` bodies' initial orientations and angular velocities
    /// as written, in declaration order (`set NAME.omega` replaces them).
    pub rotations: Vec<quaternion::RotationInit>,
    /// Constraints, in declaration order.
    pub constraints: Vec<Constraint>,
    /// The span of the statement that defines the Lagrangian (for later errors).
    pub lagrangian_span: Span,
    /// Warnings found while building (never errors).
    pub warnings: Diagnostics,
    /// The dimensions of coordinates and parameters when the model writes
    /// units (and so was checked); `None` for a model without units.
    pub dimensions: Option<crate::units::Dimensions>,
    scope: Scope,
}

/// The `(symbol, rate)` pairs of the total time derivative d/dt.
pub(crate) fn time_rates(arena: &mut ExprArena, time: SymbolId, coords: &[Coord]) -> Vec<(SymbolId, ExprId)> {
    let one = arena.one();
    let mut rates = vec![(time, one)];
    for c in coords {
        let v = arena.sym(c.velocity);
        let a = arena.sym(c.acceleration);
        rates.push((c.q, v));
        rates.push((c.velocity, a));
    }
    rates
}

/// Model statements of an AST with the source each came from, `use`s expanded.
struct Collected {
    items: Vec<Item>,
}

impl Model {
    /// Resolves and lowers the model statements of `ast` (commands are
    /// ignored). Reports every error found, not only the first.
    pub fn build(ast: &Ast, sources: &mut Sources, loader: &mut dyn SourceLoader) -> Result<Model, Diagnostics> {
        let items: Vec<Item> = ast
            .stmts
            .iter()
            .filter_map(|s| match s {
                Stmt::Item(i) => Some(i.clone()),
                Stmt::Command(_) => None,
            })
            .collect();
        Model::build_items(&items, sources, loader)
    }

    /// As [`Model::build`], from model statements.
    pub fn build_items(
        items: &[Item],
        sources: &mut Sources,
        loader: &mut dyn SourceLoader,
    ) -> Result<Model, Diagnostics> {
        let mut errors = Diagnostics::new();
        let collected = expand_uses(items, sources, loader, &mut errors, 0);
        let mut builder = Builder::default();
        builder.declare(&collected.items, &mut errors);
        let model = builder.finish(&collected.items, &mut errors);
        if errors.has_errors() {
            return Err(errors);
        }
        let mut model = model.ok_or(errors)?;
        model.dimensions = units::check_dimensions(&collected.items)?;
        Ok(model)
    }

    /// The name of the independent variable: `t`, or `x` in a model `along x`.
    pub fn independent(&self) -> &str {
        self.arena.symbol_name(self.time)
    }

    /// Whether the model is a functional of paths (`along x`), not a motion in time.
    pub fn is_path(&self) -> bool {
        self.along.is_some()
    }

    /// The index of a coordinate by name.
    pub fn coord_index(&self, name: &str) -> Option<usize> {
        self.coords.iter().position(|c| c.name == name)
    }

    /// The index of a parameter by name.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }

    /// `(symbol, rate)` pairs of d/dt.
    pub fn time_rates(&mut self) -> Vec<(SymbolId, ExprId)> {
        time_rates(&mut self.arena, self.time, &self.coords)
    }

    /// Parameter values in declaration order, each definition evaluated with
    /// the values before it, and `overrides` (from `set`) taking precedence.
    pub fn parameter_values(&self, overrides: &HashMap<String, f64>) -> Vec<f64> {
        let by_index: Vec<Option<f64>> = self.params.iter().map(|p| overrides.get(&p.name).copied()).collect();
        self.parameter_values_with(&by_index)
    }

    /// As [`Model::parameter_values`], with the values set given by index
    /// (`None` where the definition applies).
    pub fn parameter_values_with(&self, overrides: &[Option<f64>]) -> Vec<f64> {
        let mut values: Vec<f64> = Vec::with_capacity(self.params.len());
        for (i, p) in self.params.iter().enumerate() {
            let v = match overrides.get(i).copied().flatten() {
                Some(v) => v,
                None => {
                    let params = &self.params;
                    crate::symbolic::eval::eval(&self.arena, p.definition, &mut |s| {
                        params
                            .iter()
                            .position(|q| q.symbol == s)
                            .and_then(|i| values.get(i).copied())
                            .unwrap_or(f64::NAN)
                    })
                }
            };
            values.push(v);
        }
        values
    }

    /// Evaluates a constant expression (over parameters) with given values.
    pub fn eval_constant(&self, e: ExprId, param_values: &[f64]) -> f64 {
        crate::symbolic::eval::eval(&self.arena, e, &mut |s| {
            self.params.iter().position(|q| q.symbol == s).map_or(f64::NAN, |i| param_values[i])
        })
    }

    /// Lowers an expression written in a command (`print`, `plot`) in this
    /// model's scope; accelerations are allowed there.
    pub fn lower_expression(&mut self, e: &Expr) -> Result<Value, ModelError> {
        let rates = time_rates(&mut self.arena, self.time, &self.coords);
        let mut lowerer = Lowerer::new(&mut self.arena, &mut self.scope, self.time, rates);
        lowerer.lower(e)
    }

    /// Lowers an `inertia` expression written as a command to its tensor
    /// and the parts it was made of (mass, centre of mass, shift).
    pub fn lower_inertia(&mut self, inertia: &crate::syntax::ast::Inertia) -> Result<InertiaParts, ModelError> {
        let rates = time_rates(&mut self.arena, self.time, &self.coords);
        let mut lowerer = Lowerer::new(&mut self.arena, &mut self.scope, self.time, rates);
        inertia::lower_inertia(&mut lowerer, inertia, &lower::Locals::new())
    }

    /// Makes a name known in this model's scope (multipliers, momenta).
    pub fn bind_known(&mut self, name: &str, value: Value, span: Span) {
        self.scope.set_known(name, value, span);
    }

    /// Where a name in scope was defined.
    pub fn binding_span(&self, name: &str) -> Option<Span> {
        self.scope.span(name)
    }

    /// Every name in scope (for completion).
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.scope.names().map(str::to_string).collect();
        v.sort();
        v
    }

    /// The binding of a name in scope.
    pub fn binding(&self, name: &str) -> Option<&Binding> {
        self.scope.get(name)
    }

    /// True when `e` contains an acceleration symbol.
    pub fn has_acceleration(&self, e: ExprId) -> bool {
        let accs: Vec<SymbolId> = self.coords.iter().map(|c| c.acceleration).collect();
        self.arena.depends_on_any(e, &accs)
    }
}

/// Splices the statements of `use`d files in place of each `use`.
fn expand_uses(
    items: &[Item],
    sources: &mut Sources,
    loader: &mut dyn SourceLoader,
    errors: &mut Diagnostics,
    depth: usize,
) -> Collected {
    let mut out = Vec::new();
    for item in items {
        let ItemKind::Use(path) = &item.kind else {
            out.push(item.clone());
            continue;
        };
        let fail =
            |reason: String| ModelError::Use { path: path.value.clone(), reason, span: path.span }.to_diagnostic();
        if depth > 16 {
            errors.push(fail("files `use` each other in a cycle".into()));
            continue;
        }
        let id = match stdlib::embedded(&path.value) {
            Some((name, text)) => {
                let display = format!("{name}.mech");
                sources.find(&display).unwrap_or_else(|| sources.add(display, text))
            }
            None => match loader.load(sources, &path.value, path.span.source) {
                Ok(id) => id,
                Err(reason) => {
                    errors.push(fail(reason));
                    continue;
                }
            },
        };
        match crate::syntax::parse(sources, id) {
            Ok(ast) => {
                let inner = ast.into_items();
                out.extend(expand_uses(&inner, sources, loader, errors, depth + 1).items);
            }
            Err(ds) => errors.0.extend(ds.0),
        }
    }
    Collected { items: out }
}

/// Accumulates the model while statements are processed.
#[derive(Default)]
struct Builder {
    arena: ExprArena,
    scope: Scope,
    coords: Vec<Coord>,
    params: Vec<(Ident, Expr)>,
    /// The unit written after each parameter's value (parallel to `params`).
    param_units: Vec<Option<crate::syntax::ast::UnitExpr>>,
    /// The names declared with `input` (among `params`, with the value 0).
    inputs: Vec<String>,
    /// Multipliers of the constraints, in order: (name, symbol).
    multipliers: Vec<(String, SymbolId)>,
    /// `along x`: the independent variable's name and the statement.
    along: Option<(Ident, Span)>,
    /// The quaternions of `rotation` bodies, in declaration order.
    quaternions: Vec<QuaternionDecl>,
}

/// The quaternion of one `body … rotation q`, declared in pass 1.
struct QuaternionDecl {
    /// The body's name.
    body: String,
    /// `q` as written.
    name: Ident,
    /// The indices of `q.w`, `q.x`, `q.y`, `q.z` among the coordinates.
    coords: [usize; 4],
    /// The multiplier of |q| = 1.
    multiplier: SymbolId,
    /// The `body` statement.
    span: Span,
}

impl Builder {
    /// Declares the four coordinates `q.w`, `q.x`, `q.y`, `q.z` and the name
    /// `q` of a `body … rotation q`.
    fn declare_quaternion(&mut self, body: &Ident, q: &Ident, span: Span) -> Result<(), ModelError> {
        let mut coords = Vec::with_capacity(4);
        let mut components = Vec::with_capacity(4);
        for suffix in quaternion::COMPONENTS {
            let name = format!("{}.{suffix}", q.name);
            let index = self.coords.len();
            let symbol = self.arena.symbol(&name);
            let velocity = self.arena.symbol(&format!("{name}'"));
            let acceleration = self.arena.symbol(&format!("{name}''"));
            let ident = Ident { name: name.clone(), span: q.span };
            self.scope.define(&ident, Binding::Coord { index, q: symbol, velocity, acceleration })?;
            self.coords.push(Coord {
                name,
                angle: false,
                domain: None,
                q: symbol,
                velocity,
                acceleration,
                span: q.span,
            });
            coords.push(index);
            components.push(symbol);
        }
        let components = [components[0], components[1], components[2], components[3]];
        self.scope.define(q, Binding::Quaternion { components })?;
        let coords = [coords[0], coords[1], coords[2], coords[3]];
        let multiplier = self.arena.symbol(&format!("|{}|", q.name));
        self.quaternions.push(QuaternionDecl { body: body.name.clone(), name: q.clone(), coords, multiplier, span });
        Ok(())
    }

    /// Pass 1: declare every coordinate, parameter, `let` and `fn`.
    fn declare(&mut self, items: &[Item], errors: &mut Diagnostics) {
        for item in items {
            let result = match &item.kind {
                ItemKind::Coord(defs) => {
                    for d in defs {
                        let index = self.coords.len();
                        let q = self.arena.symbol(&d.name.name);
                        let velocity = self.arena.symbol(&format!("{}'", d.name.name));
                        let acceleration = self.arena.symbol(&format!("{}''", d.name.name));
                        match self.scope.define(&d.name, Binding::Coord { index, q, velocity, acceleration }) {
                            Ok(()) => self.coords.push(Coord {
                                name: d.name.name.clone(),
                                angle: d.angle || units::is_angle(d.unit.as_ref()),
                                domain: None,
                                q,
                                velocity,
                                acceleration,
                                span: d.name.span,
                            }),
                            Err(e) => errors.push(e.to_diagnostic()),
                        }
                    }
                    Ok(())
                }
                ItemKind::Param(defs) => {
                    for d in defs {
                        let s = self.arena.symbol(&d.name.name);
                        match self.scope.define(&d.name, Binding::Param(s)) {
                            Ok(()) => {
                                self.params.push((d.name.clone(), d.value.clone()));
                                self.param_units.push(d.unit.clone());
                            }
                            Err(e) => errors.push(e.to_diagnostic()),
                        }
                    }
                    Ok(())
                }
                ItemKind::Input(names) => {
                    for name in names {
                        let s = self.arena.symbol(&name.name);
                        let zero = Expr {
                            kind: crate::syntax::ast::ExprKind::Number { text: "0".into(), value: 0.0 },
                            span: name.span,
                        };
                        match self.scope.define(name, Binding::Param(s)) {
                            Ok(()) => {
                                self.params.push((name.clone(), zero));
                                self.param_units.push(None);
                                self.inputs.push(name.name.clone());
                            }
                            Err(e) => errors.push(e.to_diagnostic()),
                        }
                    }
                    Ok(())
                }
                ItemKind::Along { variable: name, .. } => match &self.along {
                    Some((_, previous)) => Err(ModelError::AlongTwice { span: item.span, previous: *previous }),
                    None => {
                        self.along = Some((name.clone(), item.span));
                        let symbol = self.arena.symbol(&name.name);
                        let value = Value::Scalar(self.arena.sym(symbol));
                        self.scope.define(name, Binding::Known(value))
                    }
                },
                ItemKind::Body { name, orientation: crate::syntax::ast::Orientation::Rotation(q), .. } => {
                    self.declare_quaternion(name, q, item.span)
                }
                ItemKind::Let { name, value } => self.scope.define(name, Binding::Let(Box::new(value.clone()))),
                ItemKind::Fn { name, params, body } => {
                    self.scope.define(name, Binding::Fn { params: params.clone(), body: Box::new(body.clone()) })
                }
                ItemKind::Constraint { name, .. } => {
                    // The K-th constraint's multiplier is `lambdaK` unless named.
                    let ident = name.clone().unwrap_or_else(|| Ident {
                        name: format!("lambda{}", self.multipliers.len() + 1),
                        span: item.span,
                    });
                    let symbol = self.arena.symbol(&ident.name);
                    self.multipliers.push((ident.name.clone(), symbol));
                    let value = Value::Scalar(self.arena.sym(symbol));
                    self.scope.define(&ident, Binding::Known(value))
                }
                _ => Ok(()),
            };
            if let Err(e) = result {
                errors.push(e.to_diagnostic());
            }
        }
    }

    /// Pass 2: lower everything else and assemble the model.
    fn finish(mut self, items: &[Item], errors: &mut Diagnostics) -> Option<Model> {
        let time = self.arena.symbol(self.along.as_ref().map_or("t", |(name, _)| name.name.as_str()));
        let rates = time_rates(&mut self.arena, time, &self.coords);
        let n = self.coords.len();
        let param_symbols: Vec<SymbolId> = self.params.iter().map(|(name, _)| self.arena.symbol(&name.name)).collect();
        let mut lw = Lowerer::new(&mut self.arena, &mut self.scope, time, rates);
        let mut report = |e: ModelError| errors.push(e.to_diagnostic());

        // Parameters: constants over earlier parameters.
        let mut params = Vec::with_capacity(self.params.len());
        for (i, (name, value)) in self.params.iter().enumerate() {
            let Ok(def) = lw.lower_scalar(value).map_err(&mut report) else { continue };
            let def = units::in_si(lw.arena, def, self.param_units[i].as_ref());
            let mut later: Vec<SymbolId> = param_symbols[i..].to_vec();
            later.push(time);
            later.extend(self.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]));
            later.extend(self.multipliers.iter().map(|(_, s)| *s));
            if let Some(bad) = non_constant(lw.arena, def, &later) {
                report(ModelError::NotConstant {
                    what: format!("parameter `{}`", name.name),
                    name: bad,
                    span: value.span,
                });
                continue;
            }
            let input = self.inputs.contains(&name.name);
            params.push(Param {
                name: name.name.clone(),
                symbol: param_symbols[i],
                definition: def,
                span: name.span,
                input,
            });
        }

        // Domains: constant expressions over the parameters.
        let mut dynamic_symbols: Vec<SymbolId> = vec![time];
        dynamic_symbols.extend(self.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]));
        dynamic_symbols.extend(self.multipliers.iter().map(|(_, s)| *s));
        for item in items {
            let ItemKind::Coord(defs) = &item.kind else { continue };
            for def in defs {
                let Some(domain) = &def.domain else { continue };
                let Some(coord) = self.coords.iter_mut().find(|c| c.name == def.name.name) else { continue };
                let mut end = |bound: &Option<Expr>| -> Result<Option<ExprId>, ModelError> {
                    let Some(bound) = bound else { return Ok(None) };
                    let e = lw.lower_scalar(bound)?;
                    match non_constant(lw.arena, e, &dynamic_symbols) {
                        Some(name) => Err(ModelError::NotConstant {
                            what: format!("the domain of `{}`", def.name.name),
                            name,
                            span: bound.span,
                        }),
                        None => Ok(Some(e)),
                    }
                };
                match end(&domain.lo).and_then(|lo| Ok((lo, end(&domain.hi)?))) {
                    Ok((lo, hi)) => coord.domain = Some(CoordDomain { lo, hi, span: domain.span }),
                    Err(e) => report(e),
                }
            }
        }

        // A unit quaternion's components lie in −1..1.
        for decl in &self.quaternions {
            for &index in &decl.coords {
                let (lo, hi) = (lw.arena.num(crate::symbolic::Number::int(-1)), lw.arena.one());
                self.coords[index].domain = Some(CoordDomain { lo: Some(lo), hi: Some(hi), span: decl.name.span });
            }
        }

        let mut kinetic: Vec<ExprId> = Vec::new();
        let mut potential: Vec<ExprId> = Vec::new();
        let mut lagrangian: Option<(ExprId, Span)> = None;
        let mut energy_spans: HashMap<&'static str, Span> = HashMap::new();
        let mut first_energy_source: Option<(String, Span)> = None;
        let mut points: Vec<Point> = Vec::new();
        let mut point_spans: Vec<Span> = Vec::new();
        let mut gravity: Option<(Vec<ExprId>, Span, Option<frames::FrameId>)> = None;
        let mut forces: Vec<Vec<ExprId>> = vec![Vec::new(); n];
        let mut point_forces: Vec<(Vec<ExprId>, Vec<ExprId>, Span)> = Vec::new();
        let mut torques: Vec<(Ident, Vec<ExprId>, Option<Ident>)> = Vec::new();
        let mut dissipation: Vec<ExprId> = Vec::new();
        let mut init: Vec<Initial> = vec![Initial::default(); n];
        let dynamic: Vec<SymbolId> = std::iter::once(time)
            .chain(self.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]))
            .chain(self.multipliers.iter().map(|(_, s)| *s))
            .collect();
        let accelerations: Vec<SymbolId> = self.coords.iter().map(|c| c.acceleration).collect();
        let multipliers = self.multipliers.clone();
        // Multipliers are unknowns of the motion: known in commands and forces, nowhere else in the model.
        let no_multiplier = |arena: &ExprArena, e: ExprId, span: Span| match multipliers
            .iter()
            .find(|(_, s)| arena.depends_on(e, *s))
        {
            Some((name, _)) => Err(ModelError::MultiplierInModel { name: name.clone(), span }),
            None => Ok(()),
        };
        let only_state = |arena: &ExprArena, e: ExprId, place: &str, span: Span| {
            if arena.depends_on_any(e, &accelerations) {
                Err(ModelError::Acceleration { place: place.to_string(), span })
            } else {
                Ok(())
            }
        };
        let no_acceleration = |arena: &ExprArena, e: ExprId, place: &str, span: Span| {
            only_state(arena, e, place, span)?;
            no_multiplier(arena, e, span)
        };
        let mut bodies: Vec<RigidBody> = Vec::new();
        let mut constraints: Vec<Constraint> = Vec::new();
        let mut constraint_count = 0;
        let mut body_inits: Vec<(Ident, Ident, Expr)> = Vec::new();

        // Frames first, so that particles and fields can be placed in any of them.
        let moving: Vec<SymbolId> = dynamic[1..].to_vec();
        let mut frame_list: Vec<frames::Frame> = Vec::new();
        for item in items {
            let ItemKind::Frame { name, motion } = &item.kind else { continue };
            if let Some(previous) = frame_list.iter().find(|f| f.name == name.name) {
                report(ModelError::Duplicate { name: name.name.clone(), span: name.span, previous: previous.span });
                continue;
            }
            match frames::Frame::lower(&mut lw, &name.name, motion, item.span, &moving, &param_symbols) {
                Ok(frame) => frame_list.push(frame),
                Err(e) => report(e),
            }
        }
        let frame_of = |name: &crate::syntax::ast::Ident| match frame_list.iter().position(|f| f.name == name.name) {
            Some(i) => Ok(frames::FrameId(i)),
            None => Err(ModelError::UnknownFrame {
                name: name.name.clone(),
                span: name.span,
                frames: frame_list.iter().map(|f| f.name.clone()).collect(),
            }),
        };

        for item in items {
            let r: Result<(), ModelError> = (|| {
                match &item.kind {
                    ItemKind::Energy { which, target_span, value } => {
                        let key = match which {
                            Energy::Kinetic => "T",
                            Energy::Potential => "V",
                            Energy::Lagrangian => "L",
                        };
                        if let Some(prev) = energy_spans.get(key) {
                            return Err(ModelError::Duplicate {
                                name: key.into(),
                                span: *target_span,
                                previous: *prev,
                            });
                        }
                        energy_spans.insert(key, *target_span);
                        let e = lw.lower_scalar(value)?;
                        no_acceleration(lw.arena, e, "the Lagrangian", value.span)?;
                        match which {
                            Energy::Kinetic => {
                                kinetic.push(e);
                                first_energy_source.get_or_insert(("`T`".into(), item.span));
                            }
                            Energy::Potential => {
                                potential.push(e);
                                first_energy_source.get_or_insert(("`V`".into(), item.span));
                            }
                            Energy::Lagrangian => lagrangian = Some((e, item.span)),
                        }
                    }
                    ItemKind::Particle { name, mass, position, frame } => {
                        let frame = frame.as_ref().map(frame_of).transpose()?;
                        let m = lw.lower_scalar(mass)?;
                        let r = lw.lower_point(position)?;
                        no_acceleration(lw.arena, m, "a mass", mass.span)?;
                        for &c in &r {
                            no_acceleration(lw.arena, c, "a position", position.span)?;
                        }
                        let rates = lw.rates.clone();
                        let v: Vec<ExprId> = match frame {
                            None => r.iter().map(|&c| lw.arena.chain(c, &rates)).collect(),
                            Some(f) => frame_list[f.0].velocity(lw.arena, &r, &rates).to_vec(),
                        };
                        let v2 = ty::dot(lw.arena, &v, &v);
                        let half = lw.arena.num(crate::symbolic::Number::ratio(1, 2));
                        kinetic.push(lw.arena.mul(&[half, m, v2]));
                        first_energy_source.get_or_insert((format!("particle `{}`", name.name), item.span));
                        points.push(Point { name: name.name.clone(), mass: m, position: r, frame });
                        point_spans.push(item.span);
                    }
                    ItemKind::Gravity { field: g, frame } => {
                        let frame = frame.as_ref().map(frame_of).transpose()?;
                        if let Some((_, prev, _)) = &gravity {
                            return Err(ModelError::Duplicate {
                                name: "gravity".into(),
                                span: item.span,
                                previous: *prev,
                            });
                        }
                        let field = lw.lower_vector(g)?;
                        for &c in &field {
                            no_acceleration(lw.arena, c, "a gravitational field", g.span)?;
                        }
                        gravity = Some((field, item.span, frame));
                    }
                    ItemKind::ForceOn { coord, value } => {
                        let Some(Binding::Coord { index, .. }) = lw.scope.get(&coord.name).cloned() else {
                            return Err(ModelError::NotACoordinate { name: coord.name.clone(), span: coord.span });
                        };
                        let q = lw.lower_scalar(value)?;
                        // A force may use constraint forces (friction μ|N|): the
                        // multipliers are then found with the accelerations.
                        only_state(lw.arena, q, "a force", value.span)?;
                        forces[index].push(q);
                    }
                    ItemKind::ForceAt { point, force } => {
                        let r = lw.lower_vector(point)?;
                        let f = lw.lower_vector(force)?;
                        for &c in &f {
                            only_state(lw.arena, c, "a force", force.span)?;
                        }
                        for &c in &r {
                            no_acceleration(lw.arena, c, "a position", point.span)?;
                        }
                        point_forces.push((r, f, item.span));
                    }
                    ItemKind::Torque { body, value, from } => {
                        let zero = lw.arena.zero();
                        let tau = match lw.lower(value)? {
                            Value::Scalar(s) => vec![zero, zero, s],
                            Value::Vector(mut v) => {
                                v.resize(3, zero);
                                v
                            }
                            other => {
                                return Err(ModelError::TypeMismatch {
                                    expected: "a torque (a vector, or a scalar about z for a planar body)".into(),
                                    found: other.ty(),
                                    span: value.span,
                                });
                            }
                        };
                        for &c in &tau {
                            only_state(lw.arena, c, "a torque", value.span)?;
                        }
                        torques.push((body.clone(), tau, from.clone()));
                    }
                    ItemKind::Dissipation(value) => {
                        let r = lw.lower_scalar(value)?;
                        no_acceleration(lw.arena, r, "a dissipation function", value.span)?;
                        dissipation.push(r);
                    }
                    ItemKind::Init(assigns) => {
                        for a in assigns {
                            if let Some(member) = &a.member {
                                body_inits.push((a.name.clone(), member.clone(), a.value.clone()));
                                continue;
                            }
                            let Some(Binding::Coord { index, .. }) = lw.scope.get(&a.name.name).cloned() else {
                                return Err(ModelError::NotACoordinate {
                                    name: a.name.name.clone(),
                                    span: a.name.span,
                                });
                            };
                            let v = lw.lower_scalar(&a.value)?;
                            let v = units::in_si(lw.arena, v, a.unit.as_ref());
                            if let Some(bad) = non_constant(lw.arena, v, &dynamic) {
                                return Err(ModelError::NotConstant {
                                    what: "an initial value".into(),
                                    name: bad,
                                    span: a.value.span,
                                });
                            }
                            if a.velocity {
                                init[index].velocity = Some(v);
                            } else {
                                init[index].position = Some(v);
                            }
                        }
                    }
                    ItemKind::Body { name, mass, position, inertia, orientation, frame } => {
                        let frame = frame.as_ref().map(frame_of).transpose()?;
                        let stmt = bodies::BodyStmt { name, mass, position, inertia, orientation, span: item.span };
                        let mut body = bodies::lower_body(&mut lw, &stmt, &accelerations)?;
                        body.frame = frame;
                        for (&e, span) in std::iter::once(&body.mass)
                            .map(|e| (e, mass.span))
                            .chain(body.centre.iter().map(|e| (e, position.span)))
                            .chain(body.inertia.iter().map(|e| (e, inertia.span)))
                        {
                            no_multiplier(lw.arena, e, span)?;
                        }
                        let rates = lw.rates.clone();
                        let t = body.kinetic_energy(lw.arena, &rates, frame.map(|f| &frame_list[f.0]))?;
                        no_multiplier(lw.arena, t, item.span)?;
                        kinetic.push(t);
                        first_energy_source.get_or_insert((format!("body `{}`", name.name), item.span));
                        let view = body.view(lw.arena, &rates, frame.map(|f| &frame_list[f.0]))?;
                        lw.scope.bind_body(name, view);
                        bodies.push(body);
                    }
                    ItemKind::Constraint { lhs, rhs, .. } => {
                        // Count first, so a constraint that fails to lower keeps the numbering.
                        let k = constraint_count;
                        constraint_count += 1;
                        let l = lw.lower_scalar(lhs)?;
                        let r = lw.lower_scalar(rhs)?;
                        no_acceleration(lw.arena, l, "a constraint", lhs.span)?;
                        no_acceleration(lw.arena, r, "a constraint", rhs.span)?;
                        let function = lw.arena.sub(l, r);
                        let (name, multiplier) = multipliers.get(k).cloned().ok_or(ModelError::NotSupported {
                            what: "a constraint that was not declared (a bug in mech)".into(),
                            span: item.span,
                        })?;
                        constraints.push(Constraint { name, multiplier, function, span: item.span });
                    }
                    ItemKind::Let { name, .. } => {
                        // Lower every `let` once so its errors are reported even if unused.
                        let e = Expr { kind: crate::syntax::ast::ExprKind::Name(name.name.clone()), span: name.span };
                        lw.lower(&e)?;
                    }
                    ItemKind::Param(_)
                    | ItemKind::Coord(_)
                    | ItemKind::Fn { .. }
                    | ItemKind::Use(_)
                    | ItemKind::Input(_)
                    | ItemKind::Frame { .. }
                    | ItemKind::Along { .. } => {}
                }
                Ok(())
            })();
            if let Err(e) = r {
                report(e);
            }
        }

        // The initial orientation and angular velocity of `rotation` bodies,
        // whatever order they are given in, and their constraints |q| = 1.
        let quaternions = std::mem::take(&mut self.quaternions);
        // Per quaternion: the orientation and ω given, with where.
        let mut given: Vec<[Option<(&Expr, Span)>; 2]> = vec![[None, None]; quaternions.len()];
        for (body, member, value) in &body_inits {
            let r: Result<(), ModelError> = (|| {
                let at = quaternion::rotation_index(&rotation_bodies(&quaternions, &bodies), body)?;
                let slot = quaternion::member_slot(body, member)?;
                if let Some((_, previous)) = given[at][slot] {
                    return Err(ModelError::Duplicate {
                        name: format!("{}.{}", body.name, member.name),
                        span: member.span,
                        previous,
                    });
                }
                given[at][slot] = Some((value, member.span));
                Ok(())
            })();
            if let Err(e) = r {
                report(e);
            }
        }
        let mut rotations = Vec::with_capacity(quaternions.len());
        for (decl, [orientation, omega]) in quaternions.iter().zip(&given) {
            let frame = bodies.iter().find(|b| b.name == decl.body).and_then(|b| b.frame);
            let spin = frame.and_then(|f| frame_list[f.0].angular_velocity(lw.arena));
            let (orientation, omega) = (orientation.map(|(e, _)| e.clone()), omega.map(|(e, _)| e.clone()));
            let values = quaternion::initial_values(
                &mut lw,
                orientation.as_ref(),
                omega.as_ref(),
                spin,
                &param_symbols,
                &dynamic,
            );
            match values {
                Ok((position, rate)) => {
                    for (k, &index) in decl.coords.iter().enumerate() {
                        init[index].position = Some(position[k]);
                        init[index].velocity = Some(rate[k]);
                    }
                }
                Err(e) => report(e),
            }
            rotations.push(quaternion::RotationInit {
                body: decl.body.clone(),
                coords: decl.coords,
                frame,
                orientation,
                omega,
            });
        }
        for decl in &quaternions {
            let components = decl.coords.map(|i| lw.arena.sym(self.coords[i].q));
            let n = quaternion::norm_squared(lw.arena, components);
            let one = lw.arena.one();
            let function = lw.arena.sub(n, one);
            constraints.push(Constraint {
                name: format!("|{}|", decl.name.name),
                multiplier: decl.multiplier,
                function,
                span: decl.span,
            });
        }

        // Gravity acts on every particle and every body's centre of mass: V -= m g·r,
        // r the inertial position (see `frames` for particles in moving frames).
        if let Some((g, span, fixed_in)) = &gravity {
            let bodies_at = bodies.iter().map(|b| (b.mass, &b.centre, b.frame, b.name.as_str(), b.span));
            let points_at =
                points.iter().zip(&point_spans).map(|(p, s)| (p.mass, &p.position, p.frame, p.name.as_str(), *s));
            let mut terms = Vec::new();
            for (mass, position, frame, name, particle_span) in points_at.chain(bodies_at) {
                let misplaced = |frame: Option<String>| ModelError::FrameGravity {
                    particle: name.to_string(),
                    frame,
                    span: *span,
                    particle_span,
                };
                let gr = match (fixed_in, frame) {
                    (None, None) => ty::dot(lw.arena, g, position),
                    (Some(fixed), Some(f)) if *fixed == f => ty::dot(lw.arena, g, position),
                    (Some(fixed), _) => {
                        report(misplaced(Some(frame_list[fixed.0].name.clone())));
                        continue;
                    }
                    (None, Some(f)) => {
                        match frame_list[f.0].field_potential(lw.arena, g, position, time, &param_symbols) {
                            Some(gr) => gr,
                            None => {
                                report(misplaced(None));
                                continue;
                            }
                        }
                    }
                };
                terms.push(lw.arena.mul(&[mass, gr]));
            }
            for term in terms {
                potential.push(lw.arena.neg(term));
            }
        }

        // A torque τ on a body does the work τ · ω dt: Q_a += τ · ∂ω/∂q_a'
        // with ω the body's angular velocity in space axes; a torque between
        // two bodies, τ on A and −τ on B, does τ · (ω_A − ω_B) dt.
        for (name, tau, from) in &torques {
            let find = |name: &Ident| {
                bodies.iter().find(|b| b.name == name.name).ok_or_else(|| ModelError::UnknownBody {
                    name: name.name.clone(),
                    span: name.span,
                    suggestion: error::suggest(&name.name, bodies.iter().map(|b| b.name.as_str())),
                })
            };
            let pair = find(name).and_then(|body| {
                let other = from.as_ref().map(find).transpose()?;
                if let (Some(other), Some(written)) = (other, from) {
                    if other.name == body.name {
                        return Err(ModelError::TorqueOnItself { name: body.name.clone(), span: written.span });
                    }
                    // Each body's ω is in its frame's axes: only the same frame's add up.
                    if other.frame != body.frame {
                        return Err(ModelError::NotSupported {
                            what: "a torque between bodies in different frames".into(),
                            span: written.span,
                        });
                    }
                }
                Ok((body, other))
            });
            let (body, other) = match pair {
                Ok(pair) => pair,
                Err(e) => {
                    report(e);
                    continue;
                }
            };
            let rates = lw.rates.clone();
            let mut omega = body.space_angular_velocity(lw.arena, &rates);
            if let Some(other) = other {
                let reaction = other.space_angular_velocity(lw.arena, &rates);
                omega = omega.iter().zip(&reaction).map(|(&a, &b)| lw.arena.sub(a, b)).collect();
            }
            for (a, coord) in self.coords.iter().enumerate() {
                let partials: Vec<ExprId> = omega.iter().map(|&w| lw.arena.diff(w, coord.velocity)).collect();
                forces[a].push(ty::dot(lw.arena, tau, &partials));
            }
        }

        let first_span = items.first().map(|i| i.span);
        // Parameters, `let`s and functions alone make a model of constants (a
        // scratchpad for `print`, `inertia` and `principal`); anything that
        // describes motion needs coordinates.
        let constants_only = n == 0
            && items.iter().all(|i| {
                matches!(i.kind, ItemKind::Param(_) | ItemKind::Let { .. } | ItemKind::Fn { .. } | ItemKind::Use(_))
            });
        if n == 0 && !constants_only {
            report(ModelError::NoCoordinates { span: first_span });
        }
        let (lagrangian_expr, lagrangian_span, kinetic_expr, potential_expr) = match lagrangian {
            Some((l, span)) => {
                if let Some((other, other_span)) = &first_energy_source {
                    report(ModelError::LagrangianAndEnergies { span, other: other.clone(), other_span: *other_span });
                }
                (l, span, None, None)
            }
            None if constants_only => {
                let span = first_span.unwrap_or(Span::new(SourceId(0), 0, 0));
                (lw.arena.zero(), span, None, None)
            }
            None => {
                if kinetic.is_empty() && potential.is_empty() {
                    // An energy statement that failed to lower has been reported already.
                    let attempted = items.iter().any(|i| {
                        matches!(i.kind, ItemKind::Energy { .. } | ItemKind::Particle { .. } | ItemKind::Body { .. })
                    });
                    if n > 0 && !attempted {
                        report(ModelError::NoLagrangian { span: first_span });
                    }
                    return None;
                }
                let t = lw.arena.add(&kinetic);
                let v = lw.arena.add(&potential);
                let span = first_energy_source.as_ref().map(|s| s.1).or(first_span)?;
                (lw.arena.sub(t, v), span, Some(t), Some(v))
            }
        };

        // Forces applied at points: Q_a += F · ∂r/∂q_a.
        let mut q_total: Vec<ExprId> = Vec::with_capacity(n);
        for (a, coord) in self.coords.iter().enumerate() {
            let mut terms = forces[a].clone();
            for (r, f, _) in &point_forces {
                let dr: Vec<ExprId> = r.iter().map(|&c| lw.arena.diff(c, coord.q)).collect();
                terms.push(ty::dot(lw.arena, f, &dr));
            }
            q_total.push(lw.arena.add(&terms));
        }
        let dissipation = lw.arena.add(&dissipation);
        if let Some(k) = kinetic_expr {
            lw.scope.set_known("T", Value::Scalar(k), lagrangian_span);
        }
        if let Some(v) = potential_expr {
            lw.scope.set_known("V", Value::Scalar(v), lagrangian_span);
        }
        lw.scope.set_known("L", Value::Scalar(lagrangian_expr), lagrangian_span);
        drop(lw);
        if errors.has_errors() {
            return None;
        }
        Some(Model {
            arena: self.arena,
            time,
            along: self.along.as_ref().map(|(_, span)| *span),
            coords: self.coords,
            params,
            lagrangian: lagrangian_expr,
            kinetic: kinetic_expr,
            potential: potential_expr,
            forces: q_total,
            dissipation,
            init,
            points,
            bodies,
            frames: frame_list,
            rotations,
            constraints,
            lagrangian_span,
            warnings: Diagnostics::new(),
            dimensions: None,
            scope: self.scope,
        })
    }
}

/// The `rotation` bodies' names (in the order of `quaternions`) and all bodies' names.
fn rotation_bodies<'a>(quaternions: &'a [QuaternionDecl], bodies: &'a [RigidBody]) -> quaternion::RotationNames<'a> {
    quaternion::RotationNames {
        rotations: quaternions.iter().map(|d| d.body.as_str()).collect(),
        bodies: bodies.iter().map(|b| b.name.as_str()).collect(),
    }
}

/// The name of a symbol from `forbidden` that `e` depends on, if any.
pub(super) fn non_constant(arena: &ExprArena, e: ExprId, forbidden: &[SymbolId]) -> Option<String> {
    forbidden.iter().find(|&&s| arena.depends_on(e, s)).map(|&s| arena.symbol_name(s).to_string())
}

impl From<ModelError> for Diagnostic {
    fn from(e: ModelError) -> Diagnostic {
        e.to_diagnostic()
    }
}
