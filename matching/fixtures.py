"""What the detector leaves out because it is known a priori: the fixtures, the robot base, the tool rack.

Two ways (``DetectConfig.fixtures``):

- ``"footprint"`` (the matching stage's views): every pixel over a known object's footprint is dropped. Parts
  lie on the bench there, never on a fixture.
- ``"surface"`` (the runtime, where parts end up *on* the fixtures): only the fixtures' own surfaces are dropped —
  over a plate, the points no higher than its top face; over a shaft, peg or standoff, the points no higher
  than its tip — so a gear on its shaft or a plate on its standoffs is still seen. Over a fixture the height
  limit for a part's points is raised to the fixture's highest point plus the tallest part.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from schemas.scene import GripperGeometry, RobotGeometry, Scene
from schemas.shapes import BoxPrimitive, CylinderPrimitive, bounds, is_round, total_height

if TYPE_CHECKING:
    from schemas.shapes import SolidGeometry


class FixtureSettings(Protocol):
    """What of :class:`matching.detect.DetectConfig` this module reads (named here: detect imports this module)."""

    @property
    def fixtures(self) -> Literal["footprint", "surface"]: ...
    @property
    def known_margin(self) -> float: ...
    @property
    def disc_radius(self) -> float: ...
    @property
    def min_height(self) -> float: ...
    @property
    def surface_tolerance(self) -> float: ...


PIN_MARGIN = 0.004
"""Margin (m) around a shaft, peg or standoff in ``"surface"`` mode: a pixel's width at the runtime's range
(the footprint margin would cut a small gear on its shaft away)."""


def known_objects(
    pts: NDArray[np.float64], scene: Scene, cfg: FixtureSettings, ceiling: float
) -> tuple[NDArray[np.bool_], NDArray[np.float64] | float]:
    """(points (…, 3) that belong to a known object, the height below which a point may be a part's:
    ``ceiling``, or per point where ``"surface"`` mode raises it over a fixture)."""
    if cfg.fixtures == "footprint":
        return _footprints(pts, scene, cfg), ceiling
    return _surfaces(pts, scene, cfg, ceiling)


def floors(pts: NDArray[np.float64], scene: Scene, cfg: FixtureSettings) -> NDArray[np.float64]:
    """Per point (…, 3), the height of the surface a part there stands on: a fixed plate's top face over its
    footprint, the table (0) elsewhere; all 0 in ``"footprint"`` mode (no part stands on a fixture there).
    Face heights and part sizes compare with a point's height above its floor."""
    out = np.zeros(pts.shape[:-1])
    if cfg.fixtures == "footprint":
        return out
    x, y = pts[..., 0], pts[..., 1]
    for obj in scene.objects:
        geo = obj.geometry
        if obj.kind == "part" or obj.parent is not None or isinstance(geo, RobotGeometry | GripperGeometry):
            continue
        if not is_round(geo):  # a plate, a block: parts stand on its top face
            top = obj.pose.position[2] + bounds(geo)[2]
            over = _inside(x, y, obj.pose.position[:2], obj.pose.yaw, geo, cfg.known_margin)
            out = np.where(over, np.maximum(out, top), out)
    return out


def _footprints(pts: NDArray[np.float64], scene: Scene, cfg: FixtureSettings) -> NDArray[np.bool_]:
    """Pixels whose world point lies over an object with an a-priori known pose (not a part)."""
    out = np.zeros(pts.shape[:-1], bool)
    x, y = pts[..., 0], pts[..., 1]
    for obj in scene.objects:
        if obj.kind == "part" or obj.parent is not None:
            continue
        ox, oy, _ = obj.pose.position
        geo = obj.geometry
        if isinstance(geo, RobotGeometry | GripperGeometry):
            out |= (x - ox) ** 2 + (y - oy) ** 2 < cfg.disc_radius**2
        else:
            out |= _inside(x, y, (ox, oy), obj.pose.yaw, geo, cfg.known_margin)
    return out


def _surfaces(
    pts: NDArray[np.float64], scene: Scene, cfg: FixtureSettings, ceiling: float
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    out = np.zeros(pts.shape[:-1], bool)
    top = np.full(pts.shape[:-1], ceiling)
    x, y, z = pts[..., 0], pts[..., 1], pts[..., 2]
    tallest = max((total_height(o.solid) for o in scene.objects if o.kind == "part"), default=0.0)
    for obj in scene.objects:
        if obj.kind == "part":
            continue
        ox, oy, oz = obj.pose.position
        geo = obj.geometry
        if isinstance(geo, RobotGeometry | GripperGeometry):
            if obj.parent is None:
                out |= (x - ox) ** 2 + (y - oy) ** 2 < cfg.disc_radius**2
            continue
        pin = obj.parent is not None or is_round(geo)
        over = _inside(x, y, (ox, oy), obj.pose.yaw, geo, PIN_MARGIN if pin else cfg.known_margin)
        out |= over & (z < oz + bounds(geo)[2] + cfg.min_height)
        top = np.where(over, np.maximum(top, oz + total_height(geo) + tallest + cfg.surface_tolerance), top)
        c, s = np.cos(obj.pose.yaw), np.sin(obj.pose.yaw)
        for a in geo.attachments:
            ax, ay, az = a.position
            centre = (ox + c * ax - s * ay, oy + s * ax + c * ay)
            high = a.height if isinstance(a, CylinderPrimitive) else a.size[2]
            near = _inside(x, y, centre, obj.pose.yaw + _yaw(a), a, PIN_MARGIN)
            out |= near & (z < oz + az + high + cfg.min_height)
    return out, top


def _yaw(a: BoxPrimitive | CylinderPrimitive) -> float:
    return a.yaw if isinstance(a, BoxPrimitive) else 0.0


def _inside(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    centre: tuple[float, float],
    yaw: float,
    shape: SolidGeometry | BoxPrimitive | CylinderPrimitive,
    margin: float,
) -> NDArray[np.bool_]:
    """Points over ``shape``'s top view (a disc when round, else its rectangle turned by ``yaw``) plus ``margin``."""
    ox, oy = centre
    if isinstance(shape, CylinderPrimitive):
        return np.asarray((x - ox) ** 2 + (y - oy) ** 2 < (shape.radius + margin) ** 2)
    if isinstance(shape, BoxPrimitive):
        hx, hy = 0.5 * shape.size[0], 0.5 * shape.size[1]
    elif is_round(shape):
        return np.asarray((x - ox) ** 2 + (y - oy) ** 2 < (bounds(shape)[0] + margin) ** 2)
    else:  # a rectangular footprint (a plate, a block, a mesh's bounding box)
        hx, hy, _ = bounds(shape)
    c, s = np.cos(-yaw), np.sin(-yaw)
    lx = c * (x - ox) - s * (y - oy)
    ly = s * (x - ox) + c * (y - oy)
    return np.asarray((np.abs(lx) < hx + margin) & (np.abs(ly) < hy + margin))
