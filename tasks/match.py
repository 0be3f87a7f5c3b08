"""Stage ``match``: the cell's camera view → numbered masks → object names (learned, descriptor, VLM, manual).

The view is the execution cell at its start (the scene spec's layout, seen by the RGB-D camera with its
noise), so the names found here seed the tracker that keeps them during execution.
"""

from __future__ import annotations

from schemas import DetectionEdit, MatchOutcome
from tasks.conventions import stage_task
from tasks.spec_contents import Prompts


@stage_task("match", reads=(Prompts("matcher", offline=("learned", "descriptor", "manual")),))
def match_stage(
    scene: str = "gearset",
    matcher: str = "learned",
    constraints: tuple[tuple[int, str], ...] = (),
    seed: int = 0,
    model: str | None = None,
    edits: tuple[DetectionEdit, ...] = (),
) -> MatchOutcome:
    """Detect the parts in the cell's first camera frame and name them.

    ``edits``: a reviewer's fixes of the detection (add, merge, split), applied first; ``constraints``:
    reviewer pairs kept fixed (a name an edit gave its new mask joins them).
    """
    import os

    import numpy as np

    os.environ.setdefault("MUJOCO_GL", "egl")
    from matching.detect import detect
    from matching.edits import apply_feedback
    from matching.feedback import MatchFeedback
    from matching.layouts import TrialWorld
    from matching.registry import make_matcher
    from matching.summary import annotated_png, match_summary_markdown
    from specs import load_scene

    scn = load_scene(scene)
    world = TrialWorld(scn)
    try:
        world.world.reset()
        capture = world.shoot(np.random.default_rng(seed))
    finally:
        world.close()
    asked = MatchFeedback(pairs=constraints, edits=edits)
    detection, fixed = apply_feedback(detect(capture.rgb, capture.depth, capture.camera, scn), asked, scn)
    result = make_matcher(matcher, scn, model=model).match(detection, scn, fixed)
    where = {m.number: tuple(float(v) for v in np.median(m.points, axis=0)) for m in detection.masks}
    located = result.model_copy(
        update={"pairs": tuple(p.model_copy(update={"position": where.get(p.mask)}) for p in result.pairs)}
    )
    return MatchOutcome(
        result=located,
        annotated_png=annotated_png(located, detection),
        summary_markdown=match_summary_markdown(located, detection),
    )
