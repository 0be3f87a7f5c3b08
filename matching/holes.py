"""Pieces of one part that its own hole cut apart: a bar with a hole through its middle is two thin strips
either side of the hole, too thin for the detector's depth filter and opening, so the part comes out as two
blobs with the table (seen through the hole) between them.

Two blobs are joined when a part with a hole explains them: both stand at that part's face height, the gap
between them is no wider than its hole, and together they have its top-view extents (both the long and the
short side: two separate parts side by side are too wide across, or too long, to pass as one part).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from matching.sizes import xy_extents
from schemas.scene import Scene
from schemas.shapes import tiers


@dataclass(frozen=True)
class HoledFace:
    """The top face of a part with a hole: its height, top-view extents (long, short) and widest hole (m)."""

    height: float
    major: float
    minor: float
    hole: float


def holed_faces(scene: Scene) -> tuple[HoledFace, ...]:
    """The top face of every part that has a hole or bore."""
    out = []
    for obj in scene.objects:
        holes = obj.holes() if obj.kind == "part" else ()
        if holes:
            top = tiers(obj.solid)[-1]
            hx, hy = top.half
            out.append(HoledFace(top.top, 2 * max(hx, hy), 2 * min(hx, hy), 2 * max(h.radius for h in holes)))
    return tuple(out)


def _gap(a: NDArray[np.float64], b: NDArray[np.float64], most: int = 300) -> float:
    """Smallest top-view distance (m) between two point sets (each thinned to at most ``most`` points)."""
    a = a[:: max(1, len(a) // most), :2]
    b = b[:: max(1, len(b) // most), :2]
    return float(np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)).min())


def join_holed(
    labels: NDArray[np.int32],
    points: NDArray[np.float64],
    faces: tuple[HoledFace, ...],
    *,
    same_top: float,
    face_tolerance: float,
    margin: float,
) -> NDArray[np.int32]:
    """``labels`` (0: background, 1…n) with the blobs that one holed part explains joined (see the module)."""
    n = int(labels.max())
    if n < 2 or not faces:
        return labels
    blob_pts = [points[labels == k] for k in range(1, n + 1)]
    tops = [float(np.median(p[:, 2])) for p in blob_pts]
    boxes = [(p[:, 0].min(), p[:, 0].max(), p[:, 1].min(), p[:, 1].max()) for p in blob_pts]
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if root(i) == root(j) or abs(tops[i] - tops[j]) > same_top:
                continue
            top = 0.5 * (tops[i] + tops[j])
            near = [f for f in faces if abs(f.height - top) <= face_tolerance]
            if not near or _box_gap(boxes[i], boxes[j]) > max(f.hole for f in near) + margin:
                continue  # the boxes alone are farther apart than any hole (a lower bound of the gap)
            gap = _gap(blob_pts[i], blob_pts[j])
            near = [f for f in near if gap <= f.hole + margin]
            if not near:
                continue
            major, minor = xy_extents(np.concatenate([blob_pts[i], blob_pts[j]]))
            if any(
                abs(major - f.major) <= max(margin, 0.1 * f.major)
                and abs(minor - f.minor) <= max(margin, 0.1 * f.minor)
                for f in near
            ):
                parent[root(j)] = root(i)
    return relabel(labels, [root(k) for k in range(n)])


def _box_gap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """Top-view distance (m) between two (xmin, xmax, ymin, ymax) boxes: at most the points' smallest distance."""
    dx = max(0.0, a[0] - b[1], b[0] - a[1])
    dy = max(0.0, a[2] - b[3], b[2] - a[3])
    return float(np.hypot(dx, dy))


def relabel(labels: NDArray[np.int32], roots: list[int]) -> NDArray[np.int32]:
    """``labels`` (0: background, 1…n) with blob k+1 joined to blob ``roots[k]`` + 1, renumbered 1…m in the
    order of the roots (0 stays background): one table lookup instead of a pass per blob."""
    n = len(roots)
    joined = np.zeros(n + 1, np.int64)
    joined[1:] = np.asarray(roots, np.int64) + 1
    present = np.bincount(labels.ravel(), minlength=n + 1)[: n + 1] > 0
    values = np.unique(joined[present])
    return np.asarray(np.searchsorted(values, joined)[labels], np.int32)
