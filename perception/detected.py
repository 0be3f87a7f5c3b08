"""M1 from depth alone (``--m1 depth``): class-agnostic part masks, as a real camera allows.

Every frame — a real RealSense's, or one rendered from a simulator — gets its masks from the matching stage's
detector (:func:`matching.detect.detect`: points standing above the table inside the workspace, minus the
known fixtures' own surfaces (a gear on its shaft stays), cut at depth edges, split by watershed), each grown
back by the pixel the detector's filters shave off its outline. They become the same anonymous
:class:`InstanceMask` s the tracker reads; nothing downstream knows which segmenter made them. The
segmentation ablation (:class:`perception.masks.MaskGenerator`) reads the renderer's segmentation instead.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from perception.camera import CameraFrame
from perception.masks import InstanceFrame, InstanceMask, MaskTruth
from perception.pose import CameraModel
from schemas.scene import Scene

GROW_ABOVE = 0.0025
"""A pixel next to a mask joins it when its point stands this high above the table (m; above the filtered noise)."""

RUNTIME_WORKSPACE = ((0.08, 0.85), (-0.6, 0.6))
"""Where the runtime looks for parts (x, y ranges, m): the whole reachable table, wider than a matching view's
bench (a part pushed to the edge, or a plate reaching past the bench, must keep its whole mask)."""


def detected_frame(shot: CameraFrame, scene: Scene) -> tuple[InstanceFrame, MaskTruth]:
    """The frame's part masks from its depth (and colour, when there is one); no ground truth to report."""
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
    taken = np.zeros(depth.shape, bool)
    for m in found.masks:
        taken |= m.pixels
    free = ~taken & (found.depth > 0)
    masks = [_grown(m.number, m.pixels, free, depth, cam) for m in found.masks]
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
