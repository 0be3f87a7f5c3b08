"""M2: object poses from depth + mask, the stand-in for FoundationPose.

The masked depth pixels are back-projected with the camera's pinhole model (intrinsics from the
MjModel camera's ``fovy`` and the render size, extrinsics from the camera pose) into world
points. The part's *top surface* (the points within ``top_band`` of the highest ones) gives the
position: its xy centroid is the part's axis, its height minus the part's CAD height (scene spec)
is the bottom face. Occlusion biases that centroid, so the template depends only on the footprint of
the part's shape (:func:`schemas.shapes.tiers`): a round part's centre (a gear, a cylinder, a pin) comes
from a circle of known radius fitted to its visible rim, per stacked layer; any other part's centre and
yaw (a plate, a bar, a block, a mesh's bounding box) from a rectangle of known size fitted to its visible
outline (:mod:`perception.plate_fit`), the yaw modulo the outline's symmetry (π; π/2 for a square); edges
next to something closer (a finger, the arm) are the occluder's and are left out. Round parts are
rotationally symmetric, so their yaw is reported as 0.

The error is realistic because the depth is: :class:`DepthNoise` adds D435-like noise growing
with the square of the distance (default σ = 2.5 mm · z², i.e. ≈1.6 mm per pixel at 0.8 m) plus
invalid pixels, and occlusion biases the centroid. :attr:`PoseEstimate.completeness` (visible
top pixels / the pixels the CAD top face would cover at that pose) tells a trusted estimate from
a partial or merged one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from perception.masks import InstanceMask, PerceptionError
from perception.plate_fit import fit_rectangle
from schemas.scene import Pose, Scene, SceneObject
from schemas.shapes import SolidGeometry, bounds, footprint_period, is_round, tiers, wrap_period
from sim.parts import height

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class CameraModel:
    """A pinhole camera: image size, vertical field of view (deg), world position and rotation.

    ``rot`` maps camera axes to world axes (MuJoCo's ``cam_xmat``): the camera looks along its −z
    with +y up; pixel v grows downwards.
    """

    width: int
    height: int
    fovy: float
    pos: FloatArray
    rot: FloatArray

    @property
    def focal(self) -> float:
        """Focal length in pixels (square pixels, as MuJoCo renders)."""
        return 0.5 * self.height / math.tan(math.radians(self.fovy) / 2)

    def back_project(self, us: NDArray[np.integer], vs: NDArray[np.integer], depth: FloatArray) -> FloatArray:
        """World points (N, 3) of pixels (u, v) with depth along the optical axis (m)."""
        f = self.focal
        x = (us + 0.5 - 0.5 * self.width) / f * depth
        y = -(vs + 0.5 - 0.5 * self.height) / f * depth
        cam = np.stack([x, y, -depth], axis=1)
        return cam @ self.rot.T + self.pos

    def project(self, points: FloatArray) -> FloatArray:
        """Pixel coordinates (N, 2) of world points (u right, v down; continuous, pixel centres at +0.5)."""
        cam = (np.asarray(points, float) - self.pos) @ self.rot
        d = -cam[:, 2]
        f = self.focal
        u = cam[:, 0] / d * f + 0.5 * self.width
        v = -cam[:, 1] / d * f + 0.5 * self.height
        return np.stack([u, v], axis=1)


@dataclass(frozen=True)
class DepthNoise:
    """A D435-like depth error model: Gaussian σ = ``sigma_per_m2`` · z² per pixel, and holes (0)."""

    sigma_per_m2: float = 0.0025
    """Default: 2.5 mm at 1 m, ≈1.6 mm at the 0.8 m to the parts (the D435 spec is < 2 % at 2 m)."""
    invalid_p: float = 0.01
    """Fraction of pixels with no depth (reported as 0)."""

    def apply(
        self, depth: NDArray[np.float32], rng: np.random.Generator, where: NDArray[np.intp] | None = None
    ) -> NDArray[np.float32]:
        """A noisy copy of a metric depth image (only at the flat pixel indices ``where``, if given)."""
        if self.sigma_per_m2 < 0 or not 0 <= self.invalid_p < 1:
            raise PerceptionError(f"bad depth noise {self}: sigma must be ≥ 0, invalid_p in [0, 1)")
        noisy = np.array(depth, dtype=np.float32, copy=True)
        flat = noisy.reshape(-1)
        if where is None:  # the whole image (the depth M1): drawn in float32, half the cost
            flat += rng.standard_normal(flat.size, dtype=np.float32) * np.float32(self.sigma_per_m2) * flat**2
            if self.invalid_p > 0:
                flat[rng.random(flat.size, dtype=np.float32) < np.float32(self.invalid_p)] = 0.0
            return noisy
        z = flat[where]
        z = z + rng.standard_normal(z.size).astype(np.float32) * np.float32(self.sigma_per_m2) * z**2
        if self.invalid_p > 0:
            z[rng.random(z.size) < self.invalid_p] = 0.0
        flat[where] = z
        return noisy


@dataclass(frozen=True)
class PoseConfig:
    """Parameters of the pose estimator."""

    min_points: int = 40
    """Fewer valid masked depth pixels than this: no estimate (pose lost)."""
    top_band: float = 0.004
    """Points within this height (m) below the top are the top surface."""
    top_percentile: float = 95.0
    """Percentile of the point heights taken as the top (robust to depth noise)."""
    min_arc: float = 0.35
    """A round part's centre comes from its rim when at least this fraction of the rim is seen, else the centroid."""
    occluder_gap: float = 0.005
    """An outline pixel next to something this much closer (m) is an occluder's edge, not the rim."""


@dataclass(frozen=True)
class PoseEstimate:
    """M2's answer for one object at one time."""

    name: str
    pose: Pose
    """Bottom-face centre (the part frame's origin) and yaw (round parts: 0, symmetric)."""
    t: float
    points: int
    """Top-surface points used."""
    completeness: float
    """Visible top-surface pixels / pixels the CAD top face covers at this pose (≈1 fully seen)."""
    top_z: float
    fit: str = "centroid"
    """How the position was found: "circle" (a round part's rim, known radius), "rect" (a rectangular outline, known
    size, sides seen enough to fix it) or "centroid" (of the top)."""
    arc: float = 0.0
    """For a circle fit, the fraction of the rim (0…1) seen unoccluded; for a rectangle fit, of the outline."""
    round: bool = False
    """True for a round part (gear, cylinder, pin …: its trust rests on the circle fit), False for one with a
    rectangular footprint (its yaw is known modulo the footprint's symmetry: π, or π/2 for a square)."""

    @property
    def position(self) -> FloatArray:
        """The position as an array."""
        return np.asarray(self.pose.position, float)

    def quat(self) -> FloatArray:
        """Orientation (w, x, y, z): a rotation by the yaw about world z."""
        return np.array([math.cos(self.pose.yaw / 2), 0.0, 0.0, math.sin(self.pose.yaw / 2)])


PoseEstimates = dict[str, PoseEstimate | None]
"""M2 for one frame: object name → estimate, ``None`` when the object's pose is lost."""


def top_outline(
    obj: SceneObject, center: FloatArray, yaw: float, top_z: float, radius: float | None = None
) -> tuple[FloatArray, float]:
    """World polygon (N, 3) of the CAD top face at a pose, and the fraction of it that is material (its
    holes left out): a circle for a round part (of the layer of ``radius``, default the top one), else the
    rectangle of its top layer."""
    g = obj.solid
    holes = obj.holes()
    top = tiers(g)[-1]
    if is_round(g):
        radius = radius or math.sqrt(top.area / math.pi)
        a = np.linspace(0, 2 * math.pi, 48, endpoint=False)
        pts = np.stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a), np.full(48, top_z)], axis=1)
        return pts, 1.0 - sum((h.radius / radius) ** 2 for h in holes)
    sx, sy = top.half
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[sx, sy], [-sx, sy], [-sx, -sy], [sx, -sy]]) @ np.array([[c, s], [-s, c]])
    pts = np.column_stack([corners + center[:2], np.full(4, top_z)])
    return pts, 1.0 - sum((2 * h.radius) ** 2 for h in holes) / top.area


class PoseEstimator:
    """Estimates part poses from one frame's depth and a mask, with the scene spec's CAD templates."""

    def __init__(self, scene: Scene, camera: CameraModel, config: PoseConfig | None = None) -> None:
        self.scene = scene
        self.camera = camera
        self.config = config or PoseConfig()

    def estimate(
        self, name: str, mask: InstanceMask | None, depth: NDArray[np.float32], t: float
    ) -> PoseEstimate | None:
        """The pose of ``name`` seen through ``mask``; ``None`` when the mask is missing or too small."""
        if mask is None:
            return None
        obj = self.scene.object(name)
        cfg = self.config
        u0, v0, u1, v1 = mask.bbox
        vs, us = np.nonzero(mask.pixels[v0:v1, u0:u1])
        vs, us = vs + v0, us + u0
        d = depth[vs, us].astype(np.float64)
        ok = np.isfinite(d) & (d > 0)
        if int(np.count_nonzero(ok)) < cfg.min_points:
            return None
        d = d[ok]
        pts = self.camera.back_project(us[ok], vs[ok], d)
        z = pts[:, 2]
        band = z > np.percentile(z, cfg.top_percentile) - cfg.top_band
        top = pts[band]
        if len(top) < cfg.min_points // 2:
            return None
        # a pixel covers d³ / (f² |n·(p − c)|) of a horizontal face (d: depth, c: the camera): weight
        # by it, or the near part of the face, seen by more pixels, pulls the centroid towards the camera
        weight = d[band] ** 3 / np.maximum(np.abs(self.camera.pos[2] - top[:, 2]), 1e-3)
        center = (top * weight[:, None]).sum(axis=0) / weight.sum()
        top_z = float(np.median(top[:, 2]))
        g = obj.solid
        round_part = is_round(g)
        yaw = 0.0 if round_part else _outline_yaw(g, top)
        fit, arc, below_top, layer_radius = "centroid", 0.0, height(obj), None
        rim = self._rim_points(mask, depth, us[ok][band], vs[ok][band])
        if round_part:
            best = self._fit_tiers(g, rim[:, :2], center[:2]) if len(rim) else None
            if best is not None:
                center[:2], arc, below_top, layer_radius = best
                fit = "circle"
        else:
            rect = fit_rectangle(rim[:, :2], tiers(g)[-1].half, center[:2], yaw, top[:, :2])
            if rect is not None and rect.determined:
                center[:2], yaw, arc, fit = rect.center, rect.yaw, rect.coverage, "rect"
            yaw = wrap_period(yaw, footprint_period(g))
        bottom = top_z - below_top
        expected = self._expected_pixels(obj, center, yaw, top_z, layer_radius)
        completeness = len(top) / max(1.0, expected * _valid_fraction(ok))
        return PoseEstimate(
            name=name,
            pose=Pose(position=(float(center[0]), float(center[1]), bottom), yaw=yaw),
            t=t,
            points=len(top),
            completeness=float(completeness),
            top_z=top_z,
            fit=fit,
            arc=arc,
            round=round_part,
        )

    def _fit_tiers(
        self, g: SolidGeometry, rim: FloatArray, start: FloatArray
    ) -> tuple[FloatArray, float, float, float] | None:
        """The best circle fit over a round part's layers: the visible top may be a lower layer's when a
        part stacked on it hides the upper one. Returns (centre, arc, height of that layer's top, radius)."""
        best: tuple[FloatArray, float, float, float] | None = None
        best_score = 0.0
        for tier in tiers(g):
            fitted = fit_circle(rim, tier.rim, start)
            if fitted is None or fitted[1] < self.config.min_arc:
                continue
            score = fitted[1] * fitted[2]
            z = tier.top
            if score > best_score + 0.05 or (best is not None and score > best_score - 0.05 and z > best[2]):
                best, best_score = (fitted[0], fitted[1], z, math.sqrt(tier.area / math.pi)), max(score, best_score)
        return best

    def _rim_points(
        self, mask: InstanceMask, depth: NDArray[np.float32], us: NDArray[np.intp], vs: NDArray[np.intp]
    ) -> FloatArray:
        """World points of the top surface's outline where it is a true edge, not an occluder's.

        An outline pixel next to something closer to the camera that is not this part (the fingers,
        the arm, a shaft) is the occluder's edge and is left out, as is one on the image's border;
        next to the part's own side wall, the table or the background it is the part's rim.
        """
        cfg = self.config
        u0, v0, u1, v1 = mask.bbox
        pad = 3
        h, w = depth.shape
        u0, v0, u1, v1 = max(0, u0 - pad), max(0, v0 - pad), min(w, u1 + pad), min(h, v1 + pad)
        top = np.zeros((v1 - v0, u1 - u0), np.uint8)
        top[vs - v0, us - u0] = 1
        k3 = np.ones((3, 3), np.uint8)
        top = cv2.morphologyEx(top, cv2.MORPH_CLOSE, k3)  # fill the depth holes
        # the outer outline only: a bore's or a plate hole's edge is no part of the rim
        contours, _ = cv2.findContours(top, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        top = cv2.drawContours(np.zeros_like(top), contours, -1, 1, thickness=cv2.FILLED)
        edge = top.astype(bool) & ~cv2.erode(top, k3).astype(bool)
        crop = depth[v0:v1, u0:u1]
        # the nearest depth of anything else around each pixel (a 5×5 min filter): compared with the
        # edge pixel's own depth, not the part's median, because a large plate spans centimetres of depth
        other = np.where((crop > 0) & ~mask.pixels[v0:v1, u0:u1], crop, np.inf).astype(np.float32)
        nearest = cv2.erode(other, np.ones((5, 5), np.uint8))
        ev, eu = np.nonzero(edge & (crop > 0))
        keep = nearest[ev, eu] >= crop[ev, eu] - cfg.occluder_gap
        # the image's border cuts a part off the view: an outline there is the frame's, not the part's
        keep &= (eu + u0 > 0) & (eu + u0 < w - 1) & (ev + v0 > 0) & (ev + v0 < h - 1)
        ev, eu = ev[keep], eu[keep]
        if ev.size == 0:
            return np.zeros((0, 3))
        return self.camera.back_project(eu + u0, ev + v0, crop[ev, eu].astype(np.float64))

    def _expected_pixels(
        self, obj: SceneObject, center: FloatArray, yaw: float, top_z: float, radius: float | None = None
    ) -> float:
        outline, material = top_outline(obj, center, yaw, top_z, radius)
        uv = self.camera.project(outline)
        x, y = uv[:, 0], uv[:, 1]
        return 0.5 * abs(float(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))) * material


def fit_circle(
    xy: FloatArray, radius: float, start: FloatArray, iterations: int = 10
) -> tuple[FloatArray, float, float] | None:
    """Centre of a circle of known ``radius`` through outline points, the fraction of the 360° its
    inliers cover and the fraction of the points that are inliers; ``None`` with fewer than 8 inliers.

    Points far from the radius around ``start`` (a bore's edge, specks) are left out first, then
    Gauss-Newton runs twice with a 4 mm inlier band between the passes.
    """
    c = np.asarray(start, float).copy()
    pts = xy[np.abs(np.linalg.norm(xy - c, axis=1) - radius) < max(0.008, 0.35 * radius)]
    for band in (None, 0.004):
        if band is not None:
            pts = xy[np.abs(np.linalg.norm(xy - c, axis=1) - radius) < band]
        if len(pts) < 8:
            return None
        for _ in range(iterations):
            diff = pts - c
            r = np.maximum(np.sqrt(diff[:, 0] ** 2 + diff[:, 1] ** 2), 1e-9)
            jx, jy, res = -diff[:, 0] / r, -diff[:, 1] / r, radius - r
            a, b, d = float(jx @ jx), float(jx @ jy), float(jy @ jy)
            det = a * d - b * b
            if det < 1e-12:
                return None
            gx, gy = float(jx @ res), float(jy @ res)
            step = np.array([d * gx - b * gy, a * gy - b * gx]) / det
            c += step
            if float(step @ step) < 1e-14:
                break
    angles = np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0])
    bins = np.unique(((angles + math.pi) / (2 * math.pi) * 36).astype(int) % 36)
    return c, len(bins) / 36.0, len(pts) / len(xy)


def _valid_fraction(ok: NDArray[np.bool_]) -> float:
    return float(np.count_nonzero(ok)) / max(1, ok.size)


def _outline_yaw(g: SolidGeometry, top: FloatArray) -> float:
    """Yaw of a rectangular footprint from the main axis of its top surface, modulo π, in (−π/2, π/2]."""
    hx, hy, _ = bounds(g)
    xy = top[:, :2] - top[:, :2].mean(axis=0)
    w, v = np.linalg.eigh(np.cov(xy.T))
    major = v[:, int(np.argmax(w))]
    angle = math.atan2(major[1], major[0])
    if hy > hx:
        angle -= math.pi / 2  # the long side is the part's local y
    return wrap_half_turn(angle)


def wrap_half_turn(angle: float) -> float:
    """An angle modulo π, in (−π/2, π/2]."""
    a = (angle + math.pi / 2) % math.pi - math.pi / 2
    return a if a > -math.pi / 2 else a + math.pi
