"""assemble = plan → match → execute: the whole pipeline on a rendered demonstration, and a SIGKILL mid-execution.

The pipeline here uses the descriptor matcher (the learned one trains for minutes on first use; its own
tests cover it) and no disturbance, to keep the run short; everything else is the default pipeline.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx
import pytest
import yaml

from cli.report import write_report
from flows.pipelines import assemble_flow
from flows.rerun import rerun
from schemas import MatchResult
from specs import SPECS_ROOT
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory: pytest.TempPathFactory) -> str:
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    for stage in spec["stages"]:
        if stage["name"] == "match":
            stage["backend"] = "descriptor"
    path = tmp_path_factory.mktemp("pipelines") / "pipelines" / "quick.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(spec))
    return str(path)


@pytest.fixture(scope="module")
def assembled(demo_video: Path, pipeline: str, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    video = tmp_path_factory.mktemp("assemble") / "execution.mp4"
    return assemble_flow(str(demo_video), pipeline=pipeline, execution_video=str(video))


def test_assemble_plans_matches_executes_and_stores_it_all(assembled: dict[str, Any], tmp_path: Path) -> None:
    assert list(assembled["stages"]) == [
        "transcribe",
        "keyframes",
        "evidence",
        "interpret",
        "synthesize",
        "match",
        "execute",
    ]
    names = {p["name"] for p in assembled["match"]["pairs"]}
    assert names == {"gear1", "compound_gear", "gear2", "gear3", "cover_plate"}
    report = assembled["report"]
    assert report["subtasks"] == 2
    with Store() as store:
        run = store.run(assembled["run_id"])
        assert run.status == "completed" and run.flow == "assemble"
        executions = store.executions(run.id)
        assert len(executions) == 1 and executions[0].subtasks == 2
        # execution started from the approved match, and its stored report says so
        assert executions[0].match == MatchResult.model_validate(assembled["match"])
        assert executions[0].events[0].detail.startswith("tracker seeded from match by descriptor")
        metrics = store.metrics(run.id)
        assert metrics["CR"][0] == executions[0].cr and metrics["TS"][0] == executions[0].ts
        stages = {a.stage for a in store.artifacts(run.id)}
        assert {"match", "execute"} <= stages
        assert store.artifact(run.id, "match", "annotated_png").blob[:4] == b"\x89PNG"  # type: ignore[index]
        assert [r.stage for _n, r in store.reviews(run.id)] == ["interpret", "synthesize", "match"]
        page = write_report(store, run.id, tmp_path).read_text()
    assert "Started from the match by <b>descriptor</b> (round 0): " in page
    assert Path(report["video"] or "").is_file()


def _running_task(api: str, name: str, deadline_s: float = 300) -> None:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        runs = httpx.post(f"{api}/task_runs/filter", json={"limit": 50, "sort": "EXPECTED_START_TIME_DESC"}, timeout=10)
        for run in runs.json():
            if run["name"].startswith(name) and run["state"] and run["state"]["type"] == "RUNNING":
                return
        time.sleep(0.5)
    raise AssertionError(f"no {name!r} task started running")


def test_sigkill_mid_execution_then_rerun_completes_from_cache(demo_video: Path, pipeline: str, tmp_path: Path) -> None:
    from prefect.settings import PREFECT_API_URL

    api = str(PREFECT_API_URL.value())
    video = tmp_path / "killed.mp4"
    video.write_bytes(demo_video.read_bytes() + b"")  # same content: the plan stages are cache hits
    env = {**os.environ, "PREFECT_API_URL": api}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "run", str(video), "--pipeline", pipeline, "--out", str(tmp_path / "out"),
         "--disturbance", "I", "--seed", "3"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip
    try:
        _running_task(api, "execute")
        time.sleep(2)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL

    with Store() as store:  # the file is intact and the killed run is shown crashed (its process is gone)
        killed = store.runs("assemble")[0]
        assert killed.status == "crashed" and killed.inputs["disturbance"] == "I"
        before = {(a.stage, a.name, a.sha256) for a in store.artifacts(killed.id) if a.name != "stage_state"}
        assert {s for s, _n, _h in before} == {
            "transcribe",
            "keyframes",
            "evidence",
            "interpret",
            "synthesize",
            "match",
        }

    result = rerun(killed.id)
    assert result["run_id"] == killed.id
    assert result["stages"]["execute"] == "Completed"
    assert {
        result["stages"][s] for s in ("transcribe", "keyframes", "evidence", "interpret", "synthesize", "match")
    } == {"Cached"}
    with Store() as store:
        run = store.run(killed.id)
        assert run.status == "completed"
        after = {(a.stage, a.name, a.sha256) for a in store.artifacts(run.id) if a.name != "stage_state"}
        assert before <= after and {s for s, _n, _h in after - before} == {"execute"}
        assert len(store.executions(run.id)) == 1
