"""Stage ``evidence``: which part moved where in the demonstration.

A module of its own (not beside ``keyframes``) because a stage's code key covers its whole module and
what that imports: here the simulator and the planner, which key frames do not need.
"""

from __future__ import annotations

from schemas import KeyFrame
from schemas.evidence import VisualEvidence
from tasks.conventions import stage_task


@stage_task("evidence", uncached=("video",))
def evidence_stage(
    video: str, video_sha256: str, scene: str | None = None, keyframes: tuple[KeyFrame, ...] = ()
) -> VisualEvidence:
    """Which part moved where, seen from the camera the video registers to among the scene's named cameras; when
    it registers to none (not this scene, or filmed from elsewhere) the evidence abstains (``used`` False, a
    reason, no movements)."""
    from evidence.visual import visual_evidence
    from specs import load_scene

    return visual_evidence(video, load_scene(scene), keyframes=keyframes)
