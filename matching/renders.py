"""Reference renders: each part of the scene rendered alone by MuJoCo from several views.

All views share one camera distance, so a part's size in the image is comparable across parts
(the small gear looks small). The part is put on a free corner of the table; the other parts are
moved out of sight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from schemas.scene import Scene

SPOT = (0.92, -0.62, 0.0)
"""Free table corner where each part is placed for its renders."""
HIDDEN = (-2.5, -2.5, -0.74)
"""Where the other parts wait (on the floor, out of every reference camera's view)."""


@dataclass(frozen=True)
class View:
    """A reference camera: elevation and azimuth (degrees) around the part, at a fixed distance."""

    elevation: float
    azimuth: float


DEFAULT_VIEWS: tuple[View, ...] = (View(85.0, 180.0), View(45.0, 0.0), View(45.0, 120.0), View(45.0, 240.0))
DISTANCE = 0.38
FOVY = 40.0


def reference_renders(
    scene: Scene, *, views: tuple[View, ...] = DEFAULT_VIEWS, size: int = 256
) -> dict[str, tuple[NDArray[np.uint8], ...]]:
    """RGB renders (size × size) of every part alone, one per view, keyed by part id."""
    from matching.base import part_names
    from sim.model import CameraSpec
    from sim.world import SimWorld

    target = (SPOT[0], SPOT[1], SPOT[2] + 0.01)
    cams = []
    for k, v in enumerate(views):
        el, az = math.radians(v.elevation), math.radians(v.azimuth)
        pos = (
            target[0] + DISTANCE * math.cos(el) * math.cos(az),
            target[1] + DISTANCE * math.cos(el) * math.sin(az),
            target[2] + DISTANCE * math.sin(el),
        )
        cams.append(CameraSpec(f"ref{k}", pos=pos, target=target, fovy=FOVY))
    world = SimWorld(scene, with_robot=False, cameras=cams)
    names = part_names(scene)
    out: dict[str, tuple[NDArray[np.uint8], ...]] = {}
    try:
        for name in names:
            for i, other in enumerate(names):
                pos = SPOT if other == name else (HIDDEN[0] - 0.3 * i, HIDDEN[1], HIDDEN[2])
                world.set_body_pose(other, pos, (1.0, 0.0, 0.0, 0.0))
            imgs = [np.asarray(world.render(c.name, width=size, height=size), np.uint8) for c in cams]
            out[name] = tuple(imgs)
    finally:
        world.close()
    return out


def contact_sheet(renders: dict[str, tuple[NDArray[np.uint8], ...]]) -> NDArray[np.uint8]:
    """One image: a row of views per part, the part id written on its first view."""
    import cv2

    rows = []
    for name, imgs in renders.items():
        row = np.concatenate(imgs, axis=1).copy()
        cv2.putText(row, name, (6, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 2, cv2.LINE_AA)
        rows.append(row)
    return np.concatenate(rows, axis=0)
