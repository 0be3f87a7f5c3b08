"""The store and the team's Prefect server agree on how each run ended.

Each knows something the other does not. The store knows a run's process is gone (its owner pid, its heartbeat:
:mod:`storage.liveness`), which Prefect 3.9 does not notice by itself: a flow run whose worker was killed stays
*Running* in its UI. Prefect knows a suspended review timed out (its pause-expiration service fails the flow run),
which the store cannot see: the run, whose process ended at the review, would stay *waiting* for ever.

:func:`reconcile` carries each across: a run the store finds crashed is set *Crashed* in Prefect, and a run
waiting at a review whose flow run ended is failed (or cancelled) in the store, saying why. Workers call it
every :data:`RECONCILE_EVERY_S` (``video2bt worker``) and the inbox before each pass.
"""

from __future__ import annotations

from dataclasses import dataclass
from uuid import UUID

from storage import Store
from storage.records import RunRecord

RECONCILE_EVERY_S = 15.0
"""How often a ``video2bt worker`` reconciles the store with the server."""

ACTIVE = ("RUNNING", "PENDING")
"""Prefect states of a flow run that some process still claims to be running."""

LOOKED_AT = 500
"""How many of the newest crashed and of the newest waiting runs are looked up (one request for each kind): a run
crashed longer ago was reconciled then."""


@dataclass(frozen=True)
class Reconciled:
    """What one :func:`reconcile` changed: store run ids on each side."""

    crashed_in_prefect: tuple[str, ...] = ()
    """Store runs found crashed whose flow runs were still running in Prefect, now *Crashed* there."""
    ended_in_store: tuple[str, ...] = ()
    """Store runs waiting at a review whose flow runs had ended in Prefect, now failed/cancelled in the store."""


def _flow_run_ids(runs: list[RunRecord]) -> dict[UUID, RunRecord]:
    out: dict[UUID, RunRecord] = {}
    for run in runs:
        try:
            out[UUID(str(run.provenance.get("flow_run_id")))] = run
        except ValueError:  # a run with no flow run (a record from before provenance had it)
            continue
    return out


def ended_reason(state_type: str, state_name: str, message: str | None) -> str:
    """The store's error for a run that waited at a review and whose flow run ended as ``state_name``."""
    said = f": {message}" if message else ""
    if state_type == "FAILED" and message and "paused and never resumed" in message:
        return f"the review was not answered before its timeout (Prefect: {state_name}{said})"
    return f"its flow run ended {state_name} while it waited at a review{said}"


def reconcile(store: Store) -> Reconciled:
    """Carry each side's news to the other (see the module's doc) for the runs of ``store`` on the Prefect server
    of this process's settings. Runs of other servers (a local run's private server) are not found there and are
    left as they are."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterId
    from prefect.states import Crashed

    store.mark_crashed()
    # the newest only: a store of a busy team holds many thousands of runs, read by every worker every 15 s
    crashed = _flow_run_ids(store.runs(status="crashed", limit=LOOKED_AT))
    waiting = _flow_run_ids(store.runs(status="waiting", limit=LOOKED_AT))
    to_crash: list[str] = []
    ended: list[str] = []
    with get_client(sync_client=True) as client:
        if crashed:
            found = client.read_flow_runs(flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=list(crashed))))
            for flow_run in found:
                if flow_run.state is None or flow_run.state.type.value not in ACTIVE:
                    continue
                run = crashed[flow_run.id]
                message = f"its process is gone (video2bt store: {run.error or 'crashed'})"
                client.set_flow_run_state(flow_run.id, Crashed(message=message[:2000]), force=True)
                to_crash.append(run.id)
        if waiting:
            found = client.read_flow_runs(flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=list(waiting))))
            for flow_run in found:
                state = flow_run.state
                if state is None or not state.is_final() or state.type.value == "COMPLETED":
                    continue  # still waiting, resumed, or done (its own process then records it)
                run = waiting[flow_run.id]
                status = "cancelled" if state.type.value == "CANCELLED" else "failed"
                store.end_waiting(
                    run.id,
                    status,
                    ended_reason(state.type.value, state.name or state.type.value.title(), state.message),
                )
                ended.append(run.id)
    return Reconciled(crashed_in_prefect=tuple(to_crash), ended_in_store=tuple(ended))
