"""Scheduled batches: `video2bt serve --inbox DIR` plans every new video once, one plan run per video."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from schemas import Subtask
from storage import Store

pytestmark = pytest.mark.slow


def _second_video(out: Path) -> Path:
    from demo.audio import synthesize_narration
    from demo.render import DemoOptions, render_demo
    from specs import load_scene

    scene = load_scene()
    steps = (Subtask(skill="insert", part="compound_gear", target="shaft2"),)
    narration = synthesize_narration(steps, ("Put the double gear on the middle shaft.",), scene, narration_id="b")
    render_demo(narration, out, scene=scene, options=DemoOptions(fps=8, width=320, height=240))
    return out


def _completed_plan_runs(api: str) -> int:
    flows = {f["id"]: f["name"] for f in httpx.post(f"{api}/flows/filter", json={}, timeout=10).json()}
    runs = httpx.post(f"{api}/flow_runs/filter", json={"limit": 100}, timeout=10).json()
    return sum(1 for r in runs if flows.get(r["flow_id"]) == "plan" and r["state"]["type"] == "COMPLETED")


def _wait_for(predicate: object, deadline_s: float, what: str) -> None:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        if predicate():  # type: ignore[operator]
            return
        time.sleep(1)
    raise AssertionError(f"timed out waiting for {what}")


def test_serve_plans_each_new_video_once(real_server: str, demo_video: Path, tmp_path: Path) -> None:
    inbox = tmp_path / "inbox"
    inbox.mkdir()
    shutil.copy(demo_video, inbox / "a.mp4")
    shutil.copy(demo_video, inbox / "a-again.mp4")  # same content under another name: planned once
    (inbox / "notes.txt").write_text("not a video")
    db = tmp_path / "serve.duckdb"
    env = {**os.environ, "PREFECT_API_URL": real_server, "VIDEO2BT_DB": str(db), "PREFECT_RUNNER_POLL_FREQUENCY": "2"}
    serve = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "serve", "--inbox", str(inbox), "--interval", "5"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
    )  # fmt: skip
    try:
        _wait_for(lambda: _completed_plan_runs(real_server) >= 1, 300, "the first video to be planned")
        _second_video(inbox / "b.mp4")
        _wait_for(lambda: _completed_plan_runs(real_server) >= 2, 300, "the new video to be planned")
        time.sleep(12)  # two more scheduled passes find nothing new
    finally:
        os.killpg(serve.pid, signal.SIGINT)
        try:
            serve.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(serve.pid, signal.SIGKILL)
    assert _completed_plan_runs(real_server) == 2
    with Store(db, lock_timeout_s=30) as store:
        runs = store.runs("plan")
        assert len(runs) == 2 and {r.status for r in runs} == {"completed"}
        assert len({r.inputs["video_sha256"] for r in runs}) == 2
        planned = {Path(r.inputs["video"]).name for r in runs}
        assert "b.mp4" in planned and len(planned & {"a.mp4", "a-again.mp4"}) == 1
