"""Runs of one model spread over processes or a cluster (Dask, a
`concurrent.futures` pool, …): plain functions of picklable arguments that
compile the model once per worker process and reuse it for every task.

    from dask.distributed import Client
    from mech.parallel import final_state

    client = Client()                       # or Client("scheduler:8786")
    futures = client.map(final_state, [source] * len(gs), [10.0] * len(gs), [{"g": g} for g in gs])
    frame = pandas.DataFrame(client.gather(futures))
"""

from __future__ import annotations

import functools
from typing import Any, Dict, Mapping, Optional

from . import Model


@functools.lru_cache(maxsize=16)
def compiled(source: str) -> Model:
    """The model of `source`, compiled once per process."""
    return Model(source, "<task>")


def final_state(
    source: str, t_end: float, params: Optional[Mapping[str, float]] = None, **options: Any
) -> Dict[str, Any]:
    """One run of the model of `source` to `t_end` with `params` (and the
    keyword options of `Model.simulate`): a row with the parameters, the
    final state by name, why the run stopped and its compile time (0 when the
    worker had the model compiled already)."""
    params = dict(params or {})
    run = compiled(source).simulate(t_end, params=params, **options)
    row: Dict[str, Any] = dict(params)
    row.update(zip(run.names, (float(x) for x in run.states[-1])))
    row["t"] = float(run.t[-1])
    row["stop"] = run.stop
    row["compile_s"] = run.stats["compile_s"]
    return row
