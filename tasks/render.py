"""Stage ``render``: steps + English sentences → a narrated demonstration video (piper speech, a hand, no robot)."""

from __future__ import annotations

from pathlib import Path

from demo.values import DemoTruth
from schemas import Subtask
from tasks.conventions import stage_task
from tasks.spec_contents import Shipped


@stage_task("render", reads=(Shipped("scenes"),))
def render_stage(out: str, steps: tuple[Subtask, ...], sentences: tuple[str, ...], fps: int = 24) -> DemoTruth:
    """Synthesize the narration offline and render the demonstration to ``out`` (MP4 + ground-truth sidecar)."""
    from demo.audio import synthesize_narration
    from demo.render import DemoOptions, render_demo
    from specs import load_scene

    scene = load_scene()
    narration = synthesize_narration(steps, sentences, scene, narration_id=Path(out).stem)
    return render_demo(narration, Path(out), scene=scene, source="piper", options=DemoOptions(fps=fps))


@stage_task("render-item", reads=(Shipped("scenes"),))
def render_item(truth_yaml: str, content_sha256: str, fps: int = 12, camera: str = "demo") -> str:
    """Render a WAV-only narration into a narrated demonstration video from ``camera`` (cached by content and
    camera)."""
    from demo.audio import load_narration
    from demo.render import DemoOptions, render_demo
    from specs import load_scene
    from storage.paths import cache_dir

    scene = load_scene()
    suffix = "" if camera == "demo" else f"-{camera}"
    out = cache_dir("eval-videos") / f"{content_sha256[:16]}{suffix}.mp4"
    if not out.is_file():
        options = DemoOptions(fps=fps, camera=camera)
        render_demo(load_narration(truth_yaml, scene), out, scene=scene, source=truth_yaml, options=options)
    return str(out)
