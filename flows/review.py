"""Review points: a policy resolves them (``auto``) or a person does in the Prefect UI (``ui``).

With ``ui`` the flow publishes what is to be approved as a markdown artifact and pauses with a
form (:class:`ReviewInput`); anyone can resume it from the UI or with
``resume_flow_run(id, run_input={"approved": true, "feedback": ""})``. A pause that times out fails the
run with :class:`ReviewTimeout`.
"""

from __future__ import annotations

import os
from datetime import UTC, datetime

from prefect.artifacts import create_markdown_artifact
from prefect.flow_runs import pause_flow_run
from prefect.input import RunInput
from pydantic import Field

from schemas import Review, ReviewPolicy
from schemas.errors import ExitCode, Video2BTError

REVIEW_POLICIES: tuple[ReviewPolicy, ...] = ("auto", "ui", "none")


class ReviewTimeout(Video2BTError):
    """Nobody answered a review in time."""

    exit_code = ExitCode.REVIEW_TIMEOUT


class ReviewInput(RunInput):
    """The form shown in the Prefect UI at a review point."""

    approved: bool = Field(default=False, description="Tick to approve as it is.")
    feedback: str = Field(default="", description="Otherwise: what is wrong, in plain words (any language).")
    reviewer: str = Field(default="ui", description="Your name, for the review history.")


def request_review(
    stage: str,
    summary_markdown: str,
    policy: ReviewPolicy,
    *,
    timeout_s: float = 3600,
    poll_interval_s: int | None = None,
) -> Review:
    """Resolve one review point under ``policy`` and return the verdict.

    ``poll_interval_s`` defaults to ``$VIDEO2BT_REVIEW_POLL_S`` or 10 s (how often the paused flow looks for an answer).
    """
    if poll_interval_s is None:
        poll_interval_s = int(os.environ.get("VIDEO2BT_REVIEW_POLL_S", "10"))
    if policy not in REVIEW_POLICIES:
        raise Video2BTError(f"unknown review policy {policy!r}; valid: {list(REVIEW_POLICIES)}")
    if policy in ("auto", "none"):
        return Review(stage=stage, approved=True, reviewer="auto", time=datetime.now(UTC))
    key = f"review-{stage}".replace("_", "-")
    create_markdown_artifact(markdown=summary_markdown, key=key, description=f"to review: {stage}")
    form = ReviewInput.with_initial_data(description=summary_markdown, approved=False)
    try:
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
