"""``kill -9`` of ``video2bt plan``: the next ``video2bt runs`` shows the run crashed, and its server is gone."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import psutil
import pytest

from storage import Store
from tests.flows.plan_processes import cli, data_dir_env, listening, paused_flow_run, start_plan

pytestmark = pytest.mark.slow


def test_kill_9_during_plan_marks_the_run_crashed_and_leaves_no_server(demo_video: Path, tmp_path: Path) -> None:
    home = tmp_path / "home"
    env = data_dir_env(home)
    plan = start_plan(demo_video, env, tmp_path, "killed", "--review", "ui")
    try:
        port = plan.server_port()
        server = next(c for c in psutil.Process(plan.proc.pid).children() if "uvicorn" in " ".join(c.cmdline()))
        paused_flow_run(f"http://127.0.0.1:{port}/api")  # well inside the flow: its run is recorded, stages stored
        before = cli(env, "runs", "--json")
        assert before.returncode == 0, before.stderr
        assert [r["status"] for r in json.loads(before.stdout)] == ["running"]
        os.kill(plan.proc.pid, signal.SIGKILL)
        plan.proc.wait()
    finally:
        plan.kill()
    listed = cli(env, "runs")
    assert listed.returncode == 0, listed.stderr
    assert " crashed " in listed.stdout and f"process {plan.proc.pid}" in listed.stdout, listed.stdout
    assert "video2bt rerun" in listed.stdout
    end = time.monotonic() + 15  # the watchdog notices within ~2 s, the server stops within ~5 s more
    try:
        while (listening(port) or server.is_running()) and time.monotonic() < end:
            time.sleep(0.25)
        assert not listening(port), f"a server still listens on 127.0.0.1:{port} after its plan was killed"
        assert not server.is_running() or server.status() == psutil.STATUS_ZOMBIE
    finally:
        if server.is_running():  # the orphan of a failed check: not left for the rest of the suite
            server.kill()
    db = home / "video2bt.duckdb"
    with Store(db, read_only=True) as store:  # read-only: shown crashed, not yet recorded so
        assert store.runs()[0].status == "crashed"
    with Store(db) as store:  # the next writer records it
        run = store.runs()[0]
        assert run.status == "crashed" and run.finished is not None
        assert [a.stage for a in store.artifacts(run.id) if a.name == "stage_state"][:2] == ["transcribe", "keyframes"]
    with Store(db, read_only=True) as store:
        raw = store._rows("SELECT status FROM runs", [])
    assert raw == [{"status": "crashed"}]


def test_kill_9_while_its_server_still_starts_leaves_no_server(demo_video: Path, tmp_path: Path) -> None:
    env = data_dir_env(tmp_path / "home")
    plan = start_plan(demo_video, env, tmp_path, "early")
    try:
        port = plan.server_port()  # the moment its uvicorn child exists: the server is still starting
        server = next(c for c in psutil.Process(plan.proc.pid).children() if "uvicorn" in " ".join(c.cmdline()))
        os.kill(plan.proc.pid, signal.SIGKILL)
        plan.proc.wait()
    finally:
        plan.kill()
    end = time.monotonic() + 20  # the watchdog notices within ~2 s, the server stops within ~5 s more
    try:
        while server.is_running() and server.status() != psutil.STATUS_ZOMBIE and time.monotonic() < end:
            time.sleep(0.25)
        assert not server.is_running() or server.status() == psutil.STATUS_ZOMBIE, "the server outlived its plan"
        assert not listening(port), f"a server still listens on 127.0.0.1:{port} after its plan was killed"
    finally:
        if server.is_running():  # the orphan of a failed check: not left for the rest of the suite
            server.kill()
