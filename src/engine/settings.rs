//! The settings of the engine's requests, by name and value, with the
//! defaults the language documents: [`RunSettings`] for `simulate`,
//! [`SearchSettings`] for `equilibria` and `modes`, [`PotentialSettings`]
//! for `plot potential`.

use crate::numeric::ode::{Direction, Method};
use crate::syntax::ast::Expr;

/// Integration settings of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSettings {
    /// Final time (the run starts at t = 0).
    pub t_end: f64,
    /// Output sampling interval (also the step of fixed-step methods);
    /// `None`: every accepted step of an adaptive method.
    pub dt: Option<f64>,
    /// The integrator; `None`: DOP853, or for a canonical run with `dt` a
    /// symplectic one (Störmer–Verlet when H is separable, Gauss4 otherwise).
    pub method: Option<Method>,
    /// Relative tolerance (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-9).
    pub atol: f64,
    /// Integrate Hamilton's equations in phase space (q, p).
    pub canonical: bool,
    /// The inputs (declared with `input`) as expressions of t for this run,
    /// by name; inputs not given keep their constant value.
    pub inputs: Vec<(String, crate::syntax::ast::Expr)>,
    /// Events watched during the run (`until …`, `events …`).
    pub events: Vec<EventSetting>,
}

/// An event of a run: the times where `expr` crosses `level`.
#[derive(Clone, Debug, PartialEq)]
pub struct EventSetting {
    /// The expression (of t, q, q', q'', the multipliers and momenta).
    pub expr: Expr,
    /// The level it crosses.
    pub level: f64,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether the first crossing ends the run (`until`).
    pub terminal: bool,
    /// How reports name the event (`y = 0`).
    pub label: String,
}

impl RunSettings {
    /// A run to `t_end` with the defaults.
    pub fn new(t_end: f64) -> RunSettings {
        RunSettings {
            t_end,
            dt: None,
            method: None,
            rtol: 1e-9,
            atol: 1e-9,
            canonical: false,
            events: Vec::new(),
            inputs: Vec::new(),
        }
    }

    /// The first setting that is out of range, by its name (`t_end`,
    /// `rtol`, `atol`, `dt`) with its value: `t_end` must be finite and
    /// not negative, the others finite and positive.
    pub fn invalid_setting(&self) -> Option<(&'static str, f64)> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let checks = [
            ("t_end", self.t_end, self.t_end.is_finite() && self.t_end >= 0.0),
            ("rtol", self.rtol, positive(self.rtol)),
            ("atol", self.atol, positive(self.atol)),
            ("dt", self.dt.unwrap_or(1.0), self.dt.is_none_or(positive)),
        ];
        checks.into_iter().find(|&(_, _, ok)| !ok).map(|(name, value, _)| (name, value))
    }

    /// With a sampling interval.
    pub fn with_dt(mut self, dt: f64) -> RunSettings {
        self.dt = Some(dt);
        self
    }

    /// With an integrator.
    pub fn with_method(mut self, method: Method) -> RunSettings {
        self.method = Some(method);
        self
    }

    /// With tolerances.
    pub fn with_tolerances(mut self, rtol: f64, atol: f64) -> RunSettings {
        self.rtol = rtol;
        self.atol = atol;
        self
    }

    /// In phase space (q, p).
    pub fn in_phase_space(mut self) -> RunSettings {
        self.canonical = true;
        self
    }

    /// Watching an event.
    pub fn with_event(mut self, event: EventSetting) -> RunSettings {
        self.events.push(event);
        self
    }
}

/// The settings of an equilibrium search, by name (as given in an
/// `equilibria` command); the default searches the default region with the
/// momenta of the initial state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchSettings {
    /// Search ranges: coordinate name, lower end, upper end.
    pub ranges: Vec<(String, f64, f64)>,
    /// Held momenta: cyclic coordinate name (without `p_`), value.
    pub momenta: Vec<(String, f64)>,
}

/// What `plot potential` samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PotentialSettings {
    /// The coordinate along which the potential is sampled.
    pub coordinate: String,
    /// The range; `None`: one period and a quarter for an angle, around the
    /// last trajectory or the initial value otherwise.
    pub range: Option<(f64, f64)>,
    /// Held momenta: cyclic coordinate name (without `p_`), value; the
    /// others as in the initial state.
    pub momenta: Vec<(String, f64)>,
}
