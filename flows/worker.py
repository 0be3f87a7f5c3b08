"""``video2bt worker``: Prefect's process worker for a pool, started after a credentials check, and stopped promptly.

Prefect's ``prefect worker start`` meets a wrong ``PREFECT_API_AUTH_STRING`` with a 33-line traceback, and one
SIGTERM did not end it within 30 s (verified, Prefect 3.9.8). So the credentials are checked first
(:func:`flows.deploy.use_server`: one line, exit 22), and the worker runs as a child in a session of its own: a
SIGINT or SIGTERM here is forwarded to it as SIGTERM, and after :data:`STOP_GRACE_S` the worker and every
process under it (its flow runs start sessions of their own) are killed. A flow run killed so is recorded
crashed in the store (its process is gone) and can be run again (``video2bt rerun``).
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from flows.reconcile import RECONCILE_EVERY_S, reconcile
from storage import Store

STOP_GRACE_S = 5.0
"""How long a stopping worker gets to end by itself before it and its flow runs are killed."""


def worker_command(pool: str, limit: int, name: str | None = None) -> list[str]:
    """The ``prefect worker start`` command line for ``pool`` with ``limit`` flow runs at once."""
    name = name or f"{socket.gethostname()}-{os.getpid()}"
    return [
        sys.executable, "-m", "prefect", "worker", "start", "--pool", pool, "--type", "process",
        "--limit", str(limit), "--name", name,
    ]  # fmt: skip


def run_worker(server: str, pool: str, limit: int, results: Path | None = None) -> int:
    """Run a worker of ``pool`` on ``server`` until it exits or a signal stops it; its exit code (0 when stopped).

    ``results``: where the flow runs keep their stage results (``PREFECT_LOCAL_STORAGE_PATH``), a folder every
    host reaches (a shared mount), so that a run resumed or rerun on another host finds its stages cached.
    """
    from flows.pipelines import PipelineError
    from flows.server import watch
    from flows.team_server import use_server

    if limit < 1:
        raise PipelineError(f"--limit {limit} is no number of flow runs; valid: 1 or more")
    use_server(server)
    if results is not None:
        results.mkdir(parents=True, exist_ok=True)
        os.environ["PREFECT_LOCAL_STORAGE_PATH"] = str(results.resolve())
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        child = subprocess.Popen(worker_command(pool, limit), start_new_session=True)
        watch(child.pid)  # a kill -9 of this process must not leave the worker (and its flow runs) behind
        print(f"video2bt: worker on pool {pool!r} of {server} ({limit} run(s) at once); Ctrl-C stops it", flush=True)
        keeper = Reconciler()
        while child.poll() is None and not stop.wait(0.2):
            keeper.maybe()
        if child.poll() is None:
            stop_worker(child)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0 if stop.is_set() else int(child.returncode or 0)


class Reconciler:
    """Reconciles the store with the server (:func:`flows.reconcile.reconcile`) every ``every_s``, saying what it
    changed; a store or server that fails is said once per distinct reason, and the worker goes on."""

    def __init__(self, every_s: float = RECONCILE_EVERY_S) -> None:
        self.every_s, self._next, self._said = every_s, time.monotonic() + every_s, ""

    def maybe(self) -> None:
        """Reconcile when it is due."""
        if time.monotonic() < self._next:
            return
        self._next = time.monotonic() + self.every_s
        try:
            with Store() as store:
                done = reconcile(store)
        except Exception as exc:  # a store or server that is away now may be back at the next round
            reason = f"{type(exc).__name__}: {exc}"
            if reason != self._said:
                print(f"video2bt: worker: could not reconcile the store with the server: {reason}", flush=True)
            self._said = reason
            return
        self._said = ""
        for run_id in done.crashed_in_prefect:
            print(f"video2bt: worker: run {run_id[:12]} lost its process: set Crashed in Prefect", flush=True)
        for run_id in done.ended_in_store:
            print(f"video2bt: worker: run {run_id[:12]} ended at its review in Prefect: ended in the store", flush=True)


def stop_worker(child: subprocess.Popen[bytes], grace_s: float = STOP_GRACE_S) -> None:
    """SIGTERM to the worker; after ``grace_s`` SIGKILL to it and every process under it."""
    victims = descendants(child.pid)  # before it goes: its orphans are re-parented and no longer findable
    with contextlib.suppress(ProcessLookupError):
        os.killpg(child.pid, signal.SIGTERM)
    with contextlib.suppress(subprocess.TimeoutExpired):
        child.wait(timeout=grace_s)
    for pid in [child.pid, *victims, *descendants(child.pid)]:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGKILL)
    child.wait()


def descendants(root: int) -> list[int]:
    """Every process under ``root`` (children, grandchildren …), from ``/proc``; empty where there is none."""
    parents: dict[int, list[int]] = {}
    proc = Path("/proc")
    for entry in proc.iterdir() if proc.is_dir() else ():
        try:
            stat = (entry / "stat").read_text()
            parents.setdefault(int(stat[stat.rfind(")") + 2 :].split()[1]), []).append(int(entry.name))
        except (OSError, ValueError, IndexError):
            continue
    out, todo = [], [root]
    while todo:
        for kid in parents.get(todo.pop(), []):
            out.append(kid)
            todo.append(kid)
    return out
