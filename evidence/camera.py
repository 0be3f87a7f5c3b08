"""Which camera filmed a demonstration: register it on the scene's fixed objects, or say that it cannot.

The fixed objects (a base plate and its shafts, a back plate and its pegs: whatever the scene fixes) never move
and their geometry is known, so they pin down the camera.
Method (analysis by synthesis, as for the movements):

1. Render the initial arrangement ω_0 from every named camera of the scene (:func:`sim.model.demonstration_cameras`:
   the world's own and the scene spec's viewpoints) and compare each with the first settled frames of the video.
2. The comparison is :func:`fit_error`: one minus the zero-mean normalised cross-correlation (ZNCC) of the blurred
   grey images over :func:`fit_region`, the image hull of the fixed objects grown by a margin. ZNCC ignores
   exposure and white balance (gain and offset); the region makes the fixed objects count, not the table.
3. A named camera that fits outright (:data:`EXACT_FIT`) is taken as it is. Otherwise the pose is refined
   locally: Nelder–Mead over the look-at target (x, y), azimuth, elevation, distance and field of view, coarse to
   fine in blur (:data:`LEVELS`), from the :data:`STARTS` likeliest named cameras, never further than
   :data:`BOUNDS` from them (a tripod a little elsewhere, another lens: not anywhere in the room).
4. The fit is accepted when its error is at most :data:`MAX_FIT_ERROR`; otherwise the evidence abstains.

Why the thresholds carry over to other footage: ZNCC is a correlation, so its scale does not depend on the
video's exposure, size or content, and the thresholds are set by what the hypothesis renders need, not by any
narration. :data:`MAX_FIT_ERROR` 0.05 (a correlation of 0.95 on the fixed objects) is the precision at which
renders are compared pixel by pixel at all: footage from a named or a recovered camera fits to ≤ 0.01 (video
compression, a 640-px video read on the 320-px grid), poses the refinement could not recover fit at 0.09–0.3
and gave missing or wrong movements, footage of anything else at ≥ 0.6. :data:`EXACT_FIT` 0.02 is what
resampling and a 1° turn leave.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from evidence.errors import EvidenceError
from evidence.render import State, StateRenderer
from schemas.scene import Scene
from schemas.shapes import bounds, total_height
from sim.model import CameraSpec

MAX_FIT_ERROR = 0.05
"""Largest fit error (1 − ZNCC around the fixed objects) at which a camera counts as registered."""
EXACT_FIT = 0.02
"""A named camera that fits this well is taken as it is (no refinement)."""
ROI_MARGIN = 0.05
"""The region of the fit: the fixed objects' image hull grown by this share of the frame width on each side."""
MIN_FIXED_SHARE = 0.01
"""A camera pose under which the fixed objects' hull covers less of the frame than this cannot be registered on
them (too far away, or out of view)."""
BLUR_SIGMA = 1.5
"""Gaussian blur (px on the working grid) before the correlation: tolerates compression and sub-pixel offsets."""

STEPS = (0.02, 0.02, math.radians(4.0), math.radians(3.0), 0.06, 3.0)
"""The unit of each pose coordinate in the refinement: target x, y (m), azimuth, elevation (rad), log distance,
field of view (°); the first simplex of a level spans its scale times these."""
BOUNDS = (0.08, 0.08, math.radians(15.0), math.radians(12.0), 0.25, 12.0)
"""How far the refinement may move each coordinate from the named camera's (the same units as :data:`STEPS`)."""
LEVEL_EVALS = 150
"""At most this many poses are rendered and scored at one level of one refinement."""
STARTS = 2
"""The refinement starts from this many named cameras (the likeliest under the coarsest blur) and goes on from the
best of them: with a camera far enough from its named one, another named camera may fit its frame better."""


@dataclass(frozen=True)
class CameraFit:
    """The camera a video was registered to: the named camera the fit started from, the fitted pose (the named
    camera's own when not ``refined``), its :func:`fit_error`, and which of the frames was compared."""

    name: str
    pose: CameraSpec
    refined: bool
    error: float
    frame: int

    @property
    def registered(self) -> bool:
        """Whether the fit is good enough to read the video with this camera."""
        return self.error <= MAX_FIT_ERROR


def _grey(image: NDArray[np.floating] | NDArray[np.uint8], sigma: float) -> NDArray[np.float32]:
    import cv2

    rgb = np.clip(np.asarray(image, np.float32), 0, 255)
    grey = rgb @ np.array([0.299, 0.587, 0.114], np.float32)
    return np.asarray(cv2.GaussianBlur(grey, (0, 0), sigma), dtype=np.float32)


def fit_error(
    render: NDArray[np.uint8], observed: NDArray[np.float32], region: NDArray[np.bool_], sigma: float = BLUR_SIGMA
) -> float:
    """1 − ZNCC of the blurred grey render and frame over ``region`` (0: the same up to gain and offset, 1: no
    positive correlation at all). A region without contrast in the render fits nothing (1.0)."""
    if int(region.sum()) < 16:
        return 1.0
    return _zncc_error(_grey(render, sigma)[region], _grey(observed, sigma)[region])


def fixed_outline(scene: Scene) -> NDArray[np.float64]:
    """World points (N×3) whose convex hull holds the scene's fixed objects, whatever their shapes: each one's
    footprint (the rectangle of its main shape, turned by its yaw) at its bottom and at the height of the tallest
    fixed object (the tops of pegs and shafts, of stand-offs)."""
    fixed = [o for o in scene.objects if o.kind == "fixed"]
    if not fixed:
        raise EvidenceError(f"scene {scene.name!r} has no fixed object to register a camera on")
    top = max(o.pose.position[2] + total_height(o.solid) for o in fixed)
    points = []
    for o in fixed:
        (x, y, z), yaw = o.pose.position, o.pose.yaw
        hx, hy, _ = bounds(o.solid)
        c, s = math.cos(yaw), math.sin(yaw)
        for dx, dy in ((hx, hy), (-hx, hy), (hx, -hy), (-hx, -hy)):
            for h in (z, top):
                points.append((x + c * dx - s * dy, y + s * dx + c * dy, h))
    return np.asarray(points, float)


def fit_region(renderer: StateRenderer, outline: NDArray[np.float64]) -> NDArray[np.bool_] | None:
    """Where the fit is measured from the renderer's current camera: the hull of the fixed objects (``outline``,
    :func:`fixed_outline`) grown by :data:`ROI_MARGIN`; None when they are (nearly) out of view or behind it."""
    import cv2

    uv = renderer.project(outline)
    if np.isnan(uv).any():
        return None
    h, w = renderer.renderer.height, renderer.renderer.width
    hull = cv2.convexHull(np.round(uv).astype(np.int32))
    mask = np.zeros((h, w), np.uint8)
    cv2.fillConvexPoly(mask, hull, 1)
    if float(mask.mean()) < MIN_FIXED_SHARE:
        return None
    k = 2 * max(1, round(ROI_MARGIN * w)) + 1
    return np.asarray(cv2.dilate(mask, np.ones((k, k), np.uint8)), dtype=bool)


def _params(cam: CameraSpec) -> list[float]:
    """(target x, target y, azimuth, elevation, log distance, fovy) of a look-at camera."""
    off = np.asarray(cam.pos, float) - np.asarray(cam.target, float)
    d = float(np.linalg.norm(off))
    return [cam.target[0], cam.target[1], math.atan2(off[1], off[0]), math.asin(off[2] / d), math.log(d), cam.fovy]


def _camera(name: str, p: Sequence[float], z: float) -> CameraSpec:
    tx, ty, az, el, logd, fovy = p
    d = math.exp(logd)
    pos = (tx + d * math.cos(el) * math.cos(az), ty + d * math.cos(el) * math.sin(az), z + d * math.sin(el))
    return CameraSpec(name, pos=pos, target=(tx, ty, z), fovy=fovy)


def _zncc_error(a: NDArray[np.float32], b: NDArray[np.float32]) -> float:
    a = a - a.mean()
    b = b - b.mean()
    denom = math.sqrt(float((a * a).sum()) * float((b * b).sum()))
    return 1.0 if denom < 1e-6 else 1.0 - max(float((a * b).sum()) / denom, 0.0)


LEVELS = ((5.0, 2.0), (2.5, 1.0), (1.2, 0.5))
"""Coarse to fine: (blur sigma px, simplex scale in :data:`STEPS`) of each refinement level. A wide blur first
widens the basin of the fit (a pose a few degrees off still overlaps its blurred edges), a narrow one then places
it precisely."""


class _Fitter:
    """Scores camera poses: renders ``state`` from a pose and compares it with observed frames (blurred grey images
    cached per sigma) over the fit region of that pose."""

    def __init__(
        self, renderer: StateRenderer, state: State, outline: NDArray[np.float64], frames: Sequence[NDArray[np.float32]]
    ) -> None:
        self.renderer, self.state, self.outline = renderer, state, outline
        self.frames = frames
        self._grey: dict[tuple[int, float], NDArray[np.float32]] = {}
        self.evals = 0

    def grey(self, k: int, sigma: float) -> NDArray[np.float32]:
        if (k, sigma) not in self._grey:
            self._grey[k, sigma] = _grey(self.frames[k], sigma)
        return self._grey[k, sigma]

    def errors(self, sigma: float = BLUR_SIGMA) -> list[float]:
        """The fit error of the renderer's current camera against each frame (1.0 where it cannot be told)."""
        self.evals += 1
        region = fit_region(self.renderer, self.outline)
        if region is None:
            return [1.0] * len(self.frames)
        render = _grey(self.renderer.render(self.state), sigma)[region]
        return [_zncc_error(render, self.grey(k, sigma)[region]) for k in range(len(self.frames))]

    def at(self, name: str, p: Sequence[float], z: float, sigma: float) -> float:
        """The best fit error over the frames of the pose with parameters ``p`` (see :func:`_params`)."""
        self.renderer.set_camera(_camera(name, p, z))
        return min(self.errors(sigma))

    def descend(
        self, start: CameraSpec, x: NDArray[np.float64], levels: Sequence[tuple[float, float]]
    ) -> tuple[NDArray[np.float64], float]:
        """Nelder–Mead on the pose offset ``x`` from ``start`` (in :data:`STEPS`, within :data:`BOUNDS`) through
        ``levels`` of blur; the offset reached and its best fit over the frames at the last level."""
        from scipy.optimize import minimize

        origin = np.asarray(_params(start))
        unit, bounds = np.asarray(STEPS), np.asarray(BOUNDS)
        z = start.target[2]
        err = 1.0
        for sigma, scale in levels:

            def cost(y: NDArray[np.float64], sigma: float = sigma) -> float:
                outside = np.abs(y * unit) - bounds
                if (outside > 0).any() or not 5.0 < origin[5] + y[5] * unit[5] < 120.0:
                    return 1.0 + float(np.clip(outside, 0, None).sum())  # out of bounds: worse than any fit
                return self.at(start.name, origin + y * unit, z, sigma)

            simplex = np.vstack([x, x + scale * np.eye(len(x))])
            options = {"initial_simplex": simplex, "xatol": 0.05, "fatol": 1e-4, "maxfev": LEVEL_EVALS}
            found = minimize(cost, x, method="Nelder-Mead", options=options)
            x, err = np.asarray(found.x), float(found.fun)
        return x, err

    def refine(self, starts: Sequence[CameraSpec]) -> tuple[CameraSpec, float, int]:
        """The best pose near one of ``starts``: the first level of :data:`LEVELS` from each, the finer ones from
        the best of those. Returns the pose (named after its start), its error at :data:`BLUR_SIGMA` and which
        frame gave it; leaves the renderer on that pose."""
        zero = np.zeros(len(STEPS))
        coarse = [(*self.descend(start, zero, LEVELS[:1]), start) for start in starts]
        x, _, start = min(coarse, key=lambda c: c[1])
        x, _ = self.descend(start, x, LEVELS[1:])
        pose = _camera(start.name, np.asarray(_params(start)) + x * np.asarray(STEPS), start.target[2])
        self.renderer.set_camera(pose)
        errors = self.errors()
        k = int(np.argmin(errors))
        return pose, errors[k], k


def register_camera(
    renderer: StateRenderer,
    scene: Scene,
    state: State,
    frames: Sequence[NDArray[np.float32]],
    *,
    only: str | None = None,
) -> CameraFit:
    """Register the camera of ``frames`` (the first settled frames of a video, one of which should show ``state``)
    on the named cameras of the renderer: the best one as it is when it fits outright (:data:`EXACT_FIT`), else a
    pose refined near one of the :data:`STARTS` likeliest (by their fit under the coarsest blur). With ``only``,
    that named camera is scored as it is (no search). Leaves the renderer on the fitted camera."""
    fitter = _Fitter(renderer, state, fixed_outline(scene), frames)
    names = [only] if only is not None else [c.name for c in renderer.cameras]
    scored = []
    for name in names:
        renderer.use_camera(name)
        errors = fitter.errors()
        k = int(np.argmin(errors))
        scored.append((errors[k], k, name))
    err, k, name = min(scored)
    if only is not None or err <= EXACT_FIT:
        renderer.use_camera(name)
        return CameraFit(name, renderer.camera_spec(name), False, err, k)
    likeliest = []
    for name in names:
        renderer.use_camera(name)
        likeliest.append((min(fitter.errors(LEVELS[0][0])), name))
    starts = [renderer.camera_spec(n) for _, n in sorted(likeliest)[:STARTS]]
    pose, refined, k_refined = fitter.refine(starts)
    if refined < err:
        return CameraFit(pose.name, pose, True, refined, k_refined)
    renderer.use_camera(name)
    return CameraFit(name, renderer.camera_spec(name), False, err, k)
