"""Contact sheets: frames of a video at chosen times, tiled into one PNG with their time stamps."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from demo.values import DemoError, DemoTruth


def read_frames(video: Path, times: Sequence[float]) -> list[np.ndarray]:
    """RGB frames of ``video`` nearest to each time in ``times`` (s), decoded with PyAV in one pass."""
    import av

    wanted = sorted(range(len(times)), key=lambda i: times[i])
    out: list[np.ndarray | None] = [None] * len(times)
    try:
        with av.open(str(video)) as container:
            stream = container.streams.video[0]
            half_frame = 0.5 / float(stream.average_rate or 24)
            k = 0
            last = None
            for frame in container.decode(stream):
                t = frame.time if frame.time is not None else 0.0
                last = frame
                while k < len(wanted) and t + half_frame >= times[wanted[k]]:
                    out[wanted[k]] = frame.to_ndarray(format="rgb24")
                    k += 1
                if k == len(wanted):
                    break
            while k < len(wanted) and last is not None:
                out[wanted[k]] = last.to_ndarray(format="rgb24")
                k += 1
    except (OSError, av.error.FFmpegError) as exc:
        raise DemoError(f"cannot read video {str(video)!r}: {exc}") from None
    if any(f is None for f in out):
        raise DemoError(f"video {str(video)!r} has no frames")
    return [f for f in out if f is not None]


def contact_sheet(video: Path, times: Sequence[float], out: Path, *, columns: int = 4, scale: float = 0.5) -> Path:
    """Write a PNG of the frames at ``times`` in a grid (``columns`` wide), each labelled with its time."""
    import cv2

    frames = read_frames(video, times)
    tiles = []
    for frame, t in zip(frames, times, strict=True):
        tile = cv2.resize(frame, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        label = f"{t:5.2f} s"
        cv2.putText(tile, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(tile, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
        tiles.append(tile)
    rows = math.ceil(len(tiles) / columns)
    h, w = tiles[0].shape[:2]
    sheet = np.full((rows * h, columns * w, 3), 255, np.uint8)
    for i, tile in enumerate(tiles):
        r, c = divmod(i, columns)
        sheet[r * h : (r + 1) * h, c * w : (c + 1) * w] = tile
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR)):
        raise DemoError(f"cannot write contact sheet {str(out)!r}")
    return out


def sheet_times(truth: DemoTruth) -> list[float]:
    """Contact-sheet times for a demonstration: the start, three moments of each step's motion, the end."""
    times = [0.0]
    for st in truth.step_timings:
        span = st.settled_s - st.start_s
        times += [st.start_s + f * span for f in (0.3, 0.6, 0.9)]
    times.append(max(0.0, truth.duration_s - 0.1))
    return times
