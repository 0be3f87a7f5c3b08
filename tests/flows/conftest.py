"""Shared fixtures for the flow tests: one short narrated demonstration video per session."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def demo_video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-step demonstration (piper narration, hand motion, H.264 + AAC), small and low frame rate."""
    from demo.copies import short_demo

    return short_demo(tmp_path_factory.mktemp("demo") / "flowdemo.mp4")


DEMO_STEPS = (("insert", "gear1", "shaft1"), ("insert", "gear3", "shaft3"))
