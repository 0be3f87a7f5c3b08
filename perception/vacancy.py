"""Negative evidence for rule 1: the camera sees *through* the place where an object was.

Position invariance acts on an object seen somewhere else. An object that vanished from view — pulled
off its shaft and dropped behind the arm, or lifted off a stack — is never seen elsewhere, and a lost
track alone proves nothing (a hand may hide it). Depth can tell the two apart: at pixels where the
object's top face would be, an occluder reads *closer* than that face, an empty place reads *farther*
(the table, the base plate or the gear underneath). :func:`vacated` reports the objects whose last
seen top face the depth image now looks through.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from perception.pose import CameraModel, PoseEstimate
from schemas.scene import Scene, SceneObject
from schemas.shapes import is_round, tiers
from sim.parts import height

FloatArray = NDArray[np.float64]

RING_POINTS = 16
"""Sample points on a round part's top face (a ring clear of the bore and the rim)."""
HOLE_MARGIN = 0.002
"""Face samples stay this far (m) outside a hole's edge."""
THROUGH_FRACTION = 0.7
"""Share of the valid samples that must read farther than the face for the place to count as empty."""
MIN_SAMPLES = 8
"""Fewer valid samples in view than this: no verdict."""


def face_points(obj: SceneObject, est: PoseEstimate) -> FloatArray:
    """World points on the top face of ``obj`` as last seen (``est``), away from bores, holes and edges: a
    ring between the central hole and the rim of a round part's top layer; a grid over a rectangular top
    face (a plate, a bar, a block) without the points over a hole."""
    x, y, _ = est.pose.position
    z = est.top_z
    g = obj.solid
    holes = obj.holes()
    top = tiers(g)[-1]
    if is_round(g):
        inner = max([h.radius for h in holes if math.hypot(h.position[0], h.position[1]) < 1e-6] + [0.0])
        r = 0.5 * (inner + min(math.sqrt(t.area / math.pi) for t in tiers(g)))
        a = np.linspace(0, 2 * math.pi, RING_POINTS, endpoint=False)
        return np.stack([x + r * np.cos(a), y + r * np.sin(a), np.full_like(a, z)], axis=1)
    hx, hy = top.half
    lx, ly = np.meshgrid(np.linspace(-0.6 * hx, 0.6 * hx, 4), np.linspace(-0.8 * hy, 0.8 * hy, 8))
    px, py = lx.ravel(), ly.ravel()
    clear = np.ones(px.size, bool)
    for h in holes:  # the camera looks through a hole whether or not the part is there
        clear &= np.hypot(px - h.position[0], py - h.position[1]) > h.radius + HOLE_MARGIN
    px, py = px[clear], py[clear]
    c, s = math.cos(est.pose.yaw), math.sin(est.pose.yaw)
    return np.stack([x + c * px - s * py, y + s * px + c * py, np.full(px.size, z)], axis=1)


def looks_through(obj: SceneObject, est: PoseEstimate, depth: NDArray[np.float32], camera: CameraModel) -> bool | None:
    """True when the depth image reads farther than ``obj``'s top face at most of its sample points
    (the place is empty), False when it does not, None when too little of the face is in view."""
    pts = face_points(obj, est)
    uv = camera.project(pts)
    u, v = np.floor(uv[:, 0]).astype(int), np.floor(uv[:, 1]).astype(int)
    inside = (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)
    if int(inside.sum()) < MIN_SAMPLES:
        return None
    expected = -((pts[inside] - camera.pos) @ camera.rot)[:, 2]  # depth along the optical axis
    seen = depth[v[inside], u[inside]].astype(np.float64)
    valid = seen > 0
    if int(valid.sum()) < MIN_SAMPLES:
        return None
    margin = 0.5 * height(obj)  # what lies under the face is at least the part's height lower
    farther = seen[valid] > expected[valid] + margin
    return bool(farther.mean() >= THROUGH_FRACTION)


def vacated(
    previous: Mapping[str, PoseEstimate],
    depth: NDArray[np.float32],
    camera: CameraModel,
    scene: Scene,
) -> frozenset[str]:
    """Parts whose last seen place (``previous``: name → last trusted estimate) the camera now looks through."""
    out = set()
    for name, est in previous.items():
        obj = scene.object(name)
        if obj.kind == "part" and looks_through(obj, est, depth, camera):
            out.add(name)
    return frozenset(out)
