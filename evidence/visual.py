"""Visual evidence from a demonstration video: which part moved, where it came to rest, and when — or, when the
video cannot be read that way, that it abstains and why.

Method (analysis by synthesis, from prior knowledge only: the scene spec and its named cameras):

1. Decode the video onto a working grid (≤ 320 px wide) and find *still runs* (:mod:`evidence.frames`): between
   steps the scene is still and the hand is out of view, so each still run shows one arrangement of the parts.
2. Register the camera (:mod:`evidence.camera`): render the initial arrangement ω_0 from each named camera, fit
   the best one's pose locally to the first settled frames on the scene's fixed objects. When no pose explains
   them well enough (the footage is not of this scene, or from a camera far from every known one), the evidence
   ABSTAINS: no movements, ``used`` False and a reason. Otherwise every render below is from the fitted camera.
3. Keep a belief of where every part rests (ω_0 from the scene spec). For each still run that differs from the
   last settled one by at least part of the smallest part's image (:func:`min_change_px`), render every
   hypothesis "part p went to site L" (sites from the fixed objects' features, :mod:`evidence.sites`: a hole over
   a peg, a pin in a hole, a part on a support face; a part that may tilt settled by physics) and "nothing
   moved", and keep the hypothesis whose render is closest to the observed
   frame. A run no hypothesis explains better than "nothing moved" adds no movement; a run whose best render
   still misfits (the hand in view during a pause) is skipped; when no site fits, the part may have been put
   down elsewhere: the region the render misses is ray-cast onto the table (target None).
4. Name the target from the site: among the parts already stacked there and the site's fixed objects, the first
   one the scene's constraints let this part go onto (``can_insert_to(separator, left_peg)``).
   Confidence comes from the margins between the best hypothesis and the best one with another part, or the
   same part at another site, and from how well the best one fits.

Nothing here reads the video's ground-truth sidecar or the narration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from evidence.camera import MAX_FIT_ERROR, CameraFit, register_camera
from evidence.errors import EvidenceError
from evidence.frames import STILL_THRESHOLD, StillRun, decode_frames, keyframe_runs, still_runs
from evidence.render import HIDDEN, PartPose, State, StateRenderer, initial_state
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
from schemas.evidence import CameraPose, Movement, VisualEvidence
from schemas.media import KeyFrame
from schemas.scene import Scene

MIN_EXPLAINED = 0.3
"""Smallest share of the observed change (where the two renders differ) a move must explain to count."""
FIT_TOLERANCE = 0.2
"""A still run shows a settled arrangement only if its best render error is within this fraction of the error
of the first still run against ω_0 (a pause with the hand in view fits no arrangement that well)."""
FIT_SLACK = 0.1
"""…plus this much (0–255 scale), for videos that match their renders almost exactly."""
FREE_TRIES = 2
"""When no site explains a still run, this many of the likeliest parts are tried as put down elsewhere."""
MIN_STILL_S = 0.3
"""Still runs shorter than this are ignored (pauses mid-motion), unless the video is too slow to show one."""
LONG_STILL_S = 1.0
"""A still run this long is no pause mid-motion: if no single move fits it, two moves are tried."""
BASELINE_RUNS = 3
"""The first arrangement is looked for among this many first still runs (a video may start mid-motion)."""
MIN_CHANGE_SHARE = 0.25
"""A still run shows a new arrangement when at least this share of the smallest part's image area changed
(:func:`min_change_px`); two still runs of one arrangement differ in no pixel by that much (video noise)."""
MIN_CHANGE_FLOOR_PX = 6
"""…and at least this many pixels, however small the parts look."""


def _grey(image: NDArray[np.float32]) -> NDArray[np.float32]:
    import cv2

    grey = np.clip(image, 0, 255) @ np.array([0.299, 0.587, 0.114], np.float32)
    return np.asarray(cv2.GaussianBlur(grey, (5, 5), 1.0), dtype=np.float32)


def changed_px(a: NDArray[np.float32], b: NDArray[np.float32]) -> int:
    """Pixels whose blurred grey level differs by more than :data:`STILL_THRESHOLD` between two frames."""
    return int((np.abs(_grey(a) - _grey(b)) > STILL_THRESHOLD).sum())


def min_change_px(scene: Scene, state: State, renderer: StateRenderer) -> int:
    """The fewest changed pixels that count as a new arrangement from the renderer's camera: a share of the image
    area of the smallest part in view (each part's area: where ω_0's render changes when it is hidden)."""
    start = renderer.render(state).astype(np.float32)
    areas = [changed_px(start, renderer.render({**state, p: HIDDEN}).astype(np.float32)) for p in state]
    seen = [a for a in areas if a > 0]
    return max(MIN_CHANGE_FLOOR_PX, round(MIN_CHANGE_SHARE * min(seen))) if seen else MIN_CHANGE_FLOOR_PX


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
    seen = runs[base].image
    least = min_change_px(scene, state, renderer)
    out: list[Movement] = []
    for run in runs[base + 1 :]:
        if run.n_frames > 1 and run.end_s - run.start_s < min_span:
            continue  # a pause mid-motion (a key frame, one frame, was chosen as still already)
        if changed_px(run.image, seen) < least:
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
            since, seen = run.end_s, run.image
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
            since, seen = run.end_s, run.image  # no clear winner over "nothing moved" or a rival: noise, not a step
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
        since, seen = run.end_s, run.image
    return tuple(out)


def visual_evidence(
    video: Path | str, scene: Scene, *, keyframes: Sequence[KeyFrame] = (), camera: str | None = None
) -> VisualEvidence:
    """Which part moved where, and when, in a demonstration video, or why the video cannot tell (abstains).

    Uses only the frames and prior knowledge (the scene spec and the named cameras of its world). The
    camera is registered among those cameras and refined near the best one; with ``camera``, that named camera
    is only checked, not searched for. ``keyframes`` with images are used when the video has no still stretch of
    its own (each key frame then stands for one arrangement of the parts). Raises :class:`EvidenceError` for an
    unreadable video or an unknown ``camera``.
    """
    path = Path(video)
    if not path.is_file():
        raise EvidenceError(f"video {str(path)!r} does not exist")
    source = f"video:{path.name}"
    runs = still_runs(decode_frames(path))
    if len(runs) < 2 and keyframes:
        runs = keyframe_runs(keyframes)
    if not runs:
        return VisualEvidence(source=source, used=False, reason="the footage holds no still stretch to read")
    h, w = runs[0].image.shape[:2]
    with StateRenderer(scene, w, h) as renderer:
        first = [r.image for r in runs[:BASELINE_RUNS]]
        fit = register_camera(renderer, scene, initial_state(scene), first, only=camera)
        if not fit.registered:
            why = (
                f"footage does not match the scene (fit error {fit.error:.2f} > {MAX_FIT_ERROR:.2f}; "
                f"nearest camera {fit.name!r})"
            )
            return _evidence(fit, source, used=False, reason=why)
        moves = movements_from_runs(runs, scene, renderer)
    return _evidence(fit, source, used=True, reason=_registered(fit), movements=moves)


def _evidence(
    fit: CameraFit, source: str, *, used: bool, reason: str, movements: tuple[Movement, ...] = ()
) -> VisualEvidence:
    """The evidence value with what the camera fit found (the camera's name only when it was registered)."""
    pose = CameraPose(position=fit.pose.pos, target=fit.pose.target, fovy=fit.pose.fovy)
    return VisualEvidence(
        movements=movements,
        source=source,
        used=used,
        camera=fit.name if fit.registered else None,
        camera_pose=pose,
        fit_error=round(fit.error, 4),
        reason=reason,
    )


def _registered(fit: CameraFit) -> str:
    where = f"camera {fit.name!r}" if not fit.refined else f"a camera pose refined near {fit.name!r}"
    return f"footage registered to {where} (fit error {fit.error:.3f} <= {MAX_FIT_ERROR:.2f})"
