"""Key frames: the frames where the scene has settled after a change, merged with narration-aligned frames.

Automatic selection streams the video once. Each frame is scaled down to grey (``scale_width`` px wide),
blurred (sensor noise) and has its mean removed (a global brightness change — a flash, auto exposure —
cancels). A frame is *moving* when more than ``motion_threshold`` of its pixels differ from the previous
frame; when the scene stays still for ``settle_s`` it has *settled*, and the first still frame becomes a
key frame if it differs from the last key frame by more than ``change_threshold`` of its pixels. A
flash that comes and goes settles back to the same picture, so it is no change.

Narration-aligned frames are the frames at the ends of the transcript's segments (the narrator has just
said what was done). Manual times (``--at`` or a sidecar YAML next to the video) replace both.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from frontend.errors import KeyFrameSpecError
from frontend.media import ProgressFn, iter_video_frames
from schemas.media import KeyFrame, Transcript

Source = Literal["auto", "narration", "manual"]
SIDECAR_SUFFIX = ".keyframes.yaml"


@dataclass(frozen=True)
class KeyFrameOptions:
    """Tuning of the automatic selection (defaults work for 480p–1080p at 24–60 fps)."""

    scale_width: int = 160
    blur_px: int = 5
    pixel_threshold: float = 20.0
    motion_threshold: float = 0.004
    change_threshold: float = 0.002
    settle_s: float = 0.4
    merge_window_s: float = 0.75
    include_first: bool = True
    images: bool = True


@dataclass
class _Pending:
    """A frame whose image is kept until it is known whether it becomes a key frame."""

    index: int
    time_s: float
    frame: Any
    small: npt.NDArray[np.float32]


def _luma(frame: Any) -> npt.NDArray[np.uint8]:
    """The frame's grey image: the Y plane itself for YUV frames (no conversion), else a grey conversion."""
    name = str(frame.format.name)
    if name.startswith(("yuv", "yuvj", "nv")) and "p10" not in name and "p12" not in name:
        plane = frame.planes[0]
        rows = np.frombuffer(plane, dtype=np.uint8).reshape(plane.height, plane.line_size)
        return rows[:, : plane.width]
    return np.asarray(frame.to_ndarray(format="gray"), dtype=np.uint8)


def _small(frame: Any, width: int, blur: int) -> npt.NDArray[np.float32]:
    """Grey, about ``width`` px wide (every n-th pixel: the blur removes the aliasing), blurred, mean removed."""
    import cv2

    luma = _luma(frame)
    step = max(1, luma.shape[1] // width)
    grey = np.ascontiguousarray(luma[::step, ::step], dtype=np.float32)
    if blur > 1:
        grey = np.asarray(cv2.GaussianBlur(grey, (blur | 1, blur | 1), 0), dtype=np.float32)
    return np.asarray(grey - grey.mean(), dtype=np.float32)


def _changed(a: npt.NDArray[np.float32], b: npt.NDArray[np.float32], threshold: float) -> float:
    return float(np.count_nonzero(np.abs(a - b) > threshold)) / a.size


def _png(frame: Any) -> bytes:
    import cv2

    params = [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_NONE]  # fast
    ok, data = cv2.imencode(".png", frame.to_ndarray(format="bgr24"), params)
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 BGR image
        raise KeyFrameSpecError("could not encode a key frame as PNG")
    return bytes(data.tobytes())


def select_keyframes(
    path: Path | str,
    *,
    transcript: Transcript | None = None,
    manual: Sequence[float] | None = None,
    options: KeyFrameOptions = KeyFrameOptions(),
    progress: ProgressFn | None = None,
) -> list[KeyFrame]:
    """Key frames of a video, in time order.

    With ``manual`` times (seconds) only those frames are returned (``source="manual"``). Otherwise the
    automatic frames (``"auto"``) are merged with one frame at the end of every transcript segment
    (``"narration"``) unless an automatic frame lies within ``merge_window_s`` of it.
    """
    targets: list[tuple[float, Source]] = []
    if manual is not None:
        targets = [(float(t), "manual") for t in manual]
    elif transcript is not None:
        targets = [(s.end, "narration") for s in transcript.segments]
    targets.sort()
    auto = manual is None
    found: list[tuple[KeyFrame, Any]] = []
    reference: npt.NDArray[np.float32] | None = None
    previous_small: npt.NDArray[np.float32] | None = None
    previous: tuple[int, float, Any] | None = None
    pending: _Pending | None = None
    settled = False
    target_i = 0
    last_time = 0.0
    for index, t, frame in iter_video_frames(path, progress=progress):
        last_time = t
        while target_i < len(targets) and t >= targets[target_i][0]:
            goal, source = targets[target_i]
            pick = previous if previous is not None and goal - previous[1] < t - goal else (index, t, frame)
            found.append((KeyFrame(index=pick[0], time_s=round(pick[1], 3), source=source), pick[2]))
            target_i += 1
        previous = (index, t, frame)
        if not auto:
            continue
        small = _small(frame, options.scale_width, options.blur_px)
        moving = previous_small is not None and (
            _changed(small, previous_small, options.pixel_threshold) > options.motion_threshold
            or (
                pending is not None
                and _changed(small, pending.small, options.pixel_threshold) > options.motion_threshold
            )
        )
        previous_small = small
        if moving or pending is None:  # the newest picture: if it stays, the scene settled here
            pending, settled = _Pending(index, t, frame, small), False
            continue
        if settled or t - pending.time_s < options.settle_s:
            continue
        settled = True
        score = 1.0 if reference is None else _changed(pending.small, reference, options.pixel_threshold)
        if (reference is None and options.include_first) or (
            reference is not None and score > options.change_threshold
        ):
            key = KeyFrame(index=pending.index, time_s=round(pending.time_s, 3), source="auto", score=round(score, 4))
            found.append((key, pending.frame))
        if reference is None or score > options.change_threshold:
            reference = pending.small
    if auto and pending is not None and not settled and reference is not None:  # the video ends on a new state
        score = _changed(pending.small, reference, options.pixel_threshold)
        if score > options.change_threshold and pending.index != (previous[0] if previous else -1):
            key = KeyFrame(index=pending.index, time_s=round(pending.time_s, 3), source="auto", score=round(score, 4))
            found.append((key, pending.frame))
    if manual is not None:
        late = [goal for goal, _ in targets[target_i:] if goal > last_time + 0.5]
        if late:
            raise KeyFrameSpecError(f"manual key-frame times {late} lie after the video's end ({last_time:.2f} s)")
        for _goal, source in targets[target_i:]:  # within half a second of the end: the last frame
            assert previous is not None
            found.append((KeyFrame(index=previous[0], time_s=round(previous[1], 3), source=source), previous[2]))
    elif previous is not None:
        found += [
            (KeyFrame(index=previous[0], time_s=round(previous[1], 3), source=source), previous[2])
            for _, source in targets[target_i:]
        ]
    return [
        key.model_copy(update={"png": _png(frame)}) if options.images else key for key, frame in _merge(found, options)
    ]


def _merge(found: Iterable[tuple[KeyFrame, Any]], options: KeyFrameOptions) -> list[tuple[KeyFrame, Any]]:
    """Time order, one key frame per video frame; a narration frame near an automatic one is dropped."""
    items = sorted(found, key=lambda item: (item[0].time_s, item[0].source != "auto"))
    autos = [key.time_s for key, _ in items if key.source == "auto"]
    kept: list[tuple[KeyFrame, Any]] = []
    seen: set[int] = set()
    for key, frame in items:
        if key.index in seen:
            continue
        if key.source == "narration" and any(abs(key.time_s - a) <= options.merge_window_s for a in autos):
            continue
        seen.add(key.index)
        kept.append((key, frame))
    return kept


def parse_times(values: Iterable[object], where: str = "--at") -> list[float]:
    """Seconds from numbers or ``"S"``, ``"M:SS(.s)"``, ``"H:MM:SS"`` strings; raise on anything else or < 0."""
    times: list[float] = []
    for value in values:
        try:
            if isinstance(value, bool):
                raise ValueError(value)
            if isinstance(value, int | float):
                seconds = float(value)
            else:
                seconds = 0.0
                for part in str(value).strip().split(":"):
                    seconds = seconds * 60 + float(part)
        except ValueError as exc:
            raise KeyFrameSpecError(
                f"{where}: {value!r} is not a time; use seconds (12.5) or minutes:seconds (1:02.5)"
            ) from exc
        if not np.isfinite(seconds) or seconds < 0:
            raise KeyFrameSpecError(f"{where}: {value!r} is not a time of the video (must be ≥ 0 s)")
        times.append(seconds)
    return sorted(set(times))


def parse_at(text: str) -> list[float]:
    """The ``--at T1,T2,…`` option's times."""
    parts = [p for p in text.split(",") if p.strip()]
    if not parts:
        raise KeyFrameSpecError(f"--at {text!r}: give comma-separated times, e.g. --at 3.5,1:02")
    return parse_times(parts)


def sidecar_path(video: Path | str) -> Path | None:
    """The manual key-frame file next to ``video`` (``clip.keyframes.yaml`` or ``clip.mp4.keyframes.yaml``)."""
    video = Path(video)
    for candidate in (video.with_suffix(SIDECAR_SUFFIX), video.with_name(video.name + SIDECAR_SUFFIX)):
        if candidate.is_file():
            return candidate
    return None


def load_sidecar(path: Path | str) -> list[float]:
    """Times from a sidecar YAML: a list of times, or a mapping with a ``keyframes:`` (or ``at:``) list."""
    import yaml

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise KeyFrameSpecError(f"{path}: cannot read the key-frame sidecar: {exc}") from exc
    if isinstance(data, dict):
        unknown = sorted(set(data) - {"keyframes", "at"})
        if unknown:
            raise KeyFrameSpecError(f"{path}: unknown keys {unknown}; valid: ['keyframes', 'at']")
        data = data.get("keyframes", data.get("at"))
    if not isinstance(data, list) or not data:
        raise KeyFrameSpecError(f"{path}: expected a non-empty list of times under 'keyframes:'")
    return parse_times(data, where=str(path))


def write_keyframes(keys: Sequence[KeyFrame], out_dir: Path | str) -> list[Path]:
    """Write each key frame's PNG and a ``keyframes.json`` index into ``out_dir``; all or nothing.

    The files are written into a temporary folder beside ``out_dir`` first and moved in only when all
    of them are complete, so an error leaves ``out_dir`` as it was.
    """
    import json
    import os
    import shutil
    import tempfile

    out = Path(out_dir)
    missing = [k.index for k in keys if k.png is None]
    if missing:
        raise KeyFrameSpecError(f"key frames {missing} carry no image; select them with images=True")
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        names: list[str] = []
        for n, key in enumerate(keys):
            name = f"keyframe_{n:02d}_{key.time_s:08.3f}s_{key.source}.png"
            (staging / name).write_bytes(key.png or b"")
            names.append(name)
        index = [{**key.model_dump(exclude={"png"}), "file": name} for key, name in zip(keys, names, strict=True)]
        (staging / "keyframes.json").write_text(json.dumps({"keyframes": index}, indent=2) + "\n", encoding="utf-8")
        if not out.exists():
            os.replace(staging, out)
        else:
            for name in [*names, "keyframes.json"]:
                os.replace(staging / name, out / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [out / name for name in names]
