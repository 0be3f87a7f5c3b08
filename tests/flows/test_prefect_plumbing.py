"""Prefect conventions: stage tasks are cached across runs; a review pause is resolved by another client."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from typing import Any

import pytest
from prefect import flow
from prefect.client.orchestration import get_client
from prefect.client.schemas.filters import (
    FlowRunFilter,
    FlowRunFilterName,
    FlowRunFilterState,
    FlowRunFilterStateName,
)
from prefect.settings import PREFECT_API_URL
from prefect.states import State

from flows.review import ReviewTimeout, request_review
from schemas import Review, Subtask, TaskPlan
from tasks.conventions import stage_task

pytestmark = pytest.mark.usefixtures("prefect_server")

PAUSED = FlowRunFilter(state=FlowRunFilterState(name=FlowRunFilterStateName(any_=["Paused"])))
"""Asked of the server: the session's server holds many runs, and an unfiltered page may miss a paused one."""


@stage_task("double")
def double(x: int) -> int:
    return 2 * x


@stage_task("to_plan")
def to_plan(part: str, n: int) -> TaskPlan:
    return TaskPlan(subtasks=(Subtask(skill="insert", part=part, target=f"shaft{n}"),))


@flow(name="two-cached-stages")
def two_stages(x: int) -> list[State[Any]]:
    a = double(x, return_state=True)
    b = to_plan("gear1", a.result(), return_state=True)
    return [a, b]


def test_second_run_reports_both_stages_cached() -> None:
    x = int(time.time() * 1000) % 100_000  # fresh inputs, independent of earlier sessions
    first = two_stages(x)
    assert [s.name for s in first] == ["Completed", "Completed"]
    second = two_stages(x)
    assert [s.name for s in second] == ["Cached", "Cached"]
    assert second[1].result() == TaskPlan(subtasks=(Subtask(skill="insert", part="gear1", target=f"shaft{2 * x}"),))
    third = two_stages(x + 1)
    assert [s.name for s in third] == ["Completed", "Completed"]


@flow(name="review-pause")
def review_flow(timeout_s: float) -> Review:
    return request_review(
        "interpret", "## Subtasks\n1. insert gear1 shaft1", "ui", timeout_s=timeout_s, poll_interval_s=1
    )


def resume_when_paused(flow_name: str, run_input: dict[str, Any], count: int, deadline_s: float = 120) -> list[str]:
    """Act as a second client: resume the next ``count`` paused runs of ``flow_name`` with ``run_input``."""
    import asyncio
    import uuid

    from prefect.flow_runs import resume_flow_run

    async def paused() -> list[str]:
        async with get_client() as client:
            runs = await client.read_flow_runs(flow_run_filter=PAUSED, limit=50)
            flows = {str(f.id): f.name for f in await client.read_flows(limit=50)}
        return [str(r.id) for r in runs if r.state and r.state.is_paused() and flows.get(str(r.flow_id)) == flow_name]

    done: list[str] = []
    end = time.monotonic() + deadline_s
    while len(done) < count and time.monotonic() < end:
        for run_id in asyncio.run(paused()):
            if len(done) < count:
                resume_flow_run(uuid.UUID(run_id), run_input=run_input)
                done.append(run_id)
        time.sleep(0.5)
    return done


def _paused_run_id(name: str, deadline_s: float = 60) -> str:
    async def find() -> str | None:
        async with get_client() as client:
            # by name on the server: the session's server holds many runs, and an unfiltered page may miss this one
            named = FlowRunFilter(name=FlowRunFilterName(any_=[name]))
            for run in await client.read_flow_runs(flow_run_filter=named, limit=5):
                if run.state and run.state.is_paused():
                    return str(run.id)
        return None

    import asyncio

    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        found = asyncio.run(find())
        if found:
            return found
        time.sleep(0.5)
    raise AssertionError("the flow never paused")


def test_review_pause_resolved_by_a_second_client() -> None:
    result: dict[str, Any] = {}
    name = f"review-{os.getpid()}-{time.time_ns()}"
    review_flow_named = review_flow.with_options(flow_run_name=name)

    def run_named() -> None:
        result["review"] = review_flow_named(120)

    worker = threading.Thread(target=run_named)
    worker.start()
    run_id = _paused_run_id(name)
    client_code = (
        "import sys, uuid\n"
        "from prefect.flow_runs import resume_flow_run\n"
        "resume_flow_run(uuid.UUID(sys.argv[1]), run_input={'approved': False, "
        "'feedback': 'the second step is the small gear', 'reviewer': 'ana'})\n"
    )
    env = {**os.environ, "PREFECT_API_URL": str(PREFECT_API_URL.value())}
    proc = subprocess.run(
        [sys.executable, "-c", client_code, run_id], env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    worker.join(timeout=120)
    review = result["review"]
    assert isinstance(review, Review)
    assert (review.approved, review.feedback, review.reviewer) == (False, "the second step is the small gear", "ana")


def test_auto_policy_records_an_automatic_approval() -> None:
    review = request_review("synthesize", "tree", "auto")
    assert review.approved and review.reviewer == "auto"
    with pytest.raises(Exception, match="unknown review policy 'later'"):
        request_review("synthesize", "tree", "later")  # type: ignore[arg-type]


def test_review_timeout_fails_clearly() -> None:
    with pytest.raises(ReviewTimeout, match="no answer within 2 s"):
        review_flow(2)
