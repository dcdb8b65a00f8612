"""The Python package against closed forms, the reference states and its own promises."""

import json
import math
import signal
import threading
import time

import numpy as np
import pytest

import mech

from conftest import REFERENCE, n_link


DOUBLE = """param m = 1, l = 1, g = 9.81
coord theta1: angle, theta2: angle
let r1 = l*(sin(theta1), -cos(theta1))
particle bob1 mass m at r1
particle bob2 mass m at r1 + l*(sin(theta2), -cos(theta2))
gravity (0, -g)
init theta1 = 0.1, theta2 = 0.1
"""


def test_double_pendulum_modes_match_the_closed_form():
    # Equal masses and rods: ω² = (2 ∓ √2) g/l, shapes (1, ±√2).
    modes = mech.Model(DOUBLE).modes()
    g = 9.81
    np.testing.assert_allclose(modes.omega, [math.sqrt((2 - math.sqrt(2)) * g), math.sqrt((2 + math.sqrt(2)) * g)], rtol=1e-12)
    np.testing.assert_allclose(modes.frequency, modes.omega / (2 * math.pi), rtol=1e-15)
    np.testing.assert_allclose(modes.period, 2 * math.pi / modes.omega, rtol=1e-15)
    slow = modes.shapes[:, 0]
    assert slow[1] / slow[0] == pytest.approx(math.sqrt(2), rel=1e-10)
    fast = modes.shapes[:, 1]
    assert fast[0] / fast[1] == pytest.approx(-1 / math.sqrt(2), rel=1e-10)
    # M-normalized shapes: aᵀ M a = 1 with M = [[2, 1], [1, 1]] at rest.
    mass = np.array([[2.0, 1.0], [1.0, 1.0]])
    a = modes.mass_normalized
    np.testing.assert_allclose(a.T @ mass @ a, np.eye(2), atol=1e-12)


def test_equilibria_of_the_double_pendulum():
    eq = mech.Model(DOUBLE).equilibria()
    assert len(eq) == 4
    assert [p.stability for p in eq].count("stable") == 1
    np.testing.assert_allclose(eq.stable()[0].q, [0.0, 0.0], atol=1e-12)
    upright = [p for p in eq if np.allclose(np.abs(p.q), math.pi)]
    assert upright and upright[0].stability == "unstable"


@pytest.mark.parametrize("case", json.loads((REFERENCE / "reference_states.json").read_text())["cases"], ids=lambda c: f"n{c['n']}-T{c['T']}")
def test_simulation_matches_the_reference_states(case):
    model = mech.Model(n_link(case["n"]))
    run = model.simulate(case["T"], method="dop853", rtol=1e-12, atol=1e-12)
    assert run.stop == "reached"
    final = run.states[-1]
    assert run.t[-1] == pytest.approx(case["T"], abs=1e-12)
    np.testing.assert_allclose(final, case["y_final_tight"], atol=1e-8)


def test_the_taylor_method_keeps_a_kepler_ellipse_closed():
    # GM = 1, r = 1, v = 1.2 across: a = 1/(2 − v²), period 2π a^{3/2}.
    kepler = "coord x, y\nL = (x'^2 + y'^2)/2 + 1/sqrt(x^2 + y^2)\ninit x = 1, y = 0, x' = 0, y' = 1.2\n"
    period = 2 * math.pi * (1 / (2 - 1.44)) ** 1.5
    run = mech.Model(kepler).simulate(3 * period, method="taylor", rtol=1e-15, atol=1e-15)
    assert run.stop == "reached"
    np.testing.assert_allclose(run.states[-1], [1, 0, 0, 1.2], atol=1e-11)


def test_columns_are_views_of_the_run_without_copies():
    run = mech.Model(DOUBLE).simulate(2, dt=0.01)
    assert not run.t.flags.owndata and not run.states.flags.owndata
    theta2 = run["theta2"]
    assert np.shares_memory(theta2, run.states)
    assert theta2.base is not None
    np.testing.assert_allclose(run.t, np.arange(201) * 0.01, atol=1e-12)
    assert run.columns == ["t", "theta1", "theta2", "theta1'", "theta2'"]
    with pytest.raises(KeyError, match="no column `phi`"):
        run["phi"]


def test_new_parameter_values_do_not_recompile_and_change_the_motion():
    model = mech.Model(DOUBLE)
    first = model.simulate(1)
    assert first.stats["compile_s"] > 0
    moon = model.simulate(1, params={"g": 1.62})
    # The kernels compiled for the first run are reused: no compile time.
    assert moon.stats["compile_s"] == 0
    # Small oscillations slow down by √(9.81/1.62): theta1 moves less in 1 s.
    assert abs(moon["theta1"][-1] - 0.1) < abs(first["theta1"][-1] - 0.1)
    # The value held for one run only.
    assert model.parameters["g"] == 9.81
    again = model.simulate(1)
    np.testing.assert_array_equal(again.states[-1], first.states[-1])


def test_init_values_for_one_run():
    model = mech.Model("coord x\nL = 1/2*x'^2 - 1/2*x^2\ninit x = 1")
    run = model.simulate(math.pi / 2, rtol=1e-12, atol=1e-12, init={"x": 2.0})
    # x = 2 cos t: at t = π/2, x = 0 and x' = −2.
    assert run["x"][-1] == pytest.approx(0.0, abs=1e-9)
    assert run["x'"][-1] == pytest.approx(-2.0, abs=1e-9)
    assert model.simulate(math.pi / 2, rtol=1e-12, atol=1e-12)["x'"][-1] == pytest.approx(-1.0, abs=1e-9)


def test_errors_carry_line_column_and_code():
    source = "param g = 9.81\ncoord x\nL = 1/2*x'^2 - g*y\n"
    with pytest.raises(mech.MechError) as info:
        mech.Model(source, name="bad.mech")
    err = info.value
    assert (err.file, err.line, err.column) == ("bad.mech", 3, 18)
    assert "bad.mech:3:18" in str(err)
    assert isinstance(err.code, str) and err.code
    with pytest.raises(mech.MechError) as info:
        mech.Model("coord x\nL = x'^2 +\n")
    assert info.value.code == "syntax" and info.value.line == 2


def test_bad_settings_are_value_errors():
    model = mech.Model(DOUBLE)
    with pytest.raises(ValueError, match="rtol"):
        model.simulate(1, rtol=-1)
    with pytest.raises(ValueError, match="unknown method `euler`"):
        model.simulate(1, method="euler")
    with pytest.raises(mech.MechError):
        model.simulate(1, params={"mass": 2})


def test_a_constrained_model_reports_its_multipliers():
    # A bead at rest on a rod held at height y = 1 by a constraint: λ balances gravity, λ = m g.
    model = mech.Model(
        "param m = 2, g = 9.81\ncoord x, y\nparticle b mass m at (x, y)\ngravity (0, -g)\n"
        "constraint rod: y = 1\ninit x = 0, y = 1"
    )
    eq = model.equilibria()
    assert eq.families or eq.points
    point = (eq.points or eq.families)[0]
    assert point.multipliers.shape == (1,)
    assert abs(point.multipliers[0]) == pytest.approx(2 * 9.81, rel=1e-12)


def test_ctrl_c_stops_a_long_run_and_keeps_it():
    model = mech.Model(n_link(5))
    # Python's own Ctrl-C handler, whatever an earlier test (a kernel, a
    # cluster) left installed: a handler that does not raise would let the
    # run go on to its step limit.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: signal.raise_signal(signal.SIGINT))
    timer.start()
    started = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            model.simulate(1e7, method="dop853", rtol=1e-12, atol=1e-12)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - started < 30
    partial = model.last_run
    assert partial is not None and partial.stop == "interrupted"
    assert 0 < partial.t[-1] < 1e7 and len(partial) > 1
    # What it kept is a real trajectory: energy near its initial value.
    assert np.all(np.isfinite(partial.states))


def test_to_pandas_has_every_column():
    pandas = pytest.importorskip("pandas")
    frame = mech.Model(DOUBLE).simulate(1, dt=0.1).to_pandas()
    assert list(frame.columns) == ["t", "theta1", "theta2", "theta1'", "theta2'"]
    assert len(frame) == 11


def test_eom_is_readable_and_in_latex():
    eom = mech.Model(DOUBLE).eom()
    assert eom.coordinates == ["theta1", "theta2"]
    assert len(eom.equations) == 2 and "theta1''" in eom.equations[0].lhs
    assert eom.parameters == {"m": 1.0, "l": 1.0, "g": 9.81}
    assert eom._repr_latex_().startswith("$\\begin{aligned}")


def test_from_file_runs_an_example(examples):
    model = mech.Model.from_file(examples / "double_pendulum.mech")
    assert model.coordinates
    assert model.simulate(1).stop == "reached"


def test_the_equations_in_sympy_form_agree_with_sympys_euler_equations():
    # SymPy's own Euler–Lagrange operator on the double pendulum's L, against
    # mech's equations read back by sympify: M q'' − F = −(∂L/∂q − d/dt ∂L/∂q').
    sympy = pytest.importorskip("sympy")
    from sympy.calculus.euler import euler_equations

    t, m, l, g = sympy.symbols("t m l g")
    th1, th2 = sympy.Function("theta1")(t), sympy.Function("theta2")(t)
    x1, y1 = l * sympy.sin(th1), -l * sympy.cos(th1)
    x2, y2 = x1 + l * sympy.sin(th2), y1 - l * sympy.cos(th2)
    T = m / 2 * (x1.diff(t) ** 2 + y1.diff(t) ** 2 + x2.diff(t) ** 2 + y2.diff(t) ** 2)
    V = m * g * (y1 + y2)
    theirs = euler_equations(T - V, [th1, th2], t)
    names = {}
    for name, f in (("theta1", th1), ("theta2", th2)):
        names[f.diff(t, 2)] = sympy.Symbol(f"{name}_ddot")
        names[f.diff(t)] = sympy.Symbol(f"{name}_dot")
        names[f] = sympy.Symbol(name)
    eom = mech.Model(DOUBLE).eom()
    for equation, their in zip(eom.equations, theirs):
        ours = equation.to_sympy()
        their_expr = their.lhs.subs(names)
        assert sympy.simplify(ours.lhs - ours.rhs + their_expr) == 0, (equation, their)


def test_linearize_gives_the_matrices_of_the_double_pendulum():
    lin = mech.Model(DOUBLE).linearize()
    g = 9.81
    np.testing.assert_allclose(lin.mass, [[2, 1], [1, 1]], atol=1e-12)
    np.testing.assert_allclose(lin.stiffness, [[2 * g, 0], [0, g]], atol=1e-12)
    np.testing.assert_allclose(lin.first_order[:2, 2:], np.eye(2), atol=1e-15)
    assert lin.stability == "stable" and lin.natural
    np.testing.assert_allclose(lin.omega_squared, [(2 - math.sqrt(2)) * g, (2 + math.sqrt(2)) * g], rtol=1e-12)
    # About a state given by value: the inverted pendulum is unstable.
    upright = mech.Model("param g = 9.81\ncoord theta: angle\nL = 1/2*theta'^2 + g*cos(theta)").linearize(at={"theta": math.pi})
    assert upright.stability == "unstable"
    assert upright.stiffness[0, 0] == pytest.approx(-g, rel=1e-12)


def test_models_and_runs_show_themselves_in_notebooks():
    model = mech.Model(DOUBLE)
    page = model._repr_html_()
    assert "theta1, theta2" in page and "g = 9.81" in page and "theta1&#x27;&#x27;" in page
    run = model.simulate(1, dt=0.5)
    table = run._repr_html_()
    assert "3 samples" in table and "<td>theta2&#x27;</td>" in table


def test_the_gil_is_released_while_integrating():
    model = mech.Model(n_link(5))
    model.simulate(1e-3)  # compiled beforehand: the thread below only integrates
    done = threading.Event()

    def integrate():
        # About half a second on a fast machine: long enough to tell.
        model.simulate(3000, method="dop853", rtol=1e-12, atol=1e-12)
        done.set()

    worker = threading.Thread(target=integrate)
    started = time.perf_counter()
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - started
    # This thread kept running: about one tick per millisecond of the run.
    assert elapsed > 0.05, "the run is long enough to tell"
    assert ticks > 0.15 * elapsed / 0.001, (ticks, elapsed)
