"""``video2bt rerun RUN``: the same flow with the same inputs and run id; finished stages come back cached.

Stored reviews are replayed, so nobody is asked twice, with one exception: a run that failed *because of* the
feedback it got last (feedback that could not be applied, a corrected tree that fails its checks, the review's
last round) gets that feedback withdrawn (:func:`reopen_review`), and the review it answered is asked again
instead of the same failure being replayed. A review that timed out stored nothing: it is simply asked again.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from flows.pipelines import PipelineError
from flows.provenance import file_sha256
from schemas import Review
from schemas.review import WITHDRAWN_BY
from storage import Store
from storage.store import RunRecord

NOT_THE_ANSWERS_FAULT = ("ReviewTimeout", "KeyboardInterrupt", "ServerError", "StoreLockedError", "SystemExit")
"""Failures a reviewer's last answer did not cause: the answer stays (a timed-out review stored none)."""


def rerun(run_id: str) -> dict[str, Any]:
    """Run ``run_id`` again. Fails clearly when its input video changed or disappeared."""
    with Store() as store:
        record = store.run(run_id)
    flows = _flows()
    if record.flow not in flows:
        raise PipelineError(f"run {record.id} is a {record.flow!r} run; rerun knows {sorted(flows)}")
    inputs = dict(record.inputs)
    video = inputs.get("video")
    if video is not None:
        try:
            sha = file_sha256(video)
        except OSError:
            raise PipelineError(
                f"run {record.id}: its input {video} is gone; cannot rerun with the same inputs"
            ) from None
        if sha != inputs.get("video_sha256"):
            raise PipelineError(
                f"run {record.id}: {video} changed since the run (sha256 differs); plan it as a new run"
            )
    _check_pipeline(record.id, inputs.get("pipeline"))
    with Store() as store:
        reopened = reopen_review(store, record)
    if reopened is not None:
        print(
            f"video2bt: rerun: the {reopened.stage} review is asked again; its feedback {reopened.feedback!r} "
            "made the run fail, so it is withdrawn (kept in the review history)",
            file=sys.stderr,
            flush=True,
        )
    params = {k: v for k, v in inputs.items() if k != "video_sha256"}
    return flows[record.flow](**params, run_id=record.id)


def reopen_review(store: Store, record: RunRecord) -> Review | None:
    """Withdraw the feedback a failed run failed of (so the rerun asks that review again); the withdrawn review.

    Nothing is withdrawn when the run did not fail, when its last review approved, or when it failed for a
    reason the answer did not cause (:data:`NOT_THE_ANSWERS_FAULT`).
    """
    error = record.error or ""
    if record.status != "failed" or error.split(":", 1)[0].strip() in NOT_THE_ANSWERS_FAULT:
        return None
    reviews = store.reviews(record.id)
    if not reviews:
        return None
    _n, last = reviews[-1]
    if last.approved or not last.feedback or last.withdraws:
        return None
    slot = max(n for n, r in reviews if r.stage == last.stage) + 1
    marker = Review(
        stage=last.stage,
        approved=False,
        feedback=f"withdrawn: the run failed after the feedback before this ({error[:300]})",
        reviewer=WITHDRAWN_BY,
        time=datetime.now(UTC),
    )
    store.save_review(record.id, marker, slot)
    return last


def _check_pipeline(run_id: str, pipeline: Any) -> None:
    """Flows record a pipeline file by its absolute path; a run recorded before that kept a relative one,
    which only the folder it ran in can find."""
    if not isinstance(pipeline, str) or Path(pipeline).is_absolute():
        return
    if Path(pipeline).suffix in (".yaml", ".yml") and not Path(pipeline).is_file():
        raise PipelineError(
            f"run {run_id}: its pipeline was recorded as the relative path {pipeline!r}, which is not "
            f"here ({Path.cwd()}); rerun it from the folder it ran in"
        )


def _flows() -> dict[str, Callable[..., dict[str, Any]]]:
    from flows.pipelines import assemble_flow, demo_flow, plan_flow

    return {"plan": plan_flow, "assemble": assemble_flow, "demo": demo_flow}
