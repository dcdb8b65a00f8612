"""mech: classical mechanics from a Lagrangian.

Write a model in mech's language (coordinates, parameters, a Lagrangian or
particles and bodies), and get its equations of motion, equilibria, normal
modes and JIT-compiled simulations as NumPy arrays:

>>> import mech
>>> m = mech.Model('''
... param g = 9.81, l = 1
... coord theta: angle
... L = 1/2*l^2*theta'^2 + g*l*cos(theta)
... init theta = 0.1''')
>>> round(float(m.modes().omega[0]), 6)
3.132092
>>> run = m.simulate(10, rtol=1e-10, atol=1e-10)
>>> run["theta"].shape == run.t.shape
True

The language is that of `mech` scripts (see the project's README and SPEC);
this package binds the same engine, never its printed output.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Tuple, Union
import html
import os

import numpy as np

from . import _native
from ._native import MechError

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["Model", "Run", "MechError", "Equations", "Equation", "Equilibrium", "Equilibria", "Modes", "Linearization"]


@dataclass(frozen=True)
class Equation:
    """One Euler–Lagrange equation Σ_b M_ab q_b'' = F_a: in mech syntax
    (`lhs`, `rhs`), LaTeX, and as SymPy reads it (`sympy`: both sides, with
    `q'` written `q_dot` and `q''` written `q_ddot`)."""

    coordinate: str
    lhs: str
    rhs: str
    latex: str
    sympy: Tuple[str, str]
    solved: Optional[str]

    def to_sympy(self) -> Any:
        """The equation as a `sympy.Eq` (SymPy installed)."""
        import sympy

        lhs, rhs = self.sympy
        return sympy.Eq(sympy.sympify(lhs), sympy.sympify(rhs))

    def __str__(self) -> str:
        return f"{self.lhs} = {self.rhs}"


@dataclass(frozen=True)
class Equations:
    """The equations of motion M(q) q'' = F(q, q', t)."""

    coordinates: List[str]
    parameters: Dict[str, float]
    equations: List[Equation]
    mass_matrix: List[List[str]]
    forcing: List[str]
    cyclic: List[str]
    autonomous: bool

    def __str__(self) -> str:
        return "\n".join(f"{e.coordinate}: {e}" for e in self.equations)

    def _repr_latex_(self) -> str:
        rows = r" \\ ".join(e.latex for e in self.equations)
        return rf"$\begin{{aligned}} {rows} \end{{aligned}}$"


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium (or steady motion): q*, its stability, the eigenvalues
    of the linearized first-order system and the oscillation frequencies ω (rad/s)."""

    q: np.ndarray
    stability: str
    eigenvalues: np.ndarray
    frequencies: np.ndarray
    velocities: np.ndarray = field(default_factory=lambda: np.zeros(0))
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass(frozen=True)
class Equilibria:
    """Every equilibrium the global search found: isolated points (stable
    first), families (continua, by a representative) and configurations
    where the mass matrix is singular."""

    coordinates: List[str]
    points: List[Equilibrium]
    families: List[Equilibrium]
    singular: List[List[float]]
    cyclic: List[str] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, i: int) -> Equilibrium:
        return self.points[i]

    def __iter__(self):
        return iter(self.points)

    def stable(self) -> List[Equilibrium]:
        """The stable points."""
        return [p for p in self.points if p.stability == "stable"]


@dataclass(frozen=True)
class Modes:
    """Normal modes about one equilibrium: ω (rad/s), frequency (Hz), period
    (s), damping rate (1/s), and the shapes as columns (max-abs normalized,
    and M-normalized)."""

    number: int
    coordinates: List[str]
    equilibrium: np.ndarray
    omega: np.ndarray
    frequency: np.ndarray
    period: np.ndarray
    damping_rate: np.ndarray
    shapes: np.ndarray
    mass_normalized: np.ndarray
    exponents: np.ndarray


@dataclass(frozen=True)
class Linearization:
    """The linearization about a state: M, K = −∂F/∂q, the damping C and
    gyroscopic G parts of −∂F/∂q', the first-order A over (δq, δq'), its
    eigenvalues and stability; with inputs, B of d/dt δy = A δy + B δu."""

    coordinates: List[str]
    q: np.ndarray
    v: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    first_order: np.ndarray
    eigenvalues: np.ndarray
    stability: str
    natural: bool
    omega_squared: np.ndarray
    inputs: List[str]
    input_matrix: np.ndarray
    directions: Optional[np.ndarray]


class Run:
    """A simulation: sample times `t`, the states (one row per sample, q then
    q'), and each column by name (`run["theta"]`, `run["theta'"]`), all
    NumPy arrays sharing the memory the integrator wrote (no copies)."""

    def __init__(self, native: "_native.Run") -> None:
        self._native = native
        self.t: np.ndarray = native.t
        self.states: np.ndarray = native.states
        self.names: List[str] = list(native.names)
        self.stop: str = native.stop
        self.t_reached: float = native.t_reached
        self.stats: Dict[str, Any] = dict(native.stats)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        try:
            return self.states[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no column `{name}`; the run has t, {', '.join(self.names)}") from None

    def __len__(self) -> int:
        return len(self.t)

    @property
    def columns(self) -> List[str]:
        """`t` and the state's names."""
        return ["t", *self.names]

    def to_pandas(self) -> "pandas.DataFrame":
        """The run as a DataFrame indexed by nothing, one column per name."""
        import pandas

        return pandas.DataFrame({name: self[name] for name in self.columns})

    def to_polars(self) -> Any:
        """The run as a polars DataFrame."""
        import polars

        return polars.DataFrame({name: self[name] for name in self.columns})

    def __repr__(self) -> str:
        return f"<mech.Run {len(self)} samples of t, {', '.join(self.names)}; stop: {self.stop}>"

    def _repr_html_(self) -> str:
        rows = "".join(
            f"<tr><td>{html.escape(name)}</td><td>{self[name][0]:.6g}</td><td>{self[name][-1]:.6g}</td></tr>"
            for name in self.columns
        )
        return (
            f"<p>mech run: {len(self)} samples, {html.escape(self.stats['method'])}, "
            f"{self.stats['steps']} steps, stop: {html.escape(self.stop)}</p>"
            f"<table><tr><th></th><th>first</th><th>last</th></tr>{rows}</table>"
        )


class Model:
    """A mech model compiled from its source: equations, analyses and runs.

    `Model(source)` takes the text of a model; `Model.from_file(path)` reads
    a `.mech` file. A model that is not valid raises `MechError`, whose
    message is located (`file:line:column`, the source underlined) and which
    carries `code`, `file`, `line`, `column` and `hints`.
    """

    def __init__(self, source: str, name: str = "<model>") -> None:
        self._native = _native.Model(source, name)

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Model":
        model = cls.__new__(cls)
        model._native = _native.Model.from_file(os.fspath(path))
        return model

    @property
    def coordinates(self) -> List[str]:
        """The generalized coordinates, in order."""
        return list(self._native.coordinates)

    @property
    def parameters(self) -> Dict[str, float]:
        """The parameters and their values."""
        return dict(self._native.parameters)

    def eom(self) -> Equations:
        """The equations of motion M q'' = F."""
        d = self._native.eom()
        d["equations"] = [Equation(**{**e, "sympy": tuple(e["sympy"])}) for e in d["equations"]]
        return Equations(**d)

    def equilibria(self) -> Equilibria:
        """The equilibria (steady motions when the model has cyclic coordinates)."""
        d = self._native.equilibria()
        points = [Equilibrium(**p) for p in d["points"]]
        families = [Equilibrium(**{k: v for k, v in f.items() if k != "free_coordinates"}) for f in d["families"]]
        return Equilibria(
            coordinates=d["coordinates"], points=points, families=families, singular=d["singular"], cyclic=d["cyclic"]
        )

    def modes(self, number: Optional[int] = None) -> Modes:
        """The normal modes about equilibrium `number` (1-based, in the order
        of `equilibria()`; the first stable one by default)."""
        return Modes(**self._native.modes(number))

    def linearize(self, number: Optional[int] = None, *, at: Optional[Mapping[str, float]] = None) -> Linearization:
        """The linearization about equilibrium `number` (1-based, as in
        `modes`), or about the state `at` (values of coordinates and
        velocities, `"theta'"` for a velocity, the rest from `init`)."""
        values = None if at is None else {k: float(v) for k, v in at.items()}
        return Linearization(**self._native.linearize(number, values))

    def simulate(
        self,
        t_end: float,
        *,
        method: Optional[str] = None,
        rtol: float = 1e-9,
        atol: float = 1e-9,
        dt: Optional[float] = None,
        params: Optional[Mapping[str, float]] = None,
        init: Optional[Mapping[str, float]] = None,
    ) -> Run:
        """Integrates to `t_end` from the model's initial state.

        `params` and `init` give values for this run only; they never
        recompile the model. `method` is one of `dop853`, `rk45`, `rk4`,
        `verlet`, `gauss4`, `taylor` (mech picks one by default). `dt` samples the run
        on a grid. The GIL is released while integrating; Ctrl-C stops the
        run, raises KeyboardInterrupt and keeps what was computed as
        `last_run`.
        """
        native = self._native.simulate(
            float(t_end),
            method,
            float(rtol),
            float(atol),
            None if dt is None else float(dt),
            None if params is None else {k: float(v) for k, v in params.items()},
            None if init is None else {k: float(v) for k, v in init.items()},
        )
        return Run(native)

    def set(self, **values: float) -> None:
        """Gives parameters or initial values new values for every later
        command (`m.set(g=1.62, theta=0.3)`); nothing is recompiled."""
        for name, value in values.items():
            self._native.set(name, float(value))

    @property
    def last_run(self) -> Optional[Run]:
        """The last run, also one stopped by Ctrl-C."""
        native = self._native.last_run
        return None if native is None else Run(native)

    def __repr__(self) -> str:
        return f"<mech.Model of {', '.join(self.coordinates)}>"

    def _repr_html_(self) -> str:
        params = ", ".join(f"{html.escape(k)} = {v:g}" for k, v in self.parameters.items())
        equations = "".join(
            f"<li><code>{html.escape(str(e))}</code></li>" for e in self.eom().equations
        )
        return (
            f"<p>mech model of {html.escape(', '.join(self.coordinates))}"
            f"{'; ' + params if params else ''}</p><ul>{equations}</ul>"
        )


def load_ipython_extension(ipython: Any) -> None:
    """`%load_ext mech`: registers the `%%mech` cell magic (see `mech.magic`)."""
    from .magic import MechMagics

    ipython.register_magics(MechMagics)
