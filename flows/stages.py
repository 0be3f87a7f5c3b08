"""Running one stage inside a flow: call its cached task, store its artifacts, remember how it ran.

The flow process is the single DuckDB writer: tasks return schema values, :func:`run_stage` writes them
in one transaction per stage. Each stage's Prefect state name ("Completed" or "Cached") is stored too, so a
rerun can show which stages really ran.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

from prefect import Task

from schemas import PipelineSpec, Review, ReviewPolicy
from schemas.errors import Video2BTError
from storage import Store
from storage.store import ArtifactValue

R = TypeVar("R")


@dataclass
class RunContext:
    """What the stages of one flow run share: the store, the run id, and how each stage ran."""

    store: Store
    run_id: str
    flow_run_id: str = ""
    stage_states: dict[str, str] = field(default_factory=dict)
    stage_seconds: dict[str, float] = field(default_factory=dict)

    def record(self, stage: str, artifacts: Mapping[str, ArtifactValue]) -> None:
        """Store a stage's artifacts (all or nothing)."""
        self.store.save_stage(self.run_id, stage, artifacts)


def run_stage(
    ctx: RunContext,
    stage: str,
    task: Task[..., R],
    *args: Any,
    artifacts: Callable[[R], Mapping[str, ArtifactValue]] | None = None,
    **kwargs: Any,
) -> R:
    """Run ``task`` for ``stage``; store ``artifacts(result)`` and the stage's state; re-raise its error.

    One progress line per stage goes to stderr (long stages add their own, e.g. transcription).
    """
    start = time.perf_counter()
    print(f"video2bt: {stage} …", file=sys.stderr, flush=True)
    state = task(*args, return_state=True, **kwargs)
    result: R = state.result()  # raises the task's own exception when it failed
    ctx.stage_seconds[stage] = time.perf_counter() - start
    ctx.stage_states[stage] = state.name or "Completed"
    how = "cached" if ctx.stage_states[stage] == "Cached" else "done"
    print(f"video2bt: {stage} {how} in {ctx.stage_seconds[stage]:.1f} s", file=sys.stderr, flush=True)
    stored: dict[str, ArtifactValue] = dict(artifacts(result)) if artifacts else {}
    stored["stage_state"] = {"state": ctx.stage_states[stage], "flow_run_id": ctx.flow_run_id}
    ctx.record(stage, stored)
    return result


def review_point(
    ctx: RunContext,
    stage: str,
    markdown: str,
    pipeline: PipelineSpec,
    policy: ReviewPolicy | None,
    round_: int,
    poll_interval_s: int | None = None,
    *,
    after_feedback: bool = False,
    readable: Callable[[str], object] | None = None,
) -> Review:
    """One review point under ``policy`` (else the pipeline's for ``stage``), stored with its round.

    A review already stored for this run, stage and round is reused, so a rerun asks nobody twice. After
    feedback the refined result is recorded automatically: there is one correction round. ``readable``
    checks feedback before it is stored (it raises a :class:`Video2BTError` saying what is wrong): a person
    in the UI is asked again with that message; under other policies the error ends the run. Unreadable
    feedback is never stored, so a rerun does not trip over it again.
    """
    from flows.review import request_review

    for done_round, done in ctx.store.reviews(ctx.run_id):
        if done.stage == stage and done_round == round_:
            return done
    chosen = policy or pipeline.stage(stage).review
    if after_feedback and chosen == "ui":
        chosen = "auto"
    shown = markdown
    while True:
        review = request_review(
            stage, shown, chosen, timeout_s=pipeline.review_timeout_s, poll_interval_s=poll_interval_s
        )
        if readable is None or review.approved or not review.feedback:
            break
        try:
            readable(review.feedback)
            break
        except Video2BTError as exc:
            if chosen != "ui":
                raise
            shown = f"**Your feedback could not be used:** {exc}\n\nPlease answer again.\n\n{markdown}"
    ctx.store.save_review(ctx.run_id, review, round_)
    return review
