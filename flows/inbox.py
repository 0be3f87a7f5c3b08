"""Scheduled batch planning: every new video in an inbox folder gets one ``plan`` flow run.

"New" means its sha256 has no plan run in the store yet, so dropping the same file twice, or renaming it,
plans it once. A file whose plan *failed* is not tried again at every pass (it would fail again, a new
failed run each interval): it waits until its content changes (a new sha256) or ``video2bt rerun RUN``
runs it again. A run that was interrupted or crashed (serve stopped, the machine went down) is retried.

``serve`` keeps Prefect's runner in a child process of its own, so that SIGINT/SIGTERM end it within
:data:`STOP_GRACE_S` and a bit: Prefect's runner, told to stop, pauses its deployment and cancels its runs
through the API, which retries for a minute when the server is gone already.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from prefect import flow

from flows.provenance import file_sha256
from storage import Store

MEDIA_SUFFIXES = (".mp4", ".mov", ".mkv", ".webm", ".m4v", ".avi")
INTERRUPTED = ("KeyboardInterrupt", "TerminationSignal", "CancelledError", "SystemExit", "Abort")
"""Exception names of a run that was stopped rather than failed on its input (the store keeps ``Name: …``)."""
STOP_GRACE_S = 1.5
"""How long a stopping ``serve`` lets its runner end cleanly before it kills the runner's process group (on
2 busy cores the runner took longer than 2.5 s to act on SIGTERM; its flow runs record the signal sooner)."""


@dataclass(frozen=True)
class Skipped:
    """An inbox file not planned again: its plan failed, and it has not changed since."""

    path: Path
    sha256: str
    run_id: str
    error: str

    def __str__(self) -> str:
        return (
            f"{self.path.name}: its plan failed in run {self.run_id[:12]} ({self.error[:200]}); "
            f"change the file or `video2bt rerun {self.run_id[:12]}`"
        )


def interrupted(error: str | None) -> bool:
    """Whether a failed run's stored error says it was stopped (not that its input is bad)."""
    return (error or "").split(":", 1)[0].strip() in INTERRUPTED


def inbox_files(inbox: Path) -> tuple[list[tuple[Path, str]], list[Skipped]]:
    """(path, sha256) of the inbox's videos to plan, in name order, duplicates by content once; and the
    videos left out because their plan failed."""
    if not inbox.is_dir():
        from flows.pipelines import PipelineError

        raise PipelineError(f"inbox {inbox} is not a folder")
    with Store() as store:
        runs = store.runs("plan")
    done: set[str] = set()
    failed: dict[str, tuple[str, str]] = {}
    for run in reversed(runs):  # oldest first: the newest run of a sha decides
        sha = run.inputs.get("video_sha256")
        if not isinstance(sha, str):
            continue
        if run.status in ("completed", "running", "waiting"):
            done.add(sha)
        elif run.status == "failed" and not interrupted(run.error):
            failed[sha] = (run.id, run.error or "failed")
        else:
            failed.pop(sha, None)  # interrupted or crashed after a failure: try it again
    seen: set[str] = set()
    out: list[tuple[Path, str]] = []
    skipped: list[Skipped] = []
    for path in sorted(p for p in inbox.iterdir() if p.suffix.lower() in MEDIA_SUFFIXES and p.is_file()):
        sha = file_sha256(path)
        if sha in done or sha in seen:
            continue
        seen.add(sha)
        if sha in failed:
            skipped.append(Skipped(path, sha, *failed[sha]))
        else:
            out.append((path, sha))
    return out, skipped


@flow(name="plan-inbox")
def plan_inbox(inbox: str, pipeline: str = "default") -> dict[str, Any]:
    """Plan each new video of ``inbox`` as its own ``plan`` flow run; a failing video does not stop the batch."""
    from prefect import get_run_logger

    from flows.pipelines import plan_flow

    todo, skipped = inbox_files(Path(inbox))
    for s in skipped:
        get_run_logger().info("not planned again: %s", s)
    planned, failed = [], {}
    for path, _sha in todo:
        state = plan_flow(str(path), pipeline=pipeline, review="auto", return_state=True)
        if state.is_completed():
            planned.append(str(path))
        else:
            failed[str(path)] = state.message or "failed"
    return {"planned": planned, "failed": failed, "skipped": [str(s) for s in skipped]}


def serve_inbox(inbox: Path, cron: str | None, interval_s: float | None, pipeline: str = "default") -> None:
    """Serve the ``plan-inbox`` deployment on a schedule until SIGINT or SIGTERM (or the runner ends).

    The runner runs in a child process and session of its own (a terminal's Ctrl-C reaches this process
    only); a signal here asks it to stop and kills its process group after :data:`STOP_GRACE_S`.
    """
    from flows.server import watch

    payload = json.dumps({"inbox": str(inbox.resolve()), "cron": cron, "interval_s": interval_s, "pipeline": pipeline})
    code = "import json, sys; from flows.inbox import run_runner; run_runner(**json.loads(sys.argv[1]))"
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        # -P: a `specs/` or `storage/` folder in the working directory must not hide this project's packages
        child = subprocess.Popen([sys.executable, "-P", "-c", code, payload], start_new_session=True)
        watch(child.pid)  # a kill -9 of serve must not leave the runner (and its flow runs) behind
        while child.poll() is None and not stop.wait(0.2):
            pass
        _end(child)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if not stop.is_set() and child.returncode:
        from flows.pipelines import PipelineError

        raise PipelineError(f"the inbox runner exited with code {child.returncode}; see its lines above")


def _end(child: subprocess.Popen[bytes]) -> None:
    """Ask the runner's process group to stop (SIGTERM); after the grace time, or once the runner is gone,
    kill what is left of the group (its flow runs share it)."""
    _signal_group(child.pid, signal.SIGTERM)
    with contextlib.suppress(subprocess.TimeoutExpired):
        child.wait(timeout=STOP_GRACE_S)
    _signal_group(child.pid, signal.SIGKILL)
    child.wait()


def _signal_group(pgid: int, sig: signal.Signals) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pgid, sig)


def run_runner(inbox: str, cron: str | None, interval_s: float | None, pipeline: str) -> None:
    """The runner process of :func:`serve_inbox`: serve the deployment until a signal ends it."""
    schedule: dict[str, Any] = {"cron": cron} if cron else {"interval": interval_s} if interval_s else {}
    plan_inbox.serve(
        name="inbox",
        parameters={"inbox": inbox, "pipeline": pipeline},
        description=f"plan every new video in {inbox}",
        print_starting_message=True,
        pause_on_shutdown=False,  # pausing asks the server, which a Ctrl-C may have stopped already
        limit=1,  # one pass at a time: two passes at once would plan the same new file twice
        **schedule,
    )
