"""A flow run as the store sees it: started, its stages recorded, finished or failed with the reason."""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from prefect.exceptions import Pause

from flows.provenance import provenance
from flows.stages import RunContext
from storage import Store

FLOW_LOCK_TIMEOUT_S = 120.0
"""How long a stage's write waits for other processes' transactions (``$VIDEO2BT_FLOW_LOCK_TIMEOUT``): longer
than a command's, because giving up would lose the stage — or hours of waiting for a review."""


@contextmanager
def recorded_run(
    flow: str, inputs: Mapping[str, Any], *, run_id: str | None = None, **extra_provenance: Any
) -> Iterator[RunContext]:
    """Record the run (owned by this process, with a heartbeat), yield the stage context, record how it ended.

    The store is opened for each write only (a stage's transaction), so other plans and ``runs`` /
    ``show`` / ``report`` use it meanwhile. A rerun passes the earlier ``run_id``: the same record is
    set running again and its finished stages come back from Prefect's cache, so nothing is stored twice.
    """
    from prefect.runtime import flow_run

    from flows.server import guard_ephemeral_server

    guard_ephemeral_server()  # Prefect's private server of this process must not outlive it (kill -9)
    store = Store(lock_timeout_s=float(os.environ.get("VIDEO2BT_FLOW_LOCK_TIMEOUT", FLOW_LOCK_TIMEOUT_S)))
    try:
        flow_run_id = str(flow_run.id or "")
        run_id = run_id or _waiting(store, flow, flow_run_id)  # a run resumed after a review: the same record
        worker = os.environ.get("PREFECT__WORKER_NAME")  # set by a Prefect worker for the runs it starts
        extra = {"worker": worker} if worker else {}
        run_id = store.start_run(
            flow, inputs, run_id=run_id, provenance=provenance(flow_run_id=flow_run_id, **extra, **extra_provenance)
        )
        from flows.run_log import attach

        attach(run_id)  # Prefect's own lines of this run (a failing stage's traceback) go to its log file
        ctx = RunContext(store=store, run_id=run_id, flow_run_id=flow_run_id)
        try:
            yield ctx
        except Pause:  # a review suspended the run: its process ends, a worker takes it up once it is answered
            store.wait_for_review(run_id)
            raise
        except BaseException as exc:
            store.finish_run(run_id, "failed", f"{type(exc).__name__}: {exc}"[:2000])
            raise
        finally:
            metrics = {f"stage_seconds.{k}": (v, "s") for k, v in ctx.stage_seconds.items()}
            waits = store.lock_waits  # how long this run's opens waited for other processes
            metrics |= {
                "store.opens": (float(waits.opens), "count"),
                "store.open_seconds": (waits.open_s, "s"),
                "store.opens_that_waited": (float(waits.waited), "count"),
                "store.lock_wait_seconds": (waits.wait_s, "s"),
                "store.lock_wait_max_seconds": (waits.max_wait_s, "s"),
            }
            store.save_metrics(run_id, metrics)
        store.finish_run(run_id, "completed")
    finally:
        store.close()


def _waiting(store: Store, flow: str, flow_run_id: str) -> str | None:
    """The store's run of ``flow`` that this Prefect flow run left waiting at a review, if any."""
    if not flow_run_id:
        return None
    for run in store.runs(flow):
        if run.status == "waiting" and run.provenance.get("flow_run_id") == flow_run_id:
            return run.id
    return None
