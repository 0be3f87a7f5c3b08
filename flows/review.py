"""Review points: a policy resolves them (``auto``) or a person does in the Prefect UI (``ui``).

With ``ui`` the flow publishes what is to be approved as a markdown artifact and pauses with a
form (:class:`ReviewInput`) — in a deployment run it suspends instead (:func:`suspends`); anyone can resume it
from the UI or with ``resume_flow_run(id, run_input={"approved": true, "feedback": ""})``. A pause that times out
fails the run with :class:`ReviewTimeout`. Before it pauses, the flow prints one line to stderr naming the run's page in
the Prefect UI and what to do there (:func:`pause_line`).
"""

from __future__ import annotations

import contextlib
import os
import sys
from datetime import UTC, datetime

from prefect.artifacts import create_markdown_artifact
from prefect.flow_runs import pause_flow_run, suspend_flow_run
from prefect.input import RunInput
from pydantic import Field

from flows.summaries import UI_PAGES, review_artifact_key
from planning.errors import PlanningError
from schemas import Review, ReviewPolicy
from schemas.errors import ExitCode, Video2BTError

REVIEW_POLICIES: tuple[ReviewPolicy, ...] = ("auto", "ui", "none")


class ReviewTimeout(Video2BTError):
    """Nobody answered a review in time."""

    exit_code = ExitCode.REVIEW_TIMEOUT


class ReviewNotApproved(PlanningError):
    """A review point still got feedback in its last round (``review_rounds`` in the pipeline spec): no
    approved plan, hence a planning error's exit code."""


class ReviewInput(RunInput):
    """The form shown in the Prefect UI at a review point."""

    approved: bool = Field(default=False, description="Tick to approve as it is.")
    feedback: str = Field(default="", description="Otherwise: what is wrong, in plain words (any language).")
    reviewer: str = Field(default="ui", description="Your name, for the review history.")


def flow_run_url(flow_run_id: str) -> str | None:
    """The flow run's page in the Prefect UI's default pages (``<ui url>/v2/runs/flow-run/<id>``); None when no
    UI serves this run (Prefect's private ephemeral server has none)."""
    from prefect.settings import PREFECT_UI_URL

    ui = PREFECT_UI_URL.value()
    return f"{str(ui).rstrip('/')}{UI_PAGES}/runs/flow-run/{flow_run_id}" if ui and flow_run_id else None


def suspends() -> bool:
    """Whether a review suspends this flow run rather than pausing it: in a deployment run that is no subflow
    (Prefect can suspend only those), so the run's process ends and frees its worker; a worker takes the run up
    again, from the top, once the review is answered. Anywhere else (a local ``video2bt plan``) it pauses."""
    from prefect.context import FlowRunContext

    ctx = FlowRunContext.get()
    run = ctx.flow_run if ctx is not None else None
    return run is not None and run.deployment_id is not None and run.parent_task_run_id is None


def pause_line(
    stage: str, flow_run_id: str, timeout_s: float, round_note: str = "", *, frees_worker: bool = False
) -> str:
    """The one line a flow prints when it pauses for ``stage``'s review: where to go and what to do there."""
    url = flow_run_url(flow_run_id)
    where = (
        f"open {url} and press Resume (new UI: in the run's ⋮ menu), then tick approved or write feedback"
        if url
        else f"flow run {flow_run_id or '?'} runs on Prefect's private server, which has no UI: start one with "
        "`video2bt server` and set PREFECT_API_URL as it says, then run again"
    )
    rounds = f" ({round_note})" if round_note else ""
    freed = "; the run frees its worker meanwhile, any worker goes on with it" if frees_worker else ""
    return f"video2bt: review: {stage}{rounds} waits for you: {where} (within {timeout_s:.0f} s{freed})"


def _log_to_run(line: str) -> None:
    """The line in the run's Logs tab too (a warning: the CLI keeps Prefect's level at WARNING)."""
    from prefect.exceptions import MissingContextError
    from prefect.logging import get_run_logger

    with contextlib.suppress(MissingContextError):  # outside a flow run there is no run log to write to
        get_run_logger().warning(line)


def request_review(
    stage: str,
    summary_markdown: str,
    policy: ReviewPolicy,
    *,
    timeout_s: float = 3600,
    poll_interval_s: int | None = None,
    round_note: str = "",
    slot: str = "0",
) -> Review:
    """Resolve one review point under ``policy`` and return the verdict.

    ``poll_interval_s`` defaults to ``$VIDEO2BT_REVIEW_POLL_S`` or 10 s (how often the paused flow looks for an answer).
    ``round_note`` (e.g. "round 2 of 3") goes into the pause line. ``slot`` names this review among the stage's
    (its round, and the attempt within it): the key of a suspended review, the same when the run comes back.
    """
    if poll_interval_s is None:
        poll_interval_s = int(os.environ.get("VIDEO2BT_REVIEW_POLL_S", "10"))
    if policy not in REVIEW_POLICIES:
        raise Video2BTError(f"unknown review policy {policy!r}; valid: {list(REVIEW_POLICIES)}")
    if policy in ("auto", "none"):
        return Review(stage=stage, approved=True, reviewer="auto", time=datetime.now(UTC))
    key = review_artifact_key(stage)
    create_markdown_artifact(markdown=summary_markdown, key=key, description=f"to review: {stage}")
    form = ReviewInput.with_initial_data(description=summary_markdown, approved=False)
    from prefect.runtime import flow_run

    line = pause_line(stage, str(flow_run.id or ""), timeout_s, round_note, frees_worker=suspends())
    print(line, file=sys.stderr, flush=True)
    _log_to_run(line)
    try:
        if suspends():  # the stable key finds the answer when the resumed run comes back here
            answer = suspend_flow_run(wait_for_input=form, timeout=int(timeout_s), key=f"{key}-{slot}")
        else:
            answer = pause_flow_run(
                wait_for_input=form,
                timeout=int(timeout_s),
                poll_interval=poll_interval_s,
                key=f"{key}-{datetime.now(UTC):%H%M%S%f}",
            )
    except Exception as exc:  # Prefect raises its own timeout type; keep the message ours
        if "timeout" in type(exc).__name__.lower() or "timed out" in str(exc).lower():
            raise ReviewTimeout(f"review of {stage!r} got no answer within {timeout_s:.0f} s") from None
        raise
    return Review(
        stage=stage,
        approved=bool(answer.approved),
        feedback=answer.feedback.strip(),
        reviewer=answer.reviewer or "ui",
        time=datetime.now(UTC),
    )
