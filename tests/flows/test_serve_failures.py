"""`video2bt serve --inbox DIR` under a bad file and signals (issue 19, item 5): a file whose plan failed is
not planned again at every pass, only once it changes; SIGINT and SIGTERM end serve within 5 s and leave no
runner or flow run behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import httpx
import pytest

from storage import Store

pytestmark = pytest.mark.slow


def _wait_for(predicate: Callable[[], bool], deadline_s: float, what: str) -> None:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(1)
    raise AssertionError(f"timed out waiting for {what}")


def _plan_runs(db: Path) -> list[tuple[str, str]]:
    """(status, video sha256) of the store's plan runs, oldest first."""
    if not db.exists():
        return []
    with Store(db, read_only=True) as store:
        return [(r.status, str(r.inputs.get("video_sha256"))) for r in reversed(store.runs("plan"))]


def _sha(path: Path) -> str:
    from flows.provenance import file_sha256

    return file_sha256(path)


def _passes(api: str) -> int:
    """Completed ``plan-inbox`` flow runs (one per scheduled pass)."""
    flows = {f["id"]: f["name"] for f in httpx.post(f"{api}/flows/filter", json={}, timeout=10).json()}
    runs = httpx.post(f"{api}/flow_runs/filter", json={"limit": 200}, timeout=10).json()
    return sum(1 for r in runs if flows.get(r["flow_id"]) == "plan-inbox" and r["state"]["type"] == "COMPLETED")


def _runners(inbox: Path) -> list[int]:
    """Pids of processes still serving ``inbox`` (the runner, its flow runs)."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and str(inbox) in (entry / "cmdline").read_bytes().decode(errors="replace"):
                found.append(int(entry.name))
        except OSError:
            continue
    return found


def _group(pgid: int) -> list[int]:
    """Pids of the processes in process group ``pgid``."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            stat = (entry / "stat").read_text() if entry.name.isdigit() else ""
        except OSError:
            continue
        if stat and int(stat[stat.rfind(")") + 2 :].split()[2]) == pgid:
            found.append(int(entry.name))
    return found


def _serve(inbox: Path, db: Path, api: str, log: Path) -> subprocess.Popen[bytes]:
    env = {**os.environ, "PREFECT_API_URL": api, "VIDEO2BT_DB": str(db), "PREFECT_RUNNER_POLL_FREQUENCY": "2"}
    with log.open("wb") as out:
        return subprocess.Popen([sys.executable, "-m", "cli.main", "serve", "--inbox", str(inbox), "--interval", "3"],
                                env=env, stdout=out, stderr=subprocess.STDOUT)  # fmt: skip


def _stop(serve: subprocess.Popen[bytes], sig: signal.Signals) -> float:
    """Send ``sig`` to serve alone (as `kill` does; a terminal's Ctrl-C reaches its process group) and time
    how long it takes to exit."""
    start = time.monotonic()
    serve.send_signal(sig)
    try:
        serve.wait(timeout=30)
    except subprocess.TimeoutExpired:
        serve.kill()
        serve.wait()
    return time.monotonic() - start


def test_a_failed_file_waits_until_it_changes_and_sigint_stops_serve(real_server: str, tmp_path: Path) -> None:
    inbox = tmp_path / "inbox"
    inbox.mkdir()
    bad = inbox / "bad.mp4"
    bad.write_text("a text file with a video's name\n")
    db = tmp_path / "serve.duckdb"
    serve = _serve(inbox, db, real_server, tmp_path / "serve.log")
    try:
        _wait_for(lambda: ("failed", _sha(bad)) in _plan_runs(db), 300, "the bad file's plan to fail")
        groups = {os.getpgid(pid) for pid in _runners(inbox) if pid != serve.pid}
        assert groups, "no runner process found"
        assert [status for status, _ in _plan_runs(db)] == ["failed"]
        passes = _passes(real_server)
        _wait_for(lambda: _passes(real_server) >= passes + 2, 300, "two more passes over the inbox")
        assert len(_plan_runs(db)) == 1, "a failed file was planned again although it did not change"
        with bad.open("a") as f:
            f.write("edited\n")  # a new sha256: worth another try
        _wait_for(lambda: ("failed", _sha(bad)) in _plan_runs(db), 300, "the changed file's plan to fail")
        runs = _plan_runs(db)
        assert [status for status, _ in runs] == ["failed", "failed"] and runs[0][1] != runs[1][1]
    finally:
        took = _stop(serve, signal.SIGINT)
    assert took < 5.0, f"serve took {took:.1f} s to stop on SIGINT"
    assert serve.returncode == 0, (tmp_path / "serve.log").read_text()[-2000:]
    _wait_for(lambda: not any(_group(g) for g in groups), 5, "the runner and its flow runs to end")


def test_sigterm_stops_serve_within_5_s(real_server: str, tmp_path: Path) -> None:
    inbox = tmp_path / "inbox"
    inbox.mkdir()
    log = tmp_path / "serve.log"
    serve = _serve(inbox, tmp_path / "s.duckdb", real_server, log)
    try:
        _wait_for(lambda: b"is being served" in log.read_bytes(), 300, "the deployment to be served")
    finally:
        took = _stop(serve, signal.SIGTERM)
    assert took < 5.0, f"serve took {took:.1f} s to stop on SIGTERM"
    assert serve.returncode == 0, log.read_text()[-2000:]
    _wait_for(lambda: not _runners(inbox), 5, "the runner to end")
