"""The Prefect flows: ``plan``, ``match``, ``execute`` and ``assemble`` (= plan → match → execute).

Flows only wire stages (:mod:`flows.plan`, :mod:`flows.stages`); their parameters are plain values so
that a run can be repeated exactly (``video2bt rerun``) from the inputs stored with it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow

from flows.plan import PlanOptions, plan_stages
from flows.provenance import file_sha256
from flows.recorded import recorded_run
from schemas.errors import Video2BTError
from specs import load_pipeline


class PipelineError(Video2BTError):
    """A flow cannot start with the inputs it was given."""

    exit_code = 6


def _video(video: str) -> tuple[str, str]:
    path = Path(video)
    if not path.is_file():
        raise PipelineError(f"no such video or audio file: {video}")
    return str(path.resolve()), file_sha256(path)


@flow(name="plan", log_prints=False)
def plan_flow(
    video: str,
    pipeline: str = "default",
    review: str | None = None,
    model: str | None = None,
    language: str | None = None,
    keyframes_at: list[float] | None = None,
    poll_interval_s: int | None = None,
    run_id: str | None = None,
) -> dict[str, Any]:
    """Plan one video: transcript, key frames, subtasks (reviewed), BT plan (reviewed), all stored."""
    spec = load_pipeline(pipeline)
    path, sha = _video(video)
    inputs = {
        "video": path, "video_sha256": sha, "pipeline": pipeline, "review": review, "model": model,
        "language": language, "keyframes_at": list(keyframes_at or []),
    }  # fmt: skip
    opts = PlanOptions(
        review=review,  # type: ignore[arg-type]
        model=model,
        language=language,
        keyframes_at=tuple(keyframes_at or ()),
        poll_interval_s=poll_interval_s,
    )
    with recorded_run("plan", inputs, run_id=run_id, video_sha256=sha, model=model or "offline") as ctx:
        plan = plan_stages(ctx, path, sha, spec, opts)
        return {"run_id": ctx.run_id, "plan": plan.model_dump(mode="json"), "stages": dict(ctx.stage_states)}
