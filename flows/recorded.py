"""A flow run as the store sees it: started, its stages recorded, finished or failed with the reason."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from flows.provenance import provenance
from flows.stages import RunContext
from storage import Store


@contextmanager
def recorded_run(
    flow: str, inputs: Mapping[str, Any], *, run_id: str | None = None, **extra_provenance: Any
) -> Iterator[RunContext]:
    """Open the store (this process becomes its writer), record the run, yield the stage context.

    A rerun passes the earlier ``run_id``: the same record is set running again and its finished
    stages come back from Prefect's cache, so nothing is stored twice.
    """
    from prefect.runtime import flow_run

    store = Store()
    try:
        flow_run_id = str(flow_run.id or "")
        run_id = store.start_run(
            flow, inputs, run_id=run_id, provenance=provenance(flow_run_id=flow_run_id, **extra_provenance)
        )
        ctx = RunContext(store=store, run_id=run_id, flow_run_id=flow_run_id)
        try:
            yield ctx
        except BaseException as exc:
            store.finish_run(run_id, "failed", f"{type(exc).__name__}: {exc}"[:2000])
            raise
        finally:
            if ctx.stage_states:
                store.save_metrics(run_id, {f"stage_seconds.{k}": (v, "s") for k, v in ctx.stage_seconds.items()})
        store.finish_run(run_id, "completed")
    finally:
        store.close()
