"""Visual evidence from a demonstration video: which part moved, where it came to rest, and when.

Method (analysis by synthesis, from prior knowledge only: the scene spec and the demo camera):

1. Decode the video, downscale each frame to a working grid (≤ 320 px wide) and find *still runs*:
   stretches where consecutive frames barely differ. Between steps the scene is still and the hand
   is out of view, so each still run shows one arrangement of the parts.
2. Keep a belief of where every part rests (ω_0 from the scene spec). For each still run, render with
   MuJoCo from the demo camera every hypothesis "part p went to site L" (sites: the shafts and the
   base plate; a gear stacked on the site's axis, a plate settled by physics) and "nothing moved", and
   keep the hypothesis whose render is closest to the observed frame. A run no hypothesis explains
   better than "nothing moved" adds no movement; a run whose best render still misfits (the hand in
   view during a pause) is skipped; when no site fits, the part may have been put down elsewhere:
   the region the render misses is ray-cast onto the table (target None).
3. Name the target from the site: among the parts already stacked there, the shaft and the plate, the
   first one the scene's constraints let this part go onto (``can_engage_with`` / ``can_insert_to`` /
   ``can_place_on``). Confidence comes from the margins between the best hypothesis and the best one
   with another part, or the same part at another site, and from how well the best one fits.

Nothing here reads the video's ground-truth sidecar or the narration.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from evidence.errors import EvidenceError
from evidence.render import PartPose, State, StateRenderer, initial_state
from evidence.search import (
    Hypothesis,
    Registration,
    SettleCache,
    Site,
    best_step,
    confidence,
    free_placement,
    image_error,
    name_target,
    register,
    sites,
)
from schemas.evidence import Movement, VisualEvidence
from schemas.media import KeyFrame
from schemas.scene import Scene

WORK_WIDTH = 320
"""Frames wider than this are downscaled to it (aspect kept) before any comparison."""
MOTION_WIDTH = 80
"""Width of the tiny grey frames used to tell still from moving."""
STILL_THRESHOLD = 12.0
"""A pair of tiny frames whose largest grey difference is below this is 'still' (0–255 scale)."""
MIN_EXPLAINED = 0.3
"""Smallest share of the observed change (where the two renders differ) a move must explain to count."""
FIT_TOLERANCE = 0.2
"""A still run shows a settled arrangement only if its best render error is within this fraction of the error
of the first still run against ω_0 (a pause with the hand in view fits no arrangement that well)."""
FREE_TRIES = 2
"""When no site explains a still run, this many of the likeliest parts are tried as put down elsewhere."""
FIT_SLACK = 0.1
"""…plus this much (0–255 scale), for videos that match their renders almost exactly."""
MIN_STILL_S = 0.3
LONG_STILL_S = 1.0
"""A still run this long is no pause mid-motion: if no single move fits it, two moves are tried."""
BASELINE_RUNS = 3
"""The first arrangement is looked for among this many first still runs (a video may start mid-motion)."""
"""Still runs shorter than this are ignored (pauses mid-motion), unless the video is too slow to show one."""

__all__ = ["EvidenceError", "StillRun", "keyframe_runs", "movements_from_runs", "still_runs", "visual_evidence"]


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


def _ranked(
    scene: Scene,
    state: State,
    run: StillRun,
    renderer: StateRenderer,
    site_list: Sequence[Site],
    cache: SettleCache,
    limit: float,
) -> list[Hypothesis]:
    """Single-move hypotheses for a run, best first; when no site fits, the likeliest parts put down elsewhere."""
    ranked = best_step(scene, state, run.image, renderer, site_list, cache)
    if ranked[0].error > limit:
        tried = list(dict.fromkeys(h.part for h in ranked if h.part is not None))[:FREE_TRIES]
        free = [f for p in tried if (f := free_placement(scene, state, p, run.image, renderer)) is not None]
        ranked = sorted([*free, *ranked], key=lambda h: h.error)
    return ranked


def movements_from_runs(
    runs: Sequence[StillRun],
    scene: Scene,
    renderer: StateRenderer,
    *,
    min_explained: float = MIN_EXPLAINED,
    min_still_s: float = MIN_STILL_S,
    calibrate: bool = True,
) -> tuple[Movement, ...]:
    """Follow the arrangement of the parts from still run to still run; one movement per change (two when a
    long still run fits no single move: two steps with no pause between them).

    The best fitting of the first :data:`BASELINE_RUNS` runs is taken to show ω_0. With ``calibrate``, a shift
    and a colour gain fitted on it against the render of ω_0 (:func:`register`) are applied to every run (a
    camera a few pixels off its calibration, other exposure); its remaining error sets the fit floor.
    """
    if not runs:
        return ()
    frame_s = min((r.end_s - r.start_s) / (r.n_frames - 1) for r in runs) if any(r.n_frames > 1 for r in runs) else 0
    min_span = max(0.99 * frame_s, min_still_s - 2.0 * frame_s)
    state: dict[str, PartPose] = initial_state(scene)
    site_list = sites(scene)
    cache: SettleCache = {}
    start = renderer.render(state)
    errors = [image_error(start, r.image) for r in runs[:BASELINE_RUNS]]
    base = int(np.argmin(errors))
    registration = register(start, runs[base].image) if calibrate else Registration()
    runs = [replace(r, image=registration.apply(r.image)) for r in runs]
    floor = image_error(start, runs[base].image)
    since = runs[base].end_s
    seen = grey_small(runs[base].image.astype(np.uint8))
    out: list[Movement] = []
    for run in runs[base + 1 :]:
        if run.n_frames > 1 and run.end_s - run.start_s < min_span:
            continue  # a pause mid-motion (a key frame, one frame, was chosen as still already)
        small = grey_small(run.image.astype(np.uint8))
        if float(np.abs(small - seen).max()) < STILL_THRESHOLD:
            since = run.end_s  # the same arrangement as the last settled one
            continue
        limit = floor * (1.0 + FIT_TOLERANCE) + FIT_SLACK
        ranked = _ranked(scene, state, run, renderer, site_list, cache, limit)
        steps = [(ranked, state)]
        first = ranked[0]
        if first.error > limit and first.part and first.pose and run.end_s - run.start_s >= LONG_STILL_S:
            after = {**state, first.part: first.pose}  # a long still no single move explains: a second move?
            steps.append((_ranked(scene, after, run, renderer, site_list, cache, limit), after))
        best = steps[-1][0][0]
        if best.error > limit:
            continue  # the hand is in view, or something this model cannot explain: not a settled arrangement
        if best.part is None or best.pose is None:
            since, seen = run.end_s, small
            continue
        moves = []
        for ranked_i, state_i in steps:
            h = ranked_i[0]
            if h.part is None or h.pose is None:
                continue
            conf = confidence(ranked_i, state_i, run.image, renderer) if len(steps) == 1 else 0.5
            target: str | None = None
            if h.site is not None:
                target, admissible = name_target(scene, h.part, h.site, state_i)
                conf *= 1.0 if admissible else 0.5
            moves.append((h, target, conf))
        if len(steps) == 1 and moves[0][2] < min_explained:
            since, seen = run.end_s, small  # no clear winner over "nothing moved" or a rival: noise, not a step
            continue
        for h, target, conf in moves:
            assert h.part is not None and h.pose is not None
            out.append(
                Movement(
                    start_s=round(since, 3),
                    end_s=round(run.start_s, 3),
                    part=h.part,
                    target=target,
                    confidence=round(conf, 3),
                )
            )
            state[h.part] = h.pose
        floor = min(floor, best.error)
        since, seen = run.end_s, small
    return tuple(out)


def visual_evidence(
    video: Path | str, scene: Scene, *, keyframes: Sequence[KeyFrame] = (), camera: str = "demo"
) -> VisualEvidence:
    """Which part moved where, and when, in a demonstration video seen from ``camera``.

    Uses only the frames and prior knowledge (the scene spec and the camera of the gearset world).
    ``keyframes`` with images are used when the video has no still stretch of its own (each key frame
    then stands for one arrangement of the parts). Raises :class:`EvidenceError` for an unreadable video.
    """
    path = Path(video)
    if not path.is_file():
        raise EvidenceError(f"video {str(path)!r} does not exist")
    runs = still_runs(decode_frames(path))
    if len(runs) < 2 and keyframes:
        runs = keyframe_runs(keyframes)
    if not runs:
        return VisualEvidence(source=f"video:{path.name}")
    h, w = runs[0].image.shape[:2]
    with StateRenderer(scene, w, h, camera) as renderer:
        moves = movements_from_runs(runs, scene, renderer)
    return VisualEvidence(movements=moves, source=f"video:{path.name}")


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
