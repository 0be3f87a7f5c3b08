"""Energy-based speech regions: where the audio is louder than its noise floor, in seconds.

Used to reject silent audio before the recogniser runs, to cut the narration into utterances at its
pauses, and to snap segment starts to the real speech onset (Whisper's own times drift by a few
hundred milliseconds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FRAME_S = 0.01
SILENCE_DBFS = -50.0
"""Audio whose loudest 10 ms frame stays below this level is silence."""


@dataclass(frozen=True)
class Region:
    """A stretch of audio with speech, ``[start, end)`` in seconds."""

    start: float
    end: float


def frame_db(audio: npt.NDArray[np.float32], sample_rate: int = 16000) -> npt.NDArray[np.float64]:
    """RMS level in dBFS of consecutive 10 ms frames."""
    hop = max(1, round(FRAME_S * sample_rate))
    n = len(audio) // hop
    if n == 0:
        return np.zeros(0)
    frames = audio[: n * hop].astype(np.float64).reshape(n, hop)
    rms = np.sqrt(np.mean(frames * frames, axis=1))
    return np.asarray(20.0 * np.log10(np.maximum(rms, 1e-10)))


def is_silent(audio: npt.NDArray[np.float32], sample_rate: int = 16000) -> bool:
    """True when no 10 ms frame reaches :data:`SILENCE_DBFS` (or there is no audio)."""
    levels = frame_db(audio, sample_rate)
    return levels.size == 0 or float(levels.max()) < SILENCE_DBFS


def speech_regions(
    audio: npt.NDArray[np.float32],
    sample_rate: int = 16000,
    *,
    min_gap_s: float = 0.45,
    min_speech_s: float = 0.12,
    margin_db: float = 25.0,
) -> list[Region]:
    """Regions louder than the noise floor + ``margin_db`` (≤ 35 dB under the peak); pauses < ``min_gap_s`` join."""
    levels = frame_db(audio, sample_rate)
    if levels.size == 0 or float(levels.max()) < SILENCE_DBFS:
        return []
    floor = float(np.percentile(levels, 10))
    peak = float(np.percentile(levels, 99))
    threshold = max(min(floor + margin_db, peak - 20.0), SILENCE_DBFS, peak - 35.0)
    active = levels > threshold
    regions: list[list[int]] = []
    start: int | None = None
    for i, on in enumerate(active):
        if on and start is None:
            start = i
        elif not on and start is not None:
            regions.append([start, i])
            start = None
    if start is not None:
        regions.append([start, len(active)])
    gap = round(min_gap_s / FRAME_S)
    merged: list[list[int]] = []
    for region in regions:
        if merged and region[0] - merged[-1][1] < gap:
            merged[-1][1] = region[1]
        else:
            merged.append(region)
    shortest = round(min_speech_s / FRAME_S)
    return [Region(a * FRAME_S, b * FRAME_S) for a, b in merged if b - a >= shortest]
