"""Benchmarks of the Python package (run by hand: `target/python-venv/bin/python python/benches/bench.py`).

1. derive + JIT of the 20-link pendulum from Python (Model(source) and the
   first run's compilation);
2. the per-call overhead of `simulate` from Python: the wall time of a very
   short run minus the integration time the engine measured itself;
3. mech against SymPy `LagrangesMethod` + `lambdify` + SciPy `solve_ivp`
   (DOP853) on the n-link pendulum, derive-and-run, same tolerances
   (`--sympy N`, needs sympy and scipy; slow for SymPy at n = 10).
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import mech

ROOT = Path(__file__).resolve().parents[2]


sys.path.insert(0, str(ROOT / "python" / "tests"))
from conftest import n_link  # noqa: E402  (the model the reference states were computed for)


def derive_and_jit(n, repeats=7):
    source = n_link(n)
    walls, compiles = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        model = mech.Model(source)
        run = model.simulate(1e-6)
        walls.append(time.perf_counter() - start)
        compiles.append(run.stats["compile_s"])
    return statistics.median(walls), statistics.median(compiles)


def call_overhead(calls=2000):
    model = mech.Model(n_link(2))
    model.simulate(1e-6)
    overheads = []
    for _ in range(calls):
        start = time.perf_counter()
        run = model.simulate(1e-6)
        wall = time.perf_counter() - start
        overheads.append(wall - run.stats["integrate_s"])
    return statistics.median(overheads)


def sympy_derive_and_run(n, t_end, tol):
    import numpy as np
    import sympy as sp
    from scipy.integrate import solve_ivp
    from sympy.physics.mechanics import LagrangesMethod, Particle, Point, ReferenceFrame, dynamicsymbols

    start = time.perf_counter()
    q = dynamicsymbols(f"q1:{n + 1}")
    u = dynamicsymbols(f"q1:{n + 1}", 1)
    g = sp.Symbol("g")
    frame = ReferenceFrame("N")
    origin = Point("O")
    origin.set_vel(frame, 0)
    particles, point = [], origin
    for i in range(n):
        nxt = point.locatenew(f"P{i}", sp.sin(q[i]) * frame.x - sp.cos(q[i]) * frame.y)
        nxt.set_vel(frame, nxt.pos_from(origin).dt(frame))
        particle = Particle(f"B{i}", nxt, 1)
        particle.potential_energy = g * nxt.pos_from(origin).dot(frame.y)
        particles.append(particle)
        point = nxt
    from sympy.physics.mechanics import Lagrangian

    lagrangian = Lagrangian(frame, *particles)
    method = LagrangesMethod(lagrangian, q)
    method.form_lagranges_equations()
    mass, forcing = method.mass_matrix_full, method.forcing_full
    states = list(q) + list(u)
    mass_f = sp.lambdify([states, g], mass, "numpy")
    forcing_f = sp.lambdify([states, g], forcing, "numpy")
    derived = time.perf_counter() - start

    def rhs(_t, y):
        return np.linalg.solve(mass_f(y, 9.81), forcing_f(y, 9.81)).ravel()

    y0 = [0.5] * n + [0.0] * n
    start = time.perf_counter()
    solve_ivp(rhs, (0, t_end), y0, method="DOP853", rtol=tol, atol=tol)
    return derived, time.perf_counter() - start


def mech_derive_and_run(n, t_end, tol, repeats=5):
    source = n_link(n)
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        mech.Model(source).simulate(t_end, method="dop853", rtol=tol, atol=tol)
        walls.append(time.perf_counter() - start)
    return statistics.median(walls)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sympy", type=int, default=0, metavar="N", help="also compare with SymPy + SciPy on the N-link pendulum")
    args = parser.parse_args()
    wall, compile_s = derive_and_jit(20)
    print(f"20-link pendulum, Model(source) + first run from Python: {wall * 1e3:.1f} ms (of which JIT {compile_s * 1e3:.1f} ms)")
    print(f"simulate() call overhead from Python (wall − integration): {call_overhead() * 1e6:.1f} µs")
    if args.sympy:
        n, t_end, tol = args.sympy, 10.0, 1e-8
        ours = mech_derive_and_run(n, t_end, tol)
        derived, ran = sympy_derive_and_run(n, t_end, tol)
        print(f"{n}-link pendulum, derive and run to t = {t_end} at rtol = atol = {tol}:")
        print(f"  mech {ours * 1e3:.1f} ms; SymPy LagrangesMethod + lambdify {derived:.2f} s + SciPy solve_ivp {ran:.2f} s")
        print(f"  ratio {(derived + ran) / ours:.0f}x")


if __name__ == "__main__":
    main()
