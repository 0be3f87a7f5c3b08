"""Running one stage inside a flow: call its cached task, store its artifacts, remember how it ran.

The flow process writes DuckDB, tasks never do: tasks return schema values, :func:`run_stage` writes them
in one short transaction per stage (the store is open only for it, so other flows and readers take turns).
Each stage's Prefect state name ("Completed" or "Cached") is stored too, so a rerun can show which stages
really ran.
"""

from __future__ import annotations

import itertools
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

from prefect import Task

from schemas import PipelineSpec, Review, ReviewPolicy
from schemas.errors import Video2BTError
from schemas.review import answered
from storage import Store
from storage.store import ArtifactValue

R = TypeVar("R")
T = TypeVar("T")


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
    readable: Callable[[str], object] | None = None,
    round_note: str = "",
) -> Review:
    """One review point under ``policy`` (else the pipeline's for ``stage``), stored with its round.

    A review already stored for this run, stage and round is reused, so a rerun asks nobody twice; a review a
    rerun withdrew (:func:`schemas.review.answered`) is asked again; a correction is reviewed again through
    :func:`review_rounds`. ``readable`` checks feedback before it is stored (it raises a
    :class:`Video2BTError` saying what is wrong): a person in the UI is asked again with that message; under
    other policies the error ends the run. Unreadable feedback is never stored, so a rerun does not trip over it.
    """
    from flows.review import request_review

    stored = ctx.store.reviews(ctx.run_id)
    counted = answered(stored, stage)
    if round_ < len(counted):
        return counted[round_][1]
    # a withdrawn review keeps its record: the new answer takes the stage's next free round number
    slot = max([round_, *(n + 1 for n, r in stored if r.stage == stage)])
    chosen = policy or pipeline.stage(stage).review
    shown = markdown
    for attempt in itertools.count():
        review = request_review(
            stage, shown, chosen, timeout_s=pipeline.review_timeout_s, poll_interval_s=poll_interval_s,
            round_note=round_note, slot=f"{slot}" if attempt == 0 else f"{slot}.{attempt}",
        )  # fmt: skip
        if readable is None or review.approved or not review.feedback:
            break
        try:
            readable(review.feedback)
            break
        except Video2BTError as exc:
            if chosen != "ui":
                raise
            shown = f"**Your feedback could not be used:** {exc}\n\nPlease answer again.\n\n{markdown}"
    ctx.store.save_review(ctx.run_id, review, slot)
    return review


def review_rounds(
    ctx: RunContext,
    stage: str,
    first: T,
    show: Callable[[T, str], str],
    refine: Callable[[T, str, int], T],
    pipeline: PipelineSpec,
    policy: ReviewPolicy | None,
    poll_interval_s: int | None = None,
    *,
    ignored: Callable[[T, str], Sequence[str]] | None = None,
    readable: Callable[[str], object] | None = None,
    what: str = "plan",
) -> T:
    """Review ``first`` until it is approved: each feedback is applied by ``refine(current, feedback, round)``
    and the result is reviewed again, at most ``pipeline.review_rounds`` reviews in all.

    ``show(value, note)`` is the review's markdown with ``note`` (what happened to the last feedback) on top.
    Feedback that cannot be applied (``refine`` raises a :class:`planning.errors.PlanningError`) never ends a
    run a person reviews: the same value comes back with what was not understood. Feedback on the last round
    ends the run (:class:`flows.review.ReviewNotApproved`). ``ignored(shown, feedback)``: the parts of feedback
    that was applied which were not understood (named on the corrected plan's page). ``readable`` checks
    feedback before it is stored (:func:`review_point`); ``what`` names the value on the review's page.
    """
    from flows.review import ReviewNotApproved
    from planning.errors import PlanningError

    chosen = policy or pipeline.stage(stage).review
    rounds = pipeline.review_rounds
    current, note = first, ""
    for round_ in range(rounds):
        last = round_ == rounds - 1
        warn = (
            f"\n\n*This is the last round ({rounds}, `review_rounds` in the pipeline spec): approve it, or "
            "feedback ends the run.*"
            if last and rounds > 1
            else ""
        )
        review = review_point(
            ctx, stage, show(current, note + warn), pipeline, policy, round_, poll_interval_s,
            round_note=f"round {round_ + 1} of {rounds}", readable=readable,
        )  # fmt: skip
        if review.approved or not review.feedback:
            return current
        if last:
            raise ReviewNotApproved(
                f"review of {stage!r} still had feedback after {rounds} round(s) (review_rounds in the pipeline "
                f"spec): {review.feedback!r} was not applied; approve a round, or allow more rounds"
            )
        shown = current
        try:
            current = refine(current, review.feedback, round_ + 1)
        except PlanningError as exc:
            if chosen != "ui":
                raise  # no person to ask again: a policy's feedback that cannot be applied is the run's error
            print(f"video2bt: review: {stage}: feedback not applied, asking again: {exc}", file=sys.stderr)
            note = (
                f"**Your feedback could not be applied** (round {round_ + 1}): {exc}\n\n"
                f"The {what} below is unchanged: approve it, or say again what is wrong (English, German or Chinese)."
            )
            continue
        note = (
            f"**Corrected after your feedback** (round {round_ + 1}): \u201c{review.feedback}\u201d. "
            f"Approve the corrected {what} below, or say what is still wrong."
        )
        skipped = list(ignored(shown, review.feedback)) if ignored is not None else []
        if skipped:
            note += " Not understood, so not applied: " + "; ".join(f"\u201c{t}\u201d" for t in skipped) + "."
    raise AssertionError("unreachable: the last round returns or raises")  # pragma: no cover
