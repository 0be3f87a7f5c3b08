"""Real ``video2bt worker`` processes (one data dir and Prefect home each, standing in for hosts) on one
Prefect server and one PostgreSQL store, and distinct narrated videos to feed them."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx

from tests.flows.plan_processes import data_dir_env


def host_env(home: Path, store: str) -> dict[str, str]:
    """One host's environment: its own data dir and Prefect home, the shared store."""
    return data_dir_env(home) | {"VIDEO2BT_DB": store}


@dataclass
class Worker:
    """One ``video2bt worker`` process; its output goes to a file."""

    proc: subprocess.Popen[bytes]
    log: Path

    def stop(self) -> float:
        """SIGTERM it; the seconds until it exited (killed with its group after 60 s)."""
        start = time.monotonic()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        return time.monotonic() - start

    def output(self) -> str:
        """What it printed."""
        return self.log.read_text(errors="replace")


def start_worker(env: dict[str, str], server: str, pool: str, log: Path, *extra: str) -> Worker:
    """Start ``video2bt worker --server … --pool … --limit 2`` (in its own process group)."""
    with log.open("wb") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "cli.main", "worker", "--server", server, "--pool", pool, "--limit", "2", *extra],
            env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
    return Worker(proc, log)


def flow_runs(api: str, deployment: str | None = None) -> list[dict[str, Any]]:
    """The server's flow runs (of the deployment ``flow/name`` only, when given)."""
    body: dict[str, Any] = {"limit": 200}
    if deployment is not None:
        found = httpx.get(f"{api}/deployments/name/{deployment}", timeout=30)
        found.raise_for_status()
        body["deployments"] = {"id": {"any_": [found.json()["id"]]}}
    answer = httpx.post(f"{api}/flow_runs/filter", json=body, timeout=30)
    answer.raise_for_status()
    return list(answer.json())


def wait_until(what: str, check: Callable[[], bool], deadline_s: float, logs: Callable[[], str] = str) -> float:
    """Poll ``check`` until it is true; the seconds it took (an assertion error naming ``what`` at the deadline)."""
    start = time.monotonic()
    while not check():
        if time.monotonic() - start > deadline_s:
            raise AssertionError(f"{what}: not within {deadline_s:.0f} s\n{logs()[-4000:]}")
        time.sleep(1)
    return time.monotonic() - start


def create_run(api: str, deployment: str, parameters: dict[str, Any]) -> str:
    """A new flow run of the deployment ``flow/name`` with ``parameters``: its id."""
    found = httpx.get(f"{api}/deployments/name/{deployment}", timeout=30)
    found.raise_for_status()
    answer = httpx.post(
        f"{api}/deployments/{found.json()['id']}/create_flow_run", json={"parameters": parameters}, timeout=30
    )
    answer.raise_for_status()
    return str(answer.json()["id"])


def state_of(api: str, flow_run_id: str) -> tuple[str, str]:
    """The flow run's state (type, name), e.g. ("PAUSED", "Suspended")."""
    answer = httpx.get(f"{api}/flow_runs/{flow_run_id}", timeout=30)
    answer.raise_for_status()
    state = answer.json()["state"] or {}
    return str(state.get("type", "")), str(state.get("name", ""))


def inbox_on_two_hosts(server: str, store: str, work: Path, pool: str) -> tuple[Path, list[Worker]]:
    """``video2bt deploy`` of an inbox (``work/inbox``, a pass every 5 s) on ``pool``, and two workers with their
    own data dir and Prefect home and one result folder (``work/results``): the inbox and the workers."""
    from tests.flows.plan_processes import cli

    inbox = work / "inbox"
    inbox.mkdir()
    hosts = [host_env(work / f"host{i}", store) for i in range(2)]
    deployed = cli(hosts[0], "deploy", "--server", server, "--pool", pool, "--inbox", str(inbox), "--interval", "5")
    assert deployed.returncode == 0, deployed.stderr[-3000:]
    assert "deployments: plan/plan, assemble/assemble, inbox/inbox" in deployed.stdout
    results = str(work / "results")
    return inbox, [
        start_worker(env, server, pool, work / f"worker{i}.log", "--results", results) for i, env in enumerate(hosts)
    ]


def outputs(workers: list[Worker]) -> str:
    """The end of what each worker printed (for a failing wait)."""
    return "\n".join(w.output()[-3000:] for w in workers)
