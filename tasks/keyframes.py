"""Stages ``keyframes`` and ``evidence``: the frames that stand for the steps, and which part moved where."""

from __future__ import annotations

from schemas import KeyFrame, Transcript
from schemas.evidence import VisualEvidence
from tasks.conventions import stage_task


@stage_task("keyframes", code=("schemas", "perception"))
def keyframes_stage(
    video: str, video_sha256: str, transcript: Transcript | None = None, at: tuple[float, ...] = ()
) -> tuple[KeyFrame, ...]:
    """Automatic + narration-aligned key frames, or the manual times (``at``, else a sidecar YAML next to the video)."""
    from frontend.keyframes import load_sidecar, select_keyframes, sidecar_path
    from frontend.transcribe import stderr_progress

    manual: list[float] | None = list(at) if at else None
    if manual is None:
        sidecar = sidecar_path(video)
        manual = load_sidecar(sidecar) if sidecar is not None else None
    frames = select_keyframes(video, transcript=transcript, manual=manual, progress=stderr_progress("keyframes"))
    return tuple(frames)


@stage_task("evidence", code=("schemas", "specs", "perception", "sim", "planning"))
def evidence_stage(
    video: str, video_sha256: str, scene: str = "gearset", keyframes: tuple[KeyFrame, ...] = ()
) -> VisualEvidence:
    """Which part moved where, seen from the demonstrator camera of the scene (empty when nothing can be told)."""
    from evidence.visual import visual_evidence
    from specs import load_scene

    return visual_evidence(video, load_scene(scene), keyframes=keyframes)
