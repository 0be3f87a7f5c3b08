"""``video2bt rerun RUN``: the same flow with the same inputs and run id; finished stages come back cached."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from flows.pipelines import PipelineError
from flows.provenance import file_sha256
from storage import Store


def rerun(run_id: str) -> dict[str, Any]:
    """Run ``run_id`` again. Fails clearly when its input video changed or disappeared."""
    with Store() as store:
        record = store.run(run_id)
    flows = _flows()
    if record.flow not in flows:
        raise PipelineError(f"run {record.id} is a {record.flow!r} run; rerun knows {sorted(flows)}")
    inputs = dict(record.inputs)
    video = inputs.get("video")
    if video is not None:
        try:
            sha = file_sha256(video)
        except OSError:
            raise PipelineError(
                f"run {record.id}: its input {video} is gone; cannot rerun with the same inputs"
            ) from None
        if sha != inputs.get("video_sha256"):
            raise PipelineError(
                f"run {record.id}: {video} changed since the run (sha256 differs); plan it as a new run"
            )
    _check_pipeline(record.id, inputs.get("pipeline"))
    params = {k: v for k, v in inputs.items() if k != "video_sha256"}
    return flows[record.flow](**params, run_id=record.id)


def _check_pipeline(run_id: str, pipeline: Any) -> None:
    """Flows record a pipeline file by its absolute path; a run recorded before that kept a relative one,
    which only the folder it ran in can find."""
    if not isinstance(pipeline, str) or Path(pipeline).is_absolute():
        return
    if Path(pipeline).suffix in (".yaml", ".yml") and not Path(pipeline).is_file():
        raise PipelineError(
            f"run {run_id}: its pipeline was recorded as the relative path {pipeline!r}, which is not "
            f"here ({Path.cwd()}); rerun it from the folder it ran in"
        )


def _flows() -> dict[str, Callable[..., dict[str, Any]]]:
    from flows.pipelines import assemble_flow, demo_flow, plan_flow

    return {"plan": plan_flow, "assemble": assemble_flow, "demo": demo_flow}
