"""Scene-spec geometry the robot and the relation checks know: heights, grip layers, supports.

This is CAD knowledge (the scene spec), not simulator state: it says how tall a part is, where
its fingers should close and what width to expect, never where the part is now.
"""

from __future__ import annotations

from dataclasses import dataclass

from schemas.scene import GearGeometry, PlateGeometry, Scene, SceneObject, ShaftGeometry
from sim.model import STANDOFF_HEIGHT, SimError
from sim.shapes import collision_radius, gear_module


@dataclass(frozen=True)
class GripSpec:
    """Where to close the fingers on a part, in its frame, and what opening to expect."""

    z_low: float
    """Lowest point the fingertips may reach (m above the part's bottom face)."""
    z_high: float
    """Top of the gripped layer."""
    width: float
    """Expected opening once closed on the part (m)."""
    max_width: float
    """Opening needed to pass around the part (tooth tips, plate edges)."""
    across_x: bool
    """True when the fingers must close along the part's x axis (plates); gears: any direction."""


def height(obj: SceneObject) -> float:
    """Total height of a part or fixed object above its bottom face."""
    g = obj.geometry
    if isinstance(g, GearGeometry):
        return g.thickness + sum(layer[1] for layer in g.layers)
    if isinstance(g, PlateGeometry):
        return g.size[2]
    if isinstance(g, ShaftGeometry):
        return g.height
    raise SimError(f"{obj.id!r} ({g.shape}) has no height")


def support_top(obj: SceneObject) -> float:
    """Height above its bottom face where something placed *on* it rests (base plate: the standoffs)."""
    if obj.kind == "fixed" and isinstance(obj.geometry, PlateGeometry):
        return obj.geometry.size[2] + STANDOFF_HEIGHT
    return height(obj)


def grip(obj: SceneObject) -> GripSpec:
    """Grip of a part: gears by their top layer's rim, plates across their width."""
    g = obj.geometry
    if isinstance(g, GearGeometry):
        layers = [(g.radius, g.thickness, g.teeth), *g.layers]
        radius, thick, teeth = layers[-1]
        z_high = height(obj)
        outer = collision_radius(radius, teeth)
        return GripSpec(
            z_low=z_high - thick + 0.0015,
            z_high=z_high,
            width=2 * outer,
            max_width=2 * (radius + gear_module(radius, teeth)),
            across_x=False,
        )
    if isinstance(g, PlateGeometry):
        return GripSpec(z_low=0.0015, z_high=g.size[2], width=g.size[0], max_width=g.size[0], across_x=True)
    raise SimError(f"part {obj.id!r} ({g.shape}) cannot be gripped; valid shapes: gear, plate")


def bore_clearance(part: SceneObject, shaft: SceneObject) -> float:
    """Radial clearance between a part's bore and a shaft (m); negative when it cannot fit."""
    pg, sg = part.geometry, shaft.geometry
    bore = pg.bore_radius if isinstance(pg, GearGeometry) else getattr(pg, "hole_radius", 0.0)
    if not isinstance(sg, ShaftGeometry):
        raise SimError(f"{shaft.id!r} is not a shaft")
    return float(bore) - sg.radius


def shafts(scene: Scene) -> list[SceneObject]:
    """The scene's shafts."""
    return [o for o in scene.objects if isinstance(o.geometry, ShaftGeometry)]
