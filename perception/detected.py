"""M1 on frames nobody segmented: class-agnostic part masks from depth, as on a real camera.

The runtime's own masks come from a rendered segmentation with seeded errors (:class:`perception.masks.
MaskGenerator`), which only a simulator has. A real RealSense frame — or a simulator frame with its
segmentation dropped, to try this path — gets its masks from the matching stage's detector instead
(:func:`matching.detect.detect`: points standing above the table inside the workspace, minus the known
fixtures, cut at depth edges, split by watershed). They become the same anonymous :class:`InstanceMask`
s the tracker reads; nothing downstream knows which segmenter made them.
"""

from __future__ import annotations

import numpy as np

from perception.camera import CameraFrame
from perception.masks import InstanceFrame, InstanceMask, MaskTruth
from schemas.scene import Scene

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
    found = detect(rgb, depth, camera, scene, DetectConfig(workspace_x=xs, workspace_y=ys))
    masks = []
    for m in found.masks:
        vs, us = np.nonzero(m.pixels)
        masks.append(
            InstanceMask(
                number=m.number, pixels=m.pixels, area=int(us.size), centroid=(float(us.mean()), float(vs.mean())),
                depth=float(np.median(depth[m.pixels])),
                bbox=(int(us.min()), int(vs.min()), int(us.max()) + 1, int(vs.max()) + 1),
            )
        )  # fmt: skip
    return InstanceFrame(t=shot.t, masks=tuple(masks), depth=depth), MaskTruth()
