"""The plan flow reads the video for visual evidence while it transcribes the narration; a video with no still
stretch of its own is read again once its key frames are known, as before the two ran side by side."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest

from evidence.visual import KEYFRAMES_NEEDED, visual_evidence
from flows.pipelines import plan_flow
from schemas import KeyFrame
from schemas.evidence import VisualEvidence
from schemas.scene import Scene
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


def _never_still(out: Path, narration_wav: Path, fps: int = 4) -> Path:
    """Noise frames throughout (no two alike: no still stretch), with ``narration_wav`` as the sound track."""
    from frontend.media_writer import write_video

    with wave.open(str(narration_wav)) as f:
        rate = f.getframerate()
        audio = np.frombuffer(f.readframes(f.getnframes()), np.int16).astype(np.float32) / 32768.0
    rng = np.random.default_rng(5)
    frames = [rng.integers(0, 255, (48, 64, 3), dtype=np.uint8) for _ in range(int(len(audio) / rate * fps))]
    return write_video(out, frames, fps=fps, audio=audio, sample_rate=rate)


def test_a_video_without_still_stretches_is_read_from_its_key_frames(
    shared_dir: Path, scene: Scene, tmp_path: Path
) -> None:
    video = _never_still(tmp_path / "noise.mp4", shared_dir / "narrations" / "demo_05.wav")
    assert visual_evidence(video, scene, keyframes=None).reason == KEYFRAMES_NEEDED
    result = plan_flow(str(video))
    assert list(result["stages"])[:3] == ["transcribe", "keyframes", "evidence"]
    with Store() as store:
        found = VisualEvidence.model_validate(store.artifact(result["run_id"], "evidence", "evidence").json())
        frames = [KeyFrame.model_validate(k) for k in store.artifact(result["run_id"], "keyframes", "keyframes").json()]
        images = [store.artifact(result["run_id"], "keyframes", f"frame_{i:03d}").blob for i in range(len(frames))]
    keyframes = tuple(k.model_copy(update={"png": png}) for k, png in zip(frames, images, strict=True))
    assert found.reason != KEYFRAMES_NEEDED
    assert found == visual_evidence(video, scene, keyframes=keyframes)  # what the flow found before the change
