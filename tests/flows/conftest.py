"""Shared fixtures for the flow tests: one short narrated demonstration video per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas import Subtask


@pytest.fixture(scope="session")
def demo_video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-step demonstration (piper narration, hand motion, H.264 + AAC), small and low frame rate."""
    from demo.audio import synthesize_narration
    from demo.render import DemoOptions, render_demo
    from specs import load_scene

    scene = load_scene()
    steps = (
        Subtask(skill="insert", part="gear1", target="shaft1"),
        Subtask(skill="insert", part="gear3", target="shaft3"),
    )
    texts = ("First put the large gear on the left shaft.", "Then the small gear goes onto the right shaft.")
    narration = synthesize_narration(steps, texts, scene, narration_id="flowdemo")
    out = tmp_path_factory.mktemp("demo") / "flowdemo.mp4"
    render_demo(narration, out, scene=scene, source="piper", options=DemoOptions(fps=8, width=320, height=240))
    return out


DEMO_STEPS = (("insert", "gear1", "shaft1"), ("insert", "gear3", "shaft3"))
