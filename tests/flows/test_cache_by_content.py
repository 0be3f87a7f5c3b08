"""A stage's cache key is the video's content, not its path: the same video kept elsewhere (another host's
folder, a renamed file) finds its stages cached."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from flows.pipelines import plan_flow

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


def test_the_same_video_at_another_path_finds_its_stages_cached(demo_video: Path, tmp_path: Path) -> None:
    here, there = tmp_path / "host_a" / "clip.mp4", tmp_path / "host_b" / "inbox" / "renamed.mp4"
    for path in (here, there):
        path.parent.mkdir(parents=True)
        shutil.copy(demo_video, path)
    first = plan_flow(str(here), review="auto")
    again = plan_flow(str(there), review="auto")
    assert first["run_id"] != again["run_id"]
    for stage in ("transcribe", "keyframes", "evidence", "interpret", "synthesize"):
        assert again["stages"][stage] == "Cached", (stage, again["stages"])
    assert again["plan"] == first["plan"]
