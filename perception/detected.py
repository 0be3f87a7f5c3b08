"""M1 from depth alone (``--m1 depth``): class-agnostic part masks, as a real camera allows.

Every frame — a real RealSense's, or one rendered from a simulator — gets its masks from the matching stage's
detector (:func:`matching.detect.detect`: points standing above the table inside the workspace, minus the
known fixtures' own surfaces (a gear on its shaft stays), cut at depth edges, split by watershed), each grown
back by the pixel the detector's filters shave off its outline. Where the detector cannot tell touching parts
apart (two meshing gears of one height, a gear stacked on another, a gear cut in two by its shaft), the
parts' last trusted poses (``priors``: what the robot believes of the parts at rest) explain the region: each
pixel goes to the part whose CAD footprint and face heights at its last pose fit it (:func:`explained`).
They become the same anonymous :class:`InstanceMask` s the tracker reads; nothing downstream knows which
segmenter made them. The segmentation ablation (:class:`perception.masks.MaskGenerator`) reads the renderer's
segmentation instead.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from perception.camera import CameraFrame
from perception.masks import InstanceFrame, InstanceMask, MaskTruth
from perception.pose import CameraModel, PoseEstimate
from schemas.scene import Scene, SceneObject
from schemas.shapes import is_round, tiers

GROW_ABOVE = 0.0025
"""A pixel next to a mask joins it when its point stands this high above the table (m; above the filtered noise)."""

RUNTIME_WORKSPACE = ((0.08, 0.85), (-0.6, 0.6))
"""Where the runtime looks for parts (x, y ranges, m): the whole reachable table, wider than a matching view's
bench (a part pushed to the edge, or a plate reaching past the bench, must keep its whole mask)."""


PRIOR_MARGIN = 0.006
"""A point this far (m) outside a part's footprint at its last pose may still be the part's (pose noise, a pixel)."""

PRIOR_HEIGHT_TOL = 0.005
"""A point explained by a part stands no more than this (m) above the part's face at its place (nor below its
bottom): depth noise, the teeth. A gear stacked on it stands a whole thickness higher."""


def detected_frame(
    shot: CameraFrame, scene: Scene, priors: Mapping[str, PoseEstimate] | None = None
) -> tuple[InstanceFrame, MaskTruth]:
    """The frame's part masks from its depth (and colour, when there is one); no ground truth to report.
    ``priors``: the last trusted poses of the parts at rest (none carried), to tell touching parts apart."""
    from matching.detect import Camera, DetectConfig, detect

    cam = shot.camera
    camera = Camera(
        width=cam.width, height=cam.height, fx=cam.focal, fy=cam.focal, cx=0.5 * cam.width, cy=0.5 * cam.height,
        position=tuple(float(v) for v in cam.pos),  # type: ignore[arg-type]
        rotation=tuple(tuple(float(v) for v in row) for row in cam.rot),
    )  # fmt: skip
    rgb = shot.rgb if shot.rgb is not None else np.zeros((*shot.depth.shape, 3), np.uint8)
    depth = np.asarray(shot.depth, np.float32)
    xs, ys = RUNTIME_WORKSPACE
    config = DetectConfig(workspace_x=xs, workspace_y=ys, fixtures="surface")  # parts end up on the fixtures
    found = detect(rgb, depth, camera, scene, config)
    blobs = [m.pixels for m in found.masks]
    if priors:
        blobs = explained(blobs, [m.points for m in found.masks], priors, scene, config.min_area_px)
    taken = np.zeros(depth.shape, bool)
    for b in blobs:
        taken |= b
    free = ~taken & (found.depth > 0)
    masks = [_grown(i + 1, b, free, depth, cam) for i, b in enumerate(blobs)]
    return InstanceFrame(t=shot.t, masks=tuple(masks), depth=depth), MaskTruth()


def _grown(
    number: int, pixels: NDArray[np.bool_], free: NDArray[np.bool_], depth: NDArray[np.float32], cam: CameraModel
) -> InstanceMask:
    """A detector mask grown by one pixel into pixels that stand above the table and no other mask has: the
    detector's height cut, opening and median filter shave the outline by about a pixel, and M2 fits the
    part's outline (``depth``: the raw depth: the filtered one blurs the part into the table). The work stays
    inside the mask's box."""
    vs, us = np.nonzero(pixels)
    h, w = pixels.shape
    v0, v1, u0, u1 = (
        max(0, int(vs.min()) - 1),
        min(h, int(vs.max()) + 2),
        max(0, int(us.min()) - 1),
        min(w, int(us.max()) + 2),
    )
    box = pixels[v0:v1, u0:u1]
    ring = cv2.dilate(box.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & free[v0:v1, u0:u1] & ~box
    rv, ru = np.nonzero(ring)
    rv, ru = rv + v0, ru + u0
    keep = cam.back_project(ru, rv, depth[rv, ru].astype(np.float64))[:, 2] > GROW_ABOVE
    out = pixels.copy()
    out[rv[keep], ru[keep]] = True
    vs, us = np.nonzero(out[v0:v1, u0:u1])
    vs, us = vs + v0, us + u0
    return InstanceMask(
        number=number, pixels=out, area=int(us.size), centroid=(float(us.mean()), float(vs.mean())),
        depth=float(np.median(depth[vs, us])),
        bbox=(int(us.min()), int(vs.min()), int(us.max()) + 1, int(vs.max()) + 1),
    )  # fmt: skip


def explained(
    blobs: Sequence[NDArray[np.bool_]],
    points: Sequence[NDArray[np.float64]],
    priors: Mapping[str, PoseEstimate],
    scene: Scene,
    min_px: int,
) -> list[NDArray[np.bool_]]:
    """The detector's ``blobs`` (with their world ``points``, row-major) re-cut by the parts' last poses.

    A part at rest explains a point that lies over its CAD footprint at its last pose (plus
    :data:`PRIOR_MARGIN`) no higher than its face there and no lower than its bottom (within
    :data:`PRIOR_HEIGHT_TOL`). Blobs and parts that explain at least ``min_px`` of a blob's pixels form
    groups; a group of several blobs or several parts, or of one of each where at least ``min_px`` pixels
    stand over the part's footprint but above its face (a part stacked on it), is cut afresh: each pixel goes
    to the part that explains it (the one it lies deepest inside), the rest to new blobs by connectivity. A
    blob no part explains, or one part alone explains, stays as the detector made it: a part that moved away
    from its last pose keeps its whole mask, so the move is seen."""
    names = [n for n in priors if _solid_part(scene, n) is not None]
    if not names or not blobs:
        return list(blobs)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    claims = [[_claims(pts, priors[n], scene.object(n)) for n in names] for pts in points]
    nb = len(blobs)
    # a graph of blobs (0 … nb-1) and parts (nb + j), joined where the part explains enough of the blob
    edges = [
        (i, nb + j)
        for i, row in enumerate(claims)
        for j, (score, _) in enumerate(row)
        if int(np.isfinite(score).sum()) >= min_px
    ]
    rows, cols = [e[0] for e in edges], [e[1] for e in edges]
    size = nb + len(names)
    graph = coo_matrix((np.ones(len(edges)), (rows, cols)), shape=(size, size))
    _, label = connected_components(graph, directed=False)
    out: list[NDArray[np.bool_]] = []
    groups: dict[int, list[int]] = {}
    for i in range(nb):
        groups.setdefault(int(label[i]), []).append(i)
    for key, members in groups.items():
        parts = [j for j in range(len(names)) if label[nb + j] == key]
        stacked = len(members) == 1 and len(parts) == 1 and int(claims[members[0]][parts[0]][1].sum()) >= min_px
        if not parts or (len(members) == 1 and len(parts) == 1 and not stacked):
            out.extend(blobs[i] for i in members)
            continue
        out.extend(_recut([blobs[i] for i in members], [[claims[i][j][0] for j in parts] for i in members], min_px))
    return out


def _recut(
    blobs: list[NDArray[np.bool_]], scores: list[list[NDArray[np.float64]]], min_px: int
) -> list[NDArray[np.bool_]]:
    """One group's pixels: each to the part whose footprint it lies deepest inside; the rest by connectivity."""
    shape = blobs[0].shape
    owner = np.full(shape, -1, np.int32)  # -1: no part explains it; -2: not in the group
    union = np.zeros(shape, bool)
    for blob, row in zip(blobs, scores, strict=True):
        best = np.argmin(np.stack(row), axis=0)
        ok = np.isfinite(np.min(np.stack(row), axis=0))
        vs, us = np.nonzero(blob)
        owner[vs, us] = np.where(ok, best, -1)
        union |= blob
    out = []
    rest = union & (owner == -1)
    for j in range(len(scores[0])):
        mine = union & (owner == j)
        if int(mine.sum()) >= min_px:
            out.append(mine)
        else:
            rest |= mine
    n, labels = cv2.connectedComponents(rest.astype(np.uint8), connectivity=4)
    for k in range(1, n):
        piece = labels == k
        if int(piece.sum()) >= min_px:
            out.append(piece)
    return out


def _solid_part(scene: Scene, name: str) -> SceneObject | None:
    try:
        obj = scene.object(name)
    except (KeyError, ValueError):
        return None
    return obj if obj.kind == "part" else None


def _claims(
    pts: NDArray[np.float64], est: PoseEstimate, obj: SceneObject
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Per point (n, 3): how deep inside the part's footprint at ``est`` it lies (signed distance to the
    outline of the layer whose face it fits, m; ``inf`` where the part does not explain it), and whether it
    stands over the footprint but above the face there (something stacked on the part)."""
    g = obj.solid
    x, y, _ = est.position
    bottom = float(est.position[2])
    dx, dy = pts[:, 0] - x, pts[:, 1] - y
    rel = pts[:, 2] - bottom
    round_part = is_round(g)
    if round_part:
        r = np.hypot(dx, dy)
    else:
        c, s = math.cos(est.pose.yaw), math.sin(est.pose.yaw)
        lx, ly = c * dx + s * dy, -s * dx + c * dy
    face = np.full(len(pts), -np.inf)  # the highest face over each point
    depth_in = np.full(len(pts), np.inf)
    for tier in tiers(g):
        hx, hy = tier.half
        sd = r - hx if round_part else np.maximum(np.abs(lx) - hx, np.abs(ly) - hy)
        over = sd <= PRIOR_MARGIN
        face = np.where(over, np.maximum(face, tier.top), face)
        depth_in = np.where(over, np.minimum(depth_in, sd), depth_in)
    fits = np.isfinite(face) & (rel >= -PRIOR_HEIGHT_TOL) & (rel <= face + PRIOR_HEIGHT_TOL)
    above = np.isfinite(face) & (rel > face + PRIOR_HEIGHT_TOL)
    return np.where(fits, depth_in, np.inf), above
