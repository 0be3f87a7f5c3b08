"""Flow ``inbox`` (a scheduled deployment): one ``plan`` deployment run per new video of an inbox folder.

Which videos are new is :func:`flows.inbox.inbox_files` (no plan run of its sha256 in the store, a failed one
not again until the file changes). Each gets its run through ``run_deployment`` with an idempotency key made
of its sha256, so two passes of the inbox at once — on two workers, or a pass while the runs of the last one
still wait in the pool's queue and have no store record yet — create one flow run per video: Prefect's server
answers a second create with the same key by the run it made for the first. A video whose plan was interrupted
or crashed gets a key naming that stopped run (``<sha>#<run id>@<its start>``), so it is planned again, once, in
the store record of the stopped run (as ``video2bt rerun`` does: its finished stages come back cached, nothing is
stored twice).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow

from flows.inbox import interrupted
from storage import Store
from storage.records import RunRecord

PLAN_DEPLOYMENT = "plan/plan"
"""The ``plan`` flow's deployment (``flow name/deployment name``) that :func:`flows.deploy.deploy` registers."""


def idempotency_key(sha256: str, stopped: RunRecord | None) -> str:
    """The key of a video's plan run: its content, and the stopped run it takes up (its id and start time, which
    a rerun of that record changes, so a record stopped twice is taken up twice)."""
    return sha256 if stopped is None else f"{sha256}#{stopped.id}@{stopped.started.isoformat()}"


def stopped_runs(sha256s: set[str]) -> dict[str, RunRecord]:
    """For each sha256 whose newest plan run was interrupted or crashed: that run."""
    with Store() as store:
        runs = store.runs("plan")  # newest first
    out: dict[str, RunRecord] = {}
    for run in runs:
        sha = str(run.inputs.get("video_sha256"))
        if sha in sha256s and sha not in out:
            out[sha] = run
    return {
        sha: r for sha, r in out.items() if r.status == "crashed" or (r.status == "failed" and interrupted(r.error))
    }


@flow(name="inbox", log_prints=False)
def fan_out_inbox(inbox: str, pipeline: str = "default", review: str = "auto") -> dict[str, Any]:
    """Start one ``plan`` deployment run per new video of ``inbox`` (not a subflow: each is a run of its own,
    on any worker of the pool); returns which flow run each video has."""
    from prefect import get_run_logger
    from prefect.client.schemas.objects import FlowRun
    from prefect.deployments import run_deployment

    from flows.inbox import inbox_files
    from flows.reconcile import reconcile

    with Store() as store:  # a run whose worker died is crashed on both sides before it is taken up again
        reconcile(store)
    todo, skipped = inbox_files(Path(inbox))
    for s in skipped:
        get_run_logger().info("not planned again: %s", s)
    stopped = stopped_runs({sha for _, sha in todo})
    started: dict[str, str] = {}
    for path, sha in todo:
        again = stopped.get(sha)
        parameters = {"video": str(path), "pipeline": pipeline, "review": review}
        run = run_deployment(
            PLAN_DEPLOYMENT,
            parameters=parameters | ({"run_id": again.id} if again else {}),  # a stopped run goes on in its record
            idempotency_key=idempotency_key(sha, again),
            timeout=0,  # start it, do not wait for it
            as_subflow=False,  # a subflow could not suspend at a review, and would hold this run's slot
        )
        assert isinstance(run, FlowRun)  # called from sync code, run_deployment returns the run itself
        started[str(path)] = str(run.id)
    return {"started": started, "skipped": [str(s) for s in skipped]}
