"""Shared fixtures for the flow tests: one short narrated demonstration video per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas import Subtask


@pytest.fixture(scope="session")
def demo_video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-step demonstration (piper narration, hand motion, H.264 + AAC), small and low frame rate."""
    from demo.copies import short_demo

    steps = tuple(Subtask(skill=s, part=p, target=t) for s, p, t in DEMO_STEPS)
    texts = ("First put the large gear on the left shaft.", "Then the small gear goes onto the right shaft.")
    return short_demo(tmp_path_factory.mktemp("demo") / "flowdemo.mp4", steps, texts)


DEMO_STEPS = (("insert", "gear1", "shaft1"), ("insert", "gear3", "shaft3"))
