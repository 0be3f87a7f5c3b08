"""The plan flow end to end on a rendered demonstration: stages, artifacts, reviews, reruns, the report."""

from __future__ import annotations

import os
import shutil
import threading
import time
from pathlib import Path
from typing import Any

import pytest
import yaml

from cli.report import write_report
from flows.pipelines import plan_flow
from flows.rerun import rerun
from flows.review import ReviewTimeout
from frontend.errors import NotMediaError
from schemas import BTPlan
from specs import SPECS_ROOT
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]

os.environ["VIDEO2BT_REVIEW_POLL_S"] = "1"

STAGES = ["transcribe", "keyframes", "evidence", "interpret", "synthesize"]


def _steps(result: dict[str, Any]) -> list[tuple[str, str, str]]:
    plan = BTPlan.model_validate(result["plan"])
    return [(s.skill, s.part, s.target) for s in plan.task.subtasks]


@pytest.fixture(scope="module")
def planned(demo_video: Path) -> dict[str, Any]:
    return plan_flow(str(demo_video))


def test_plan_flow_plans_the_demonstrated_steps_and_stores_every_artifact(planned: dict[str, Any]) -> None:
    from tests.flows.conftest import DEMO_STEPS

    assert _steps(planned) == list(DEMO_STEPS)
    assert list(planned["stages"]) == STAGES
    with Store() as store:
        run = store.run(planned["run_id"])
        assert run.status == "completed" and run.inputs["video_sha256"] == run.provenance["video_sha256"]
        assert run.provenance["specs_sha256"] and run.provenance["flow_run_id"]
        names = {(a.stage, a.name) for a in store.artifacts(run.id)}
        for needed in [("transcribe", "transcript"), ("keyframes", "keyframes"), ("interpret", "task_plan"),
                       ("synthesize", "bt_plan"), ("synthesize", "btcpp_xml"), ("synthesize", "checks")]:  # fmt: skip
            assert needed in names
        assert any(stage == "keyframes" and name.startswith("frame_") for stage, name in names)
        checks = store.artifact(run.id, "synthesize", "checks").json()
        assert checks["SVR"] == 1.0 and checks["LCR"] == 1.0 and checks["ok"]
        for i in range(2):  # the tree as a picture for the reviewer and the report
            assert (store.artifact(run.id, "synthesize", f"bt_{i}_png").blob or b"")[:4] == b"\x89PNG"
        xml = store.artifact(run.id, "synthesize", "btcpp_xml").blob or b""
        assert b'BTCPP_format="4"' in xml
        assert [(n, r.stage, r.approved, r.reviewer) for n, r in store.reviews(run.id)] == [
            (0, "interpret", True, "auto"), (0, "synthesize", True, "auto"),
        ]  # fmt: skip


def test_rerun_of_a_finished_run_is_fully_cached_and_stores_nothing_twice(planned: dict[str, Any]) -> None:
    with Store() as store:
        before = [(a.stage, a.name, a.sha256) for a in store.artifacts(planned["run_id"]) if a.name != "stage_state"]
    again = rerun(planned["run_id"])
    assert again["run_id"] == planned["run_id"]
    assert set(again["stages"].values()) == {"Cached"}
    with Store() as store:
        after = [(a.stage, a.name, a.sha256) for a in store.artifacts(planned["run_id"]) if a.name != "stage_state"]
        assert after == before
        assert len(store.reviews(planned["run_id"])) == 2


def test_report_page_shows_every_section(planned: dict[str, Any], tmp_path: Path) -> None:
    with Store() as store:
        page = write_report(store, planned["run_id"], tmp_path).read_text()
    for section in ("Key frames", "Transcript", "Subtasks", "Behaviour tree", "Review history"):
        assert f"<h2>{section}" in page
    assert "data:image/png;base64," in page and "insert" in page and "gear1" in page
    assert "alt='b_0'" in page and "alt='b_1'" in page


def test_review_timeout_fails_the_run_and_a_rerun_resumes_after_the_cached_stages(
    demo_video: Path, tmp_path: Path
) -> None:
    video = tmp_path / "again.mp4"
    shutil.copy(demo_video, video)
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    spec["review_timeout_s"] = 3
    pipeline = tmp_path / "pipelines" / "quick.yaml"
    pipeline.parent.mkdir()
    pipeline.write_text(yaml.safe_dump(spec))

    with pytest.raises(ReviewTimeout):
        plan_flow(str(video), pipeline=str(pipeline), review="ui", poll_interval_s=1)
    with Store() as store:
        failed = store.runs("plan")[0]
        assert failed.status == "failed" and "ReviewTimeout" in (failed.error or "")
        assert {a.stage for a in store.artifacts(failed.id)} == {"transcribe", "keyframes", "evidence", "interpret"}

    # The reviewer answers this time: a second client resumes the paused rerun.
    from tests.flows.test_prefect_plumbing import resume_when_paused

    answer = threading.Thread(target=resume_when_paused, args=("plan", {"approved": True, "reviewer": "ana"}, 2))
    answer.start()
    spec["review_timeout_s"] = 120
    pipeline.write_text(yaml.safe_dump(spec))
    result = rerun(failed.id)
    answer.join(timeout=120)
    assert result["run_id"] == failed.id
    # the stages finished before the failure come back from the cache; the rest of the flow runs now
    # (synthesize may itself be a cache hit: the same task plan was synthesized by another run's video)
    assert list(result["stages"]) == STAGES
    assert {s: result["stages"][s] for s in STAGES[:4]} == dict.fromkeys(STAGES[:4], "Cached")
    with Store() as store:
        run = store.run(failed.id)
        assert run.status == "completed" and run.error is None
        assert ("synthesize", "bt_plan") in {(a.stage, a.name) for a in store.artifacts(run.id)}
        reviewers = [(r.stage, r.reviewer) for _n, r in store.reviews(run.id)]
        assert reviewers == [("interpret", "ana"), ("synthesize", "ana")]


def test_missing_video_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(NotMediaError, match="no such video"):
        plan_flow(str(tmp_path / "nope.mp4"))
    time.sleep(0)
