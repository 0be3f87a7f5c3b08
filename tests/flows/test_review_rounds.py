"""Reviews a person finishes on a German video: feedback in English is applied, unintelligible feedback is asked
again (the run does not fail), the corrected plan gets its own review, and ``rerun`` re-opens a review that timed
out or that the run failed at — with the pause line naming the run's UI page, and the report showing the
corrected subtasks and the review history. Pauses are resolved by a second client, as the Prefect UI does."""

from __future__ import annotations

import asyncio
import os
import shutil
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path
from typing import Any

import pytest
import yaml

from cli.report import write_report
from flows.pipelines import plan_flow
from flows.rerun import rerun
from flows.review import ReviewNotApproved, ReviewTimeout, flow_run_url
from schemas import BTPlan
from specs import SPECS_ROOT
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]

os.environ["VIDEO2BT_REVIEW_POLL_S"] = "1"  # a rerun takes its poll interval from here

ORIGINAL = [("insert", "gear1", "shaft1"), ("place", "cover_plate", "base_plate")]
CORRECTED = [("insert", "gear1", "shaft1"), ("insert", "gear3", "shaft3")]
ENGLISH = "The second step is the small gear onto the right shaft."


@pytest.fixture(scope="module")
def german_video(shared_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """demo_09: two steps narrated in German (real speech from ../shared), rendered small."""
    narration = shared_dir / "narrations" / "demo_09.yaml"
    if not narration.is_file():
        pytest.skip(f"{narration} is absent")
    assert yaml.safe_load(narration.read_text())["language"] == "de"
    out = tmp_path_factory.mktemp("german") / "demo_09.mp4"
    cmd = [sys.executable, "-m", "cli.main", "render-demo", str(narration), "--out", str(out), "--fps", "8",
           "--size", "320x240"]  # fmt: skip
    subprocess.run(cmd, check=True, capture_output=True, timeout=300, cwd=Path(__file__).resolve().parents[2])
    return out


def _pipeline(tmp_path: Path, **fields: Any) -> Path:
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    spec.update(fields)
    path = tmp_path / "pipelines" / "rounds.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(yaml.safe_dump(spec))
    return path


class Reviewer(threading.Thread):
    """A second client: answers the next paused ``plan`` runs in order, keeping the page each one showed."""

    def __init__(self, answers: list[dict[str, Any]], deadline_s: float = 150) -> None:
        super().__init__(daemon=True)
        self.answers, self.deadline_s = answers, deadline_s
        self.pages: list[str] = []

    def run(self) -> None:
        from prefect.flow_runs import resume_flow_run

        end = time.monotonic() + self.deadline_s
        for answer in self.answers:
            while time.monotonic() < end:
                found = asyncio.run(_paused())
                if found is not None:
                    self.pages.append(found[1])
                    resume_flow_run(uuid.UUID(found[0]), run_input=answer)
                    time.sleep(1.5)  # the flow takes the answer before it can pause again
                    break
                time.sleep(0.5)


async def _paused() -> tuple[str, str] | None:
    """A paused ``plan`` run and the review page it published last (what the form's description shows)."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import (
        ArtifactFilter,
        ArtifactFilterFlowRunId,
        FlowRunFilter,
        FlowRunFilterState,
        FlowRunFilterStateType,
    )
    from prefect.client.schemas.objects import StateType
    from prefect.client.schemas.sorting import ArtifactSort

    async with get_client() as client:
        paused = FlowRunFilter(state=FlowRunFilterState(type=FlowRunFilterStateType(any_=[StateType.PAUSED])))
        for run in await client.read_flow_runs(flow_run_filter=paused, limit=20):
            flow = await client.read_flow(run.flow_id)
            if flow.name != "plan" or not (run.state and run.state.is_paused()):
                continue
            arts = await client.read_artifacts(
                artifact_filter=ArtifactFilter(flow_run_id=ArtifactFilterFlowRunId(any_=[run.id])),
                sort=ArtifactSort.CREATED_DESC,
                limit=1,
            )
            return str(run.id), str(arts[0].data) if arts else ""
    return None


def _steps(result: dict[str, Any]) -> list[tuple[str, str, str]]:
    return [(s.skill, s.part, s.target) for s in BTPlan.model_validate(result["plan"]).task.subtasks]


def _flow_run_name(flow_run_id: str) -> str:
    from prefect.client.orchestration import get_client

    async def read() -> str:
        async with get_client() as client:
            return (await client.read_flow_run(uuid.UUID(flow_run_id))).name

    return asyncio.run(read())


def _run_logs(flow_run_id: str, deadline_s: float = 20) -> list[str]:
    """The messages of a flow run's logs on the server (the UI's Logs tab); they arrive in batches."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import LogFilter, LogFilterFlowRunId

    async def read() -> list[str]:
        async with get_client() as client:
            found = await client.read_logs(
                log_filter=LogFilter(flow_run_id=LogFilterFlowRunId(any_=[uuid.UUID(flow_run_id)]))
            )
        return [log.message for log in found]

    end = time.monotonic() + deadline_s
    while True:
        messages = asyncio.run(read())
        if any("video2bt: review:" in m for m in messages) or time.monotonic() > end:
            return messages
        time.sleep(1)


def test_english_feedback_on_a_german_video_is_applied_after_an_unintelligible_one_is_asked_again(
    german_video: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    reviewer = Reviewer([
        {"approved": False, "feedback": "zorp blifft wumble", "reviewer": "ana"},
        {"approved": False, "feedback": f"{ENGLISH} Also, zorp the wumble!", "reviewer": "ana"},
        {"approved": True, "reviewer": "ana"},  # the corrected plan, shown for approval
        {"approved": True, "reviewer": "bob"},  # the tree
    ])  # fmt: skip
    reviewer.start()
    result = plan_flow(str(german_video), pipeline=str(_pipeline(tmp_path)), review="ui", poll_interval_s=1)
    reviewer.join(timeout=30)
    err = capfd.readouterr().err
    assert _steps(result) == CORRECTED
    with Store() as store:
        run = store.run(result["run_id"])
        reviews = [(r.stage, r.approved, r.feedback, r.reviewer) for _n, r in store.reviews(run.id)]
        page = write_report(store, run.id, tmp_path).read_text()
    assert run.status == "completed"
    assert reviews == [
        ("interpret", False, "zorp blifft wumble", "ana"),
        ("interpret", False, f"{ENGLISH} Also, zorp the wumble!", "ana"),
        ("interpret", True, "", "ana"), ("synthesize", True, "", "bob"),
    ]  # fmt: skip

    # what each review showed: the plan, the plan again with what was not understood, the correction
    assert len(reviewer.pages) == 4
    assert "could not be applied" in reviewer.pages[1] and "zorp" in reviewer.pages[1]
    assert "Corrected after your feedback" in reviewer.pages[2] and ENGLISH in reviewer.pages[2]
    assert "Not understood, so not applied: \u201calso, zorp the wumble\u201d" in reviewer.pages[2]
    assert "could not be applied" not in reviewer.pages[0] + reviewer.pages[2]

    # one pause line per review, naming the run's page in the UI; the run is named after the video
    flow_run_id = str(run.provenance["flow_run_id"])
    url = flow_run_url(flow_run_id)
    assert url is not None and url.endswith(f"/runs/flow-run/{flow_run_id}")
    lines = [line for line in err.splitlines() if line.startswith("video2bt: review: ") and "waits for you" in line]
    assert len(lines) == 4 and all(url in line and "Resume" in line for line in lines)
    assert "interpret (round 2 of 3)" in lines[1] and "synthesize (round 1 of 3)" in lines[3]
    assert _flow_run_name(flow_run_id) == "plan demo_09.mp4"
    assert any("video2bt: review: interpret (round 1 of 3)" in m for m in _run_logs(flow_run_id))  # the Logs tab

    # the report: the corrected subtasks as the final plan, the first draft below, the history, no execution
    final = page.split("<h2>Subtasks", 1)[1].split("<h3>", 1)[0]
    assert "gear3" in final and "cover_plate</td>" not in final
    assert "Earlier drafts" in page and "<h2>Review history</h2>" in page
    history = page.split("<h2>Review history</h2>", 1)[1]
    assert "zorp blifft wumble" in history and html_escape(ENGLISH) in history and "bob" in history
    assert "<h2>Execution" not in page


def test_a_timed_out_review_of_the_corrected_plan_is_reopened_by_rerun(
    german_video: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    video = tmp_path / "demo_09.mp4"
    shutil.copy(german_video, video)
    pipeline = _pipeline(tmp_path, review_timeout_s=8)
    first = Reviewer([{"approved": False, "feedback": ENGLISH, "reviewer": "ana"}])
    first.start()
    with pytest.raises(ReviewTimeout):
        plan_flow(str(video), pipeline=str(pipeline), review="ui", poll_interval_s=1)
    first.join(timeout=30)
    with Store() as store:
        failed = store.runs("plan")[0]
        assert failed.status == "failed" and "ReviewTimeout" in (failed.error or "")
    capfd.readouterr()

    _pipeline(tmp_path, review_timeout_s=120)  # the reviewer is there this time
    again = Reviewer([{"approved": True, "reviewer": "ana"}, {"approved": True, "reviewer": "bob"}])
    again.start()
    result = rerun(failed.id)
    again.join(timeout=30)
    err = capfd.readouterr().err
    assert result["run_id"] == failed.id and _steps(result) == CORRECTED
    assert "Corrected after your feedback" in again.pages[0]  # the review that timed out, not the first one
    assert "interpret (round 2 of 3)" in err and "interpret (round 1 of 3)" not in err
    with Store() as store:
        assert store.run(failed.id).status == "completed"
        reviews = [(r.stage, r.approved, r.reviewer) for _n, r in store.reviews(failed.id)]
    assert reviews == [("interpret", False, "ana"), ("interpret", True, "ana"), ("synthesize", True, "bob")]


def test_a_run_that_failed_at_a_review_gets_that_review_again_from_rerun(
    german_video: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    video = tmp_path / "demo_09.mp4"
    shutil.copy(german_video, video)
    pipeline = _pipeline(tmp_path, review_rounds=1)  # one round: feedback on it ends the run
    first = Reviewer([{"approved": False, "feedback": ENGLISH, "reviewer": "ana"}])
    first.start()
    with pytest.raises(ReviewNotApproved, match="review_rounds"):
        plan_flow(str(video), pipeline=str(pipeline), review="ui", poll_interval_s=1)
    first.join(timeout=30)
    with Store() as store:
        failed = store.runs("plan")[0]
        assert failed.status == "failed" and "ReviewNotApproved" in (failed.error or "")
    capfd.readouterr()

    again = Reviewer([{"approved": True, "reviewer": "cleo"}, {"approved": True, "reviewer": "cleo"}])
    again.start()
    result = rerun(failed.id)  # replaying the stored feedback would fail the same way: it is withdrawn
    again.join(timeout=30)
    err = capfd.readouterr().err
    assert result["run_id"] == failed.id and _steps(result) == ORIGINAL
    assert "interpret review is asked again" in err
    with Store() as store:
        reviews = [(r.stage, r.approved, r.reviewer, r.withdraws) for _n, r in store.reviews(failed.id)]
        page = write_report(store, failed.id, tmp_path).read_text()
    assert reviews == [
        ("interpret", False, "ana", False), ("interpret", False, "video2bt rerun", True),
        ("interpret", True, "cleo", False), ("synthesize", True, "cleo", False),
    ]  # fmt: skip
    history = page.split("<h2>Review history</h2>", 1)[1]
    assert "feedback (withdrawn)" in history and "withdrawn by rerun" in history


def html_escape(text: str) -> str:
    import html

    return html.escape(text)
