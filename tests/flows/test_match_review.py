"""The match review works as the planning reviews do: a real Prefect server, the flow paused at the match review,
resumed by a second client: unreadable feedback is asked again (and never stored), feedback that merges two masks and
names them (German and English) is applied, and the corrected match is shown again for a second look."""

from __future__ import annotations

import asyncio
import threading
import time
import uuid
from pathlib import Path
from typing import Any

import pytest
from prefect import flow
from prefect.client.orchestration import get_client
from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterState, FlowRunFilterStateName
from prefect.flow_runs import resume_flow_run

from flows.assemble import match_stages
from flows.recorded import recorded_run
from schemas import MatchOutcome
from specs import load_pipeline
from storage import Store
from tests.flows.plan_processes import descriptor_pipeline

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


@flow(name="match-review")
def match_review(pipeline: str) -> tuple[str, MatchOutcome]:
    with recorded_run("match-review", {"pipeline": pipeline, "t": time.time_ns()}) as ctx:
        return ctx.run_id, match_stages(ctx, load_pipeline(pipeline), "ui", 1, seed=0)


def _pipeline(tmp_path: Path) -> str:
    return descriptor_pipeline(tmp_path)


def _resume_next(run_input: dict[str, Any], deadline_s: float = 180) -> None:
    async def paused() -> list[str]:
        async with get_client() as client:
            # the server filters: an unfiltered page of the session's many runs may miss the paused one
            paused = FlowRunFilter(state=FlowRunFilterState(name=FlowRunFilterStateName(any_=["Paused"])))
            runs = await client.read_flow_runs(flow_run_filter=paused, limit=50)
        return [str(r.id) for r in runs if r.state and r.state.is_paused()]

    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        for run_id in asyncio.run(paused()):
            resume_flow_run(uuid.UUID(run_id), run_input=run_input)
            return
        time.sleep(0.5)
    raise AssertionError("the match review never paused")


def test_feedback_merges_masks_and_names_them_in_one_round(tmp_path: Path) -> None:
    result: dict[str, Any] = {}
    worker = threading.Thread(target=lambda: result.update(out=match_review(_pipeline(tmp_path))))
    worker.start()
    _resume_next({"approved": False, "feedback": "1+2 = the banana"})  # unreadable: asked again, not stored
    time.sleep(3)  # let the run leave that pause before looking for the next one
    _resume_next({"approved": False, "feedback": "1+2 = das große Zahnrad, 3 is the small gear"})
    time.sleep(3)
    _resume_next({"approved": True})  # the corrected match pauses for its own review: approved on a second look
    worker.join(timeout=300)
    run_id, outcome = result["out"]
    numbers = [p.mask for p in outcome.result.pairs]
    assert 2 not in numbers  # mask 2 was merged into mask 1
    assert outcome.result.as_dict()[1] == "gear1" and outcome.result.as_dict()[3] == "gear3"
    assert "| 1 | `gear1` | 1.000 |" in outcome.summary_markdown
    with Store(read_only=True) as store:
        reviews = [r for _n, r in store.reviews(run_id)]
        assert [(r.approved, r.reviewer) for r in reviews] == [(False, "ui"), (True, "ui")]
        assert "1+2" in reviews[0].feedback
