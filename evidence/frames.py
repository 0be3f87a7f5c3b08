"""Frames of a demonstration video for visual evidence: decoded onto a working grid, and the still stretches.

Between steps the scene is still and the hand is out of view, so each *still run* (consecutive frames that
barely differ) shows one arrangement of the parts. Key frames stand in for them when a video has none.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from evidence.errors import EvidenceError
from schemas.media import KeyFrame

WORK_WIDTH = 320
"""Frames wider than this are downscaled to it (aspect kept) before any comparison."""
MOTION_WIDTH = 80
"""Width of the tiny grey frames used to tell still from moving."""
STILL_THRESHOLD = 12.0
"""A pair of tiny frames whose largest grey difference is below this is 'still' (0–255 scale)."""


@dataclass(frozen=True)
class StillRun:
    """Frames ``start_s``..``end_s`` that barely differ; ``image`` is their mean on the working grid (float32)."""

    start_s: float
    end_s: float
    image: NDArray[np.float32]
    n_frames: int


def grey_small(rgb: NDArray[np.uint8], width: int = MOTION_WIDTH) -> NDArray[np.float32]:
    """A tiny blurred grey copy of a frame for motion tests."""
    import cv2

    h, w = rgb.shape[:2]
    small = cv2.resize(rgb, (width, max(1, round(h * width / w))), interpolation=cv2.INTER_AREA)
    grey = cv2.cvtColor(small, cv2.COLOR_RGB2GRAY).astype(np.float32)
    return np.asarray(cv2.GaussianBlur(grey, (3, 3), 0), dtype=np.float32)


def to_work(rgb: NDArray[np.uint8], width: int = WORK_WIDTH) -> NDArray[np.uint8]:
    """The frame on the working grid (downscaled with area averaging when wider than ``width``)."""
    import cv2

    h, w = rgb.shape[:2]
    if w <= width:
        return rgb
    return np.asarray(cv2.resize(rgb, (width, round(h * width / w)), interpolation=cv2.INTER_AREA), dtype=np.uint8)


def still_runs(
    frames: Iterable[tuple[float, NDArray[np.uint8]]], threshold: float = STILL_THRESHOLD
) -> tuple[StillRun, ...]:
    """Stretches of consecutive frames whose tiny grey copies differ by less than ``threshold`` anywhere.

    ``frames`` yields (time s, RGB on the working grid). A run holds at least two frames.
    """
    runs: list[StillRun] = []
    prev: tuple[float, NDArray[np.uint8], NDArray[np.float32]] | None = None
    acc: NDArray[np.float32] | None = None
    start = last = 0.0
    n = 0

    def close() -> None:
        if acc is not None and n >= 2:
            runs.append(StillRun(start, last, (acc / n).astype(np.float32), n))

    for t, img in frames:
        small = grey_small(img)
        if prev is not None and float(np.abs(small - prev[2]).max()) < threshold:
            if acc is None:
                acc, start, n = prev[1].astype(np.float32), prev[0], 1
            acc += img
            n += 1
            last = t
        else:
            close()
            acc, n = None, 0
        prev = (t, img, small)
    close()
    return tuple(runs)


def decode_frames(video: Path, width: int = WORK_WIDTH) -> Iterator[tuple[float, NDArray[np.uint8]]]:
    """(time s, RGB on the working grid) for every frame of ``video``."""
    import av

    try:
        container = av.open(str(video))
    except (OSError, av.error.FFmpegError) as exc:
        raise EvidenceError(f"cannot open video {str(video)!r}: {exc}") from None
    with container:
        if not container.streams.video:
            raise EvidenceError(f"{str(video)!r} has no video stream")
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        try:
            for frame in container.decode(stream):
                if frame.width > width:  # downscale in swscale (area averaging): half the cost of numpy + OpenCV
                    h = round(frame.height * width / frame.width)
                    nd = frame.to_ndarray(width=width, height=h, format="rgb24", interpolation="AREA")
                else:
                    nd = frame.to_ndarray(format="rgb24")
                rgb = np.asarray(nd, dtype=np.uint8)
                yield float(frame.time or 0.0), rgb
        except av.error.FFmpegError as exc:
            raise EvidenceError(f"cannot decode video {str(video)!r}: {exc}") from None


def keyframe_runs(keyframes: Sequence[KeyFrame]) -> tuple[StillRun, ...]:
    """Key frames with images as one-frame still runs, in time order."""
    import cv2

    out = []
    for k in sorted(keyframes, key=lambda k: k.time_s):
        if not k.png:
            continue
        bgr = cv2.imdecode(np.frombuffer(k.png, np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise EvidenceError(f"key frame {k.index} at {k.time_s} s holds no decodable PNG")
        rgb = to_work(np.ascontiguousarray(bgr[:, :, ::-1]))
        out.append(StillRun(k.time_s, k.time_s, rgb.astype(np.float32), 1))
    return tuple(out)
