"""Scheduled batch planning: every new video in an inbox folder gets one ``plan`` flow run.

"New" means its sha256 has no completed plan run in the store yet, so dropping the same file twice,
or renaming it, plans it once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow

from flows.provenance import file_sha256
from storage import Store

MEDIA_SUFFIXES = (".mp4", ".mov", ".mkv", ".webm", ".m4v", ".avi")


def new_videos(inbox: Path) -> list[tuple[Path, str]]:
    """(path, sha256) of the inbox's videos not yet planned, in name order; duplicates by content once."""
    if not inbox.is_dir():
        from flows.pipelines import PipelineError

        raise PipelineError(f"inbox {inbox} is not a folder")
    with Store() as store:
        done = store.input_values("plan", "video_sha256")
    seen: set[str] = set()
    out = []
    for path in sorted(p for p in inbox.iterdir() if p.suffix.lower() in MEDIA_SUFFIXES and p.is_file()):
        sha = file_sha256(path)
        if sha not in done and sha not in seen:
            seen.add(sha)
            out.append((path, sha))
    return out


@flow(name="plan-inbox")
def plan_inbox(inbox: str, pipeline: str = "default") -> dict[str, Any]:
    """Plan each new video of ``inbox`` as its own ``plan`` flow run; a failing video does not stop the batch."""
    from flows.pipelines import plan_flow

    planned, failed = [], {}
    for path, _sha in new_videos(Path(inbox)):
        state = plan_flow(str(path), pipeline=pipeline, review="auto", return_state=True)
        if state.is_completed():
            planned.append(str(path))
        else:
            failed[str(path)] = state.message or "failed"
    return {"planned": planned, "failed": failed}


def serve_inbox(inbox: Path, cron: str | None, interval_s: float | None, pipeline: str = "default") -> None:
    """Serve the ``plan-inbox`` deployment on a schedule (blocks until interrupted)."""
    schedule: dict[str, Any] = {"cron": cron} if cron else {"interval": interval_s} if interval_s else {}
    plan_inbox.serve(
        name="inbox",
        parameters={"inbox": str(inbox.resolve()), "pipeline": pipeline},
        description=f"plan every new video in {inbox}",
        print_starting_message=True,
        **schedule,
    )
