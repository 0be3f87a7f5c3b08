"""Footage that is no gearset: coloured discs moving over a blocky noise background, still between moves."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np


def shapes_footage(out: Path, narration_wav: Path, *, fps: int = 8, size: tuple[int, int] = (320, 240)) -> Path:
    """Write ``out`` (H.264 + AAC): six discs move for 1.2 s of every 3 s and rest otherwise (so the video has
    still stretches to read, like a demonstration), with ``narration_wav`` as the sound track."""
    from frontend.media_writer import write_video

    with wave.open(str(narration_wav)) as f:
        rate = f.getframerate()
        audio = np.frombuffer(f.readframes(f.getnframes()), np.int16).astype(np.float32) / 32768.0
    rng = np.random.default_rng(7)
    w, h = size
    background = rng.integers(40, 200, size=(h // 8, w // 8, 3)).astype(np.uint8).repeat(8, 0).repeat(8, 1)
    discs = [[rng.uniform(0, w), rng.uniform(0, h), rng.uniform(10, 40), rng.integers(0, 255, 3)] for _ in range(6)]
    speeds = [(rng.uniform(-40, 40), rng.uniform(-30, 30)) for _ in discs]
    yy, xx = np.ogrid[:h, :w]
    frames = []
    for i in range(int(len(audio) / rate * fps)):
        image = background.copy()
        moving = (i / fps) % 3.0 < 1.2
        for disc, (vx, vy) in zip(discs, speeds, strict=True):
            if moving:
                disc[0], disc[1] = (disc[0] + vx / fps) % w, (disc[1] + vy / fps) % h
            image[(xx - disc[0]) ** 2 + (yy - disc[1]) ** 2 < disc[2] ** 2] = disc[3]
        frames.append(image)
    return write_video(out, frames, fps=fps, audio=audio, sample_rate=rate)
