"""Write an MP4 (H.264 video + AAC narration) with PyAV, atomically: a temp file renamed at the end."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterable
from fractions import Fraction
from pathlib import Path

import numpy as np

from demo.values import DemoError

Progress = Callable[[int, int], None]
"""Called as ``progress(frames_done, frames_total)``."""

AUDIO_CHUNK = 4096


def write_mp4(
    path: Path,
    frames: Iterable[np.ndarray],
    *,
    n_frames: int,
    fps: int,
    audio: np.ndarray,
    sample_rate: int,
    progress: Progress | None = None,
    crf: int = 23,
) -> None:
    """Encode ``n_frames`` RGB uint8 frames (H×W×3) and mono float32 ``audio`` into ``path``.

    The streams are interleaved as they are written. Nothing appears at ``path`` unless the whole file
    was written: the MP4 is encoded into a temp file in the same folder and renamed.
    """
    import av

    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".mp4.part", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        with av.open(str(tmp), mode="w", format="mp4") as container:
            video = container.add_stream("libx264", rate=fps)
            video.pix_fmt = "yuv420p"
            video.options = {"crf": str(crf), "preset": "veryfast"}
            sound = container.add_stream("aac", rate=sample_rate, layout="mono")
            sound.bit_rate = 96_000
            samples = np.ascontiguousarray(audio, dtype=np.float32)
            audio_pos = 0
            done = 0
            for frame in frames:
                if done == 0:
                    video.height, video.width = int(frame.shape[0]), int(frame.shape[1])
                vf = av.VideoFrame.from_ndarray(np.ascontiguousarray(frame), format="rgb24")
                vf.pts = done
                vf.time_base = Fraction(1, fps)
                container.mux(video.encode(vf))
                done += 1
                # keep the audio up to the video time so the muxer interleaves in small steps
                audio_pos = _mux_audio(container, sound, samples, audio_pos, done / fps, sample_rate)
                if progress is not None:
                    progress(done, n_frames)
            if done != n_frames:
                raise DemoError(f"renderer produced {done} frames, expected {n_frames}")
            _mux_audio(container, sound, samples, audio_pos, float("inf"), sample_rate)
            container.mux(video.encode(None))
            container.mux(sound.encode(None))
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _mux_audio(container: object, sound: object, samples: np.ndarray, pos: int, until_s: float, rate: int) -> int:
    """Encode audio from sample ``pos`` up to time ``until_s``; returns the new position."""
    import av

    end = len(samples) if until_s == float("inf") else min(len(samples), int(until_s * rate))
    while pos < end:
        stop = min(end, pos + AUDIO_CHUNK)
        af = av.AudioFrame.from_ndarray(samples[None, pos:stop], format="fltp", layout="mono")
        af.sample_rate = rate
        af.pts = pos
        af.time_base = Fraction(1, rate)
        container.mux(sound.encode(af))  # type: ignore[attr-defined]
        pos = stop
    return pos
