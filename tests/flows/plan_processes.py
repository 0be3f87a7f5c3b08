"""Real ``video2bt`` processes on one data dir, for the tests of a store many people use at once."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import psutil


def data_dir_env(home: Path) -> dict[str, str]:
    """The environment of a user whose data dir is ``home``: no server configured, Prefect's home inside it."""
    env = {k: v for k, v in os.environ.items() if k not in ("PREFECT_API_URL", "VIDEO2BT_DB")}
    return env | {
        "VIDEO2BT_HOME": str(home),
        "PREFECT_HOME": str(home / "prefect"),
        "PREFECT_LOCAL_STORAGE_PATH": str(home / "prefect" / "storage"),
        "VIDEO2BT_REVIEW_POLL_S": "1",
    }


@dataclass
class Plan:
    """One ``video2bt plan`` process; its output goes to files (a full pipe would stall it)."""

    proc: subprocess.Popen[bytes]
    out: Path
    err: Path

    def wait(self, timeout_s: float) -> int:
        """Its exit code (killed with its group when it runs past ``timeout_s``)."""
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError(f"video2bt plan ran past {timeout_s:.0f} s: {self.stderr()[-2000:]}") from None

    def kill(self) -> None:
        """End it and whatever it started (cleanup after a failed test)."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()

    def result(self) -> dict[str, Any]:
        """The ``--json`` result it printed."""
        text = self.out.read_text()
        return dict(json.loads(text[text.index("{") :]))

    def stderr(self) -> str:
        """What it printed on stderr."""
        return self.err.read_text(errors="replace")

    def server_port(self, deadline_s: float = 120) -> int:
        """The port of the Prefect server this process started for itself (its uvicorn child)."""
        end = time.monotonic() + deadline_s
        while time.monotonic() < end:
            for child in psutil.Process(self.proc.pid).children(recursive=True):
                try:
                    args = child.cmdline()
                except psutil.Error:
                    continue
                if "uvicorn" in args and "--port" in args:
                    return int(args[args.index("--port") + 1])
            if self.proc.poll() is not None:
                raise AssertionError(f"plan exited before its server started: {self.stderr()[-2000:]}")
            time.sleep(0.5)
        raise AssertionError("plan started no Prefect server of its own")


def start_plan(video: Path, env: dict[str, str], out_dir: Path, name: str, *extra: str) -> Plan:
    """Start ``video2bt plan VIDEO --json`` (in its own process group)."""
    out, err = out_dir / f"{name}.out", out_dir / f"{name}.err"
    with out.open("wb") as o, err.open("wb") as e:
        proc = subprocess.Popen(
            [sys.executable, "-m", "cli.main", "plan", str(video), "--json", *extra],
            env=env, stdout=o, stderr=e, start_new_session=True,
        )  # fmt: skip
    return Plan(proc, out, err)


def cli(env: dict[str, str], *args: str, timeout_s: float = 120) -> subprocess.CompletedProcess[str]:
    """Run one ``video2bt`` command to its end."""
    return subprocess.run(
        [sys.executable, "-m", "cli.main", *args], env=env, capture_output=True, text=True, timeout=timeout_s
    )


@dataclass
class RunsLoop:
    """``video2bt runs --json`` again and again in a thread, until stopped: what each call returned."""

    env: dict[str, str]
    pause_s: float = 1.0
    calls: list[tuple[int, float, str]] = field(default_factory=list)  # (exit code, seconds, stderr)
    statuses: list[dict[str, str]] = field(default_factory=list)  # run id -> status, per successful call
    _stop: threading.Event = field(default_factory=threading.Event)
    _thread: threading.Thread | None = None

    def start(self) -> RunsLoop:
        """Start looping."""
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()
        return self

    def _loop(self) -> None:
        while not self._stop.is_set():
            start = time.monotonic()
            done = cli(self.env, "runs", "--json")
            self.calls.append((done.returncode, time.monotonic() - start, done.stderr))
            if done.returncode == 0:
                self.statuses.append({r["id"]: r["status"] for r in json.loads(done.stdout)})
            self._stop.wait(self.pause_s)  # a person's loop; back to back it would take a core from the plans

    def stop(self) -> None:
        """Stop after the call in progress."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=120)


def paused_flow_run(api: str, deadline_s: float = 180) -> str:
    """The id of the first paused flow run on the Prefect server at ``api``."""
    end = time.monotonic() + deadline_s
    while True:  # asks at least once
        try:
            runs = httpx.post(f"{api}/flow_runs/filter", json={"limit": 20}, timeout=10).json()
        except httpx.HTTPError:
            runs = []
        for run in runs:
            if run["state"] and run["state"]["type"] == "PAUSED":
                return str(run["id"])
        if time.monotonic() >= end:
            break
        time.sleep(0.5)
    raise AssertionError(f"no flow run paused for review on {api}")


def resume(api: str, flow_run_id: str) -> None:
    """Approve the paused review, as the Prefect UI's form would."""
    answer = httpx.post(
        f"{api}/flow_runs/{flow_run_id}/resume",
        json={"run_input": {"approved": True, "feedback": "", "reviewer": "tester"}},
        timeout=30,
    )
    assert answer.status_code < 300 and answer.json().get("status") == "ACCEPT", answer.text


def listening(port: int) -> bool:
    """True when something accepts TCP connections on 127.0.0.1:``port``."""
    with socket.socket() as s:
        s.settimeout(1)
        return s.connect_ex(("127.0.0.1", port)) == 0


def descriptor_pipeline(folder: Path) -> str:
    """``folder/pipelines/quick.yaml``: the default pipeline with the descriptor matcher (the learned one trains for
    minutes on first use; its own tests cover it). Its path."""
    import yaml

    from specs import SPECS_ROOT

    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    for stage in spec["stages"]:
        if stage["name"] == "match":
            stage["backend"] = "descriptor"
    path = folder / "pipelines" / "quick.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(yaml.safe_dump(spec))
    return str(path)
