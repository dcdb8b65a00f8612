"""A parameter sweep on a Dask LocalCluster of two worker processes, the
model compiled once per worker, gathered into one DataFrame (docs/python.md)."""

import pytest

import mech
from mech.parallel import final_state

distributed = pytest.importorskip("distributed")
pandas = pytest.importorskip("pandas")

PENDULUM = """param g = 9.81, l = 1
coord theta: angle
L = 1/2*l^2*theta'^2 + g*l*cos(theta)
init theta = 1
"""


def test_a_sweep_over_g_on_two_workers_matches_the_local_runs():
    gs = [1.0 + 0.5 * k for k in range(12)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            futures = client.map(final_state, [PENDULUM] * len(gs), [3.0] * len(gs), [{"g": g} for g in gs], rtol=1e-11, atol=1e-11, pure=False)
            frame = pandas.DataFrame(client.gather(futures))
    assert list(frame.g) == gs
    assert (frame.stop == "reached").all()
    # Each worker compiled the model once: at most two runs paid for compilation.
    assert (frame.compile_s > 0).sum() <= 2
    model = mech.Model(PENDULUM)
    for g, theta in zip(frame.g, frame.theta):
        local = model.simulate(3.0, params={"g": g}, rtol=1e-11, atol=1e-11)
        assert theta == pytest.approx(local["theta"][-1], abs=1e-12)
    # Energy conservation in every run: ½θ'² − g cos θ = −g cos 1.
    import math

    energy = 0.5 * frame["theta'"] ** 2 - frame.g * frame.theta.apply(math.cos)
    assert ((energy + frame.g * math.cos(1.0)).abs() < 1e-8).all()
