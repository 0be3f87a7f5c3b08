"""Class-agnostic part detection on an RGB-D image: numbered masks and an annotated image.

The detector sees only the camera: colour, metric depth and the camera calibration (intrinsics and
pose). It back-projects every pixel into the world frame, keeps the points that stand a little above
the table plane inside the workspace — minus the objects whose poses are known a priori (the base plate
with its shafts, the robot base, the tool rack: their whole footprints, or at run time only their own
surfaces, :mod:`matching.fixtures`) — cuts the mask at depth
discontinuities (two parts seen one behind the other), takes connected components, splits touching
blobs with a distance-transform watershed, and numbers the masks 1…N in reading order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from matching.errors import MatchError
from matching.fixtures import floors, known_objects
from matching.holes import holed_faces, join_holed, relabel
from matching.sizes import Surface, part_surfaces, pixel_areas, smallest_top_area, widest_at, xy_span
from schemas.errors import ExitCode
from schemas.scene import Scene
from schemas.shapes import total_height


class DetectionError(MatchError):
    """The camera image could not be turned into part masks."""

    exit_code = ExitCode.DETECTION


@dataclass(frozen=True)
class Camera:
    """A calibrated pinhole camera: intrinsics in pixels and its pose (camera looks along its -z, y up)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    position: tuple[float, float, float]
    rotation: tuple[tuple[float, ...], ...]
    """3×3 world-from-camera rotation, rows."""

    def backproject(self, depth: NDArray[np.floating]) -> NDArray[np.float64]:
        """World points (H, W, 3) of a depth image (metres along the view axis)."""
        h, w = depth.shape
        u = (np.arange(w) + 0.5 - self.cx) / self.fx
        v = (np.arange(h) + 0.5 - self.cy) / self.fy
        d = depth.astype(np.float64)
        cam = np.stack([u[None, :] * d, -v[:, None] * d, -d], axis=-1)
        rot = np.asarray(self.rotation, float)
        return cam @ rot.T + np.asarray(self.position, float)

    def project(self, points: NDArray[np.floating]) -> NDArray[np.float64]:
        """Pixel coordinates (…, 2) of world points (…, 3)."""
        rot = np.asarray(self.rotation, float)
        cam = (np.asarray(points, float) - np.asarray(self.position, float)) @ rot
        d = -cam[..., 2]
        u = cam[..., 0] / d * self.fx + self.cx - 0.5
        v = -cam[..., 1] / d * self.fy + self.cy - 0.5
        return np.stack([u, v], axis=-1)


@dataclass(frozen=True)
class DetectConfig:
    """Thresholds of the detector (metres unless noted)."""

    min_height: float = 0.004
    max_height: float = 0.045
    """Points above this are not a part's (the arm, a tool), unless a part of the scene is taller."""
    workspace_x: tuple[float, float] = (0.08, 0.80)
    workspace_y: tuple[float, float] = (-0.42, 0.42)
    known_margin: float = 0.015
    """Margin around the footprints of objects with known poses (fixed plates, robot base, tool rack)."""
    fixtures: Literal["footprint", "surface"] = "footprint"
    """Drop all of a fixture's footprint, or only its own surfaces (parts on it stay): :mod:`matching.fixtures`."""
    disc_radius: float = 0.13
    """Footprint radius assumed for the robot base and each resting tool."""
    depth_jump: float = 0.006
    """A neighbour farther by this much starts another surface: the mask is cut there."""
    min_area_px: int = 60
    """Blobs smaller than this are sensor noise, whatever their size on the table."""
    min_part_share: float = 0.2
    """A mask covers at least this share of the smallest part's top area on the table (m², not pixels: a
    part far from the camera, or mostly hidden by the arm, is few pixels but still a part)."""
    split_solidity: float = 0.86
    """Blobs less convex than this are tried for a watershed split."""
    bridge_px: int = 12
    occluder_gap: float = 0.03
    """Fragments whose in-between pixels are this much nearer the camera are one occluded part…"""
    occluded_share: float = 0.25
    """…when at least this share of the in-between pixels is that near…"""
    same_top: float = 0.003
    """…and their median heights above the table agree within this…"""
    span_margin: float = 0.01
    surface_tolerance: float = 0.004
    """A blob's median height is a part's face when within this of it (depth noise, the bore, the teeth)."""
    """…and together they fit inside one part that has a surface at that height (plus this margin)."""


@dataclass(frozen=True)
class Mask:
    """One numbered detection: its pixels and the world points behind them."""

    number: int
    pixels: NDArray[np.bool_]
    points: NDArray[np.float64] = field(repr=False)
    """World xyz (n, 3) of the mask's pixels, in row-major pixel order."""
    gray: NDArray[np.float64] = field(repr=False)
    """Intensity in [0, 1] of each of those pixels."""

    @property
    def area_px(self) -> int:
        """Number of pixels."""
        return int(self.pixels.sum())

    @property
    def centroid(self) -> tuple[float, float]:
        """(x, y) pixel centroid."""
        ys, xs = np.nonzero(self.pixels)
        return float(xs.mean()), float(ys.mean())


@dataclass(frozen=True)
class Detection:
    """Everything later stages need from one camera view."""

    rgb: NDArray[np.uint8] = field(repr=False)
    depth: NDArray[np.float32] = field(repr=False)
    camera: Camera
    masks: tuple[Mask, ...]

    def mask(self, number: int) -> Mask:
        """The mask with this number; DetectionError lists the valid ones."""
        for m in self.masks:
            if m.number == number:
                return m
        raise DetectionError(f"no mask {number}; masks: {[m.number for m in self.masks]}")

    @property
    def numbers(self) -> tuple[int, ...]:
        """Mask numbers in order."""
        return tuple(m.number for m in self.masks)


def detect(
    rgb: NDArray[np.uint8],
    depth: NDArray[np.floating],
    camera: Camera,
    scene: Scene,
    config: DetectConfig | None = None,
) -> Detection:
    """Numbered class-agnostic part masks from one RGB-D image of the scene."""
    cfg = config or DetectConfig()
    if rgb.shape[:2] != depth.shape or rgb.ndim != 3:
        raise DetectionError(f"colour {rgb.shape} and depth {depth.shape} images do not align")
    depth = np.asarray(cv2.medianBlur(depth.astype(np.float32), 3), np.float32)
    pts = camera.backproject(depth)
    cand = candidates(depth, camera, scene, cfg, points=pts)
    areas = np.zeros(depth.shape)  # only candidate pixels are ever summed: every blob lies inside ``cand``
    areas[cand] = pixel_areas(pts[cand], camera.position, camera.fy)
    big_enough = _SizeRule(areas, cfg.min_area_px, cfg.min_part_share * smallest_top_area(scene))
    surfaces = part_surfaces(scene)
    rel = _above_floor(pts, cand, scene, cfg)  # heights above what each part stands on (a plate, the table)
    labels = _merge_occluded(_components(cand, cfg, big_enough, rel, surfaces), depth, rel, surfaces, cfg)
    labels = join_holed(
        labels,
        rel,
        holed_faces(scene),
        same_top=cfg.same_top,
        face_tolerance=cfg.surface_tolerance,
        margin=cfg.span_margin,
    )
    gray = rgb.astype(np.float64).mean(axis=2) / 255.0
    blobs = [labels == k for k in range(1, int(labels.max()) + 1)]
    blobs = [b for b in blobs if big_enough(b)]
    blobs.sort(key=lambda b: _reading_key(b))
    masks = tuple(Mask(number=i + 1, pixels=b, points=pts[b], gray=gray[b]) for i, b in enumerate(blobs))
    return Detection(rgb=rgb, depth=depth, camera=camera, masks=masks)


def candidates(
    depth: NDArray[np.float32],
    camera: Camera,
    scene: Scene,
    cfg: DetectConfig,
    *,
    points: NDArray[np.float64] | None = None,
) -> NDArray[np.bool_]:
    """Pixels that may show a part: a little above the table inside the workspace, off every known
    footprint, not on the far side of a depth edge (``depth``: already median-filtered)."""
    pts = camera.backproject(depth) if points is None else points
    z = pts[..., 2]
    cand = (z > cfg.min_height) & (depth > 0)
    cand &= (pts[..., 0] > cfg.workspace_x[0]) & (pts[..., 0] < cfg.workspace_x[1])
    cand &= (pts[..., 1] > cfg.workspace_y[0]) & (pts[..., 1] < cfg.workspace_y[1])
    # the known objects and the height limit are tested on the pixels left so far only (the same answer, cheaper)
    idx = np.flatnonzero(cand)
    sub = pts.reshape(-1, 3)[idx]
    known, ceiling = known_objects(sub, scene, cfg, max_height(scene, cfg))
    cand.reshape(-1)[idx] = (sub[:, 2] < ceiling) & ~known
    cand &= ~_depth_edges(depth, cfg.depth_jump)
    opened = cv2.morphologyEx(cand.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    return np.asarray(opened, bool)


def _above_floor(
    pts: NDArray[np.float64], cand: NDArray[np.bool_], scene: Scene, cfg: DetectConfig
) -> NDArray[np.float64]:
    """``pts`` with each candidate's height taken above its floor (:func:`matching.fixtures.floors`): a part on
    a plate shows its faces at the heights the scene spec gives them. The points themselves when no part can
    stand on a fixture (``"footprint"`` mode)."""
    if cfg.fixtures == "footprint":
        return pts
    rel = pts.copy()
    rel[..., 2][cand] -= floors(pts[cand], scene, cfg)
    return rel


def max_height(scene: Scene, cfg: DetectConfig) -> float:
    """Points below this height (m) may be a part's: ``cfg.max_height``, or more where a part is taller."""
    tallest = max((total_height(o.solid) for o in scene.objects if o.kind == "part"), default=0.0)
    return max(cfg.max_height, tallest + cfg.surface_tolerance)


def _reading_key(blob: NDArray[np.bool_]) -> tuple[int, float]:
    ys, xs = np.nonzero(blob)
    return int(ys.mean() // 80), float(xs.mean())


def _depth_edges(depth: NDArray[np.float32], jump: float) -> NDArray[np.bool_]:
    """Pixels with a 4-neighbour nearer by more than ``jump`` (the far side of an occluding edge)."""
    edge = np.zeros(depth.shape, bool)
    d = depth
    edge[1:, :] |= d[1:, :] - d[:-1, :] > jump
    edge[:-1, :] |= d[:-1, :] - d[1:, :] > jump
    edge[:, 1:] |= d[:, 1:] - d[:, :-1] > jump
    edge[:, :-1] |= d[:, :-1] - d[:, 1:] > jump
    return edge


@dataclass(frozen=True)
class _SizeRule:
    """Is a blob big enough to be (a visible piece of) a part: pixels above the noise floor, area on the table."""

    areas: NDArray[np.float64] = field(repr=False)
    min_px: int
    min_m2: float

    def __call__(self, blob: NDArray[np.bool_]) -> bool:
        return int(blob.sum()) >= self.min_px and float(self.areas[blob].sum()) >= self.min_m2


def _components(
    cand: NDArray[np.bool_],
    cfg: DetectConfig,
    big_enough: _SizeRule,
    points: NDArray[np.float64],
    surfaces: tuple[Surface, ...],
) -> NDArray[np.int32]:
    """Connected components; blobs that are clearly two parts are split by watershed: concave ones, and
    ones wider than any part with a face at their height (two round gears touching look convex)."""
    n, labels = cv2.connectedComponents(cand.astype(np.uint8), connectivity=4)
    out = np.zeros(labels.shape, np.int32)
    nxt = 1
    for k in range(1, n):
        blob = labels == k
        if not big_enough(blob):
            continue
        seen = points[blob]
        widest = widest_at(surfaces, _face(seen), cfg.surface_tolerance)
        too_wide = xy_span(seen) > widest + cfg.span_margin
        for part in _split(blob, big_enough, cfg.split_solidity, too_wide):
            out[part] = nxt
            nxt += 1
    return out


def _merge_occluded(
    labels: NDArray[np.int32],
    depth: NDArray[np.float32],
    points: NDArray[np.float64],
    surfaces: tuple[Surface, ...],
    cfg: DetectConfig,
) -> NDArray[np.int32]:
    """Join fragments of one part cut apart by something in front of it (a finger across a plate), and
    pieces of one part that the watershed split (an occluder makes a part's outline concave).

    Two blobs are one part when both stand equally high (one part's top), together they are no wider than
    the widest part with a face at that height, and they either touch (watershed pieces) or enough of the
    pixels bridging them (near both) are much nearer the camera than either: an occluder. Two touching
    parts are wider together than any one part; two parts behind one hand differ in height, or are too
    wide together to be one.
    """
    n = int(labels.max())
    if n < 2:
        return labels
    b = cfg.bridge_px
    kernel = np.ones((2 * b + 1, 2 * b + 1), np.uint8)
    h, w = labels.shape
    boxes = []
    for k in range(1, n + 1):
        ys, xs = np.nonzero(labels == k)
        boxes.append((max(0, ys.min() - b), min(h, ys.max() + b + 1), max(0, xs.min() - b), min(w, xs.max() + b + 1)))
    med = [float(np.median(depth[labels == k])) for k in range(1, n + 1)]
    tops = [float(np.median(points[..., 2][labels == k])) for k in range(1, n + 1)]
    faces = [_face(points[labels == k]) for k in range(1, n + 1)]
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            (a0, a1, a2, a3), (b0, b1, b2, b3) = boxes[i], boxes[j]
            if abs(tops[i] - tops[j]) > cfg.same_top:
                continue
            if a1 <= b0 or b1 <= a0 or a3 <= b2 or b3 <= a2:
                continue  # too far apart to be bridged
            y0, y1, x0, x1 = min(a0, b0), max(a1, b1), min(a2, b2), max(a3, b3)
            lab = labels[y0:y1, x0:x1]
            gi = cv2.dilate((lab == i + 1).astype(np.uint8), kernel).astype(bool)
            gj = cv2.dilate((lab == j + 1).astype(np.uint8), kernel).astype(bool)
            touching = bool(
                (cv2.dilate((lab == i + 1).astype(np.uint8), np.ones((3, 3), np.uint8)) & (lab == j + 1)).any()
            )
            if not touching:  # pieces the watershed cut from one blob touch; fragments behind an occluder do not
                bridge = gi & gj & (lab == 0)
                if bridge.sum() < 10:
                    continue
                nearer = depth[y0:y1, x0:x1][bridge] < min(med[i], med[j]) - cfg.occluder_gap
                if nearer.mean() <= cfg.occluded_share:
                    continue
            group = [k + 1 for k in range(n) if root(k) in (root(i), root(j))]
            together = points[np.isin(labels, group)]
            widest = widest_at(surfaces, max(faces[i], faces[j]), cfg.surface_tolerance)
            if xy_span(together) <= widest + cfg.span_margin:
                parent[root(j)] = root(i)
    return relabel(labels, [root(k) for k in range(n)])


def _face(points: NDArray[np.float64]) -> float:
    """The height of the highest face a blob shows (90th percentile of its heights): a part of that height
    must hold all of the blob; two touching parts of different heights show the taller one's face."""
    return float(np.percentile(points[:, 2], 90))


def _fill_holes(blob: NDArray[np.bool_]) -> NDArray[np.bool_]:
    img = blob.astype(np.uint8)
    contours, _ = cv2.findContours(img, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros_like(img)
    cv2.drawContours(filled, contours, -1, 1, thickness=cv2.FILLED)
    return filled.astype(bool)


def _split(blob: NDArray[np.bool_], big_enough: _SizeRule, solidity: float, too_wide: bool) -> list[NDArray[np.bool_]]:
    """Watershed pieces of a blob that is concave (less solid than ``solidity``) or ``too_wide`` for one part."""
    filled = _fill_holes(blob)
    contours, _ = cv2.findContours(filled.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    hull_area = cv2.contourArea(cv2.convexHull(np.vstack(contours)))
    if hull_area <= 0 or (filled.sum() / hull_area >= solidity and not too_wide):
        return [blob]
    dist = np.asarray(cv2.distanceTransform(filled.astype(np.uint8), cv2.DIST_L2, 5), np.float32)
    peaks = _peaks(dist)
    if len(peaks) < 2:
        return [blob]
    markers = np.zeros(blob.shape, np.int32)
    for i, (py, px, r) in enumerate(peaks):
        cv2.circle(markers, (px, py), max(1, int(0.3 * r)), i + 1, -1)
    markers[~filled] = 0
    bg = cv2.dilate(filled.astype(np.uint8), np.ones((5, 5), np.uint8)) == 0
    markers[bg] = len(peaks) + 1
    ws = cv2.watershed(np.dstack([filled.astype(np.uint8) * 255] * 3), markers.copy())
    parts = [(ws == i + 1) & blob for i in range(len(peaks))]
    parts = [p for p in parts if big_enough(p)]
    return parts or [blob]


def _peaks(dist: NDArray[np.float32]) -> list[tuple[int, int, float]]:
    """Centres of discs inscribed in the blob that belong to different parts (greedy, largest first)."""
    local = (dist == cv2.dilate(dist, np.ones((9, 9), np.uint8))) & (dist >= 8)
    ys, xs = np.nonzero(local)
    order = np.argsort(-dist[ys, xs])
    kept: list[tuple[int, int, float]] = []
    for i in order:
        y, x, r = int(ys[i]), int(xs[i]), float(dist[ys[i], xs[i]])
        if all(np.hypot(y - ky, x - kx) > 0.9 * (r + kr) for ky, kx, kr in kept):
            kept.append((y, x, r))
    return kept
