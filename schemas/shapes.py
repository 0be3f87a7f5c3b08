"""Shapes of scene objects, as data: what a part or fixture looks like and collides as.

A shape is one of a small registry (:data:`SHAPES`): gear, plate, bar, shaft/peg/pin, box, cylinder,
mesh, plus the gripper and robot of tools and arms. Any solid may carry ``attachments``: boxes and
cylinders fixed to it at local offsets (a base plate's standoffs, a shaft's collar), so shapes compose
without a code change. Frames: the origin is the centre of the bottom face, z up (along a bore or peg).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, NamedTuple

from pydantic import Field, model_validator

from schemas.base import Frozen

Vec3 = tuple[float, float, float]


class BoxPrimitive(Frozen):
    """A box attached to a solid: ``position`` is the centre of its bottom face in the solid's frame."""

    shape: Literal["box"] = "box"
    size: Vec3 = Field(description="full extent x, y, z (m)")
    position: Vec3 = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    material: str | None = Field(default=None, description="a material of the scene; default: the solid's own")


class CylinderPrimitive(Frozen):
    """An upright cylinder attached to a solid: ``position`` is the centre of its bottom face."""

    shape: Literal["cylinder"] = "cylinder"
    radius: float = Field(gt=0)
    height: float = Field(gt=0)
    position: Vec3 = (0.0, 0.0, 0.0)
    material: str | None = None


Primitive = Annotated[BoxPrimitive | CylinderPrimitive, Field(discriminator="shape")]


class _Solid(Frozen):
    attachments: tuple[Primitive, ...] = Field(
        default=(), description="boxes and cylinders fixed to this solid (standoffs, collars, handles)"
    )
    density: float | None = Field(default=None, gt=0, description="kg/m³; default: steel for gears, aluminium else")


class GearGeometry(_Solid):
    """A spur gear with a bore; ``layers`` > 1 stacks smaller gears on top (compound gear)."""

    shape: Literal["gear"] = "gear"
    radius: float = Field(gt=0, description="pitch-circle radius, m")
    thickness: float = Field(gt=0)
    bore_radius: float = Field(gt=0)
    teeth: int = Field(ge=6)
    layers: tuple[tuple[float, float, int], ...] = Field(
        default=(), description="extra stacked layers as (radius, thickness, teeth)"
    )

    @model_validator(mode="after")
    def _bore_inside(self) -> GearGeometry:
        root = min([self.radius - 2.5 * self.radius / self.teeth] + [r - 2.5 * r / t for r, _, t in self.layers])
        if self.bore_radius >= root:
            raise ValueError(f"bore_radius {self.bore_radius} does not fit inside the tooth roots ({root:.4f} m)")
        return self


Hole2 = tuple[float, float]
Hole3 = tuple[float, float, float]


class PlateGeometry(_Solid):
    """A flat rectangular plate (``bar``: a long narrow one, e.g. a pendulum) with round through-holes.

    ``holes`` are local (x, y) centres with radius ``hole_radius``, or (x, y, radius) each.
    """

    shape: Literal["plate", "bar"] = "plate"
    size: Vec3
    holes: tuple[Hole2 | Hole3, ...] = ()
    hole_radius: float = Field(default=0.0, ge=0)

    @model_validator(mode="after")
    def _holes_inside(self) -> PlateGeometry:
        for x, y, r in self.hole_list():
            if r <= 0:
                raise ValueError(f"hole at ({x}, {y}) has no radius: give hole_radius or (x, y, radius)")
            if abs(x) + r > 0.5 * self.size[0] + 1e-9 or abs(y) + r > 0.5 * self.size[1] + 1e-9:
                raise ValueError(f"hole at ({x}, {y}) with radius {r} leaves the {self.shape} of size {self.size}")
        return self

    def hole_list(self) -> tuple[Hole3, ...]:
        """Every hole as (x, y, radius)."""
        return tuple((h[0], h[1], h[2] if len(h) == 3 else self.hole_radius) for h in self.holes)


class ShaftGeometry(_Solid):
    """An upright cylinder that something slides over or into: a shaft or peg standing on a fixture, or a
    movable pin. ``chamfer`` rounds its top (the lead-in that guides a bore onto it)."""

    shape: Literal["shaft", "peg", "pin"] = "shaft"
    radius: float = Field(gt=0)
    height: float = Field(gt=0)
    chamfer: bool = True


class BoxGeometry(_Solid):
    """A plain block."""

    shape: Literal["box"] = "box"
    size: Vec3


class CylinderGeometry(_Solid):
    """A plain upright cylinder (a spacer, a drum) with no peg semantics."""

    shape: Literal["cylinder"] = "cylinder"
    radius: float = Field(gt=0)
    height: float = Field(gt=0)


class MeshGeometry(_Solid):
    """A mesh file (STL/OBJ), relative to the scene spec that names it, for the look; it collides as its convex
    hull unless ``collision`` lists primitives (a convex decomposition written as boxes and cylinders).
    ``size`` is its bounding box (x, y, z) in the part frame, which footprints and heights are read from."""

    shape: Literal["mesh"] = "mesh"
    file: str
    scale: float = Field(default=1.0, gt=0)
    size: Vec3
    collision: tuple[Primitive, ...] = ()


class GripperGeometry(Frozen):
    """A parallel gripper (tool) with its finger opening range.

    ``mount``: ``hand`` is the robot's own fingers (always there); ``rack`` is a finger tool that waits in its
    holder at the tool's pose and is mounted by the hand (``change_tool``)."""

    shape: Literal["gripper"] = "gripper"
    max_opening: float = Field(gt=0)
    finger_length: float = Field(gt=0)
    finger_width: float = Field(gt=0)
    mount: Literal["hand", "rack"] = "rack"
    grasp_force: float = Field(default=60.0, gt=0, description="closing force on a part (N)")
    handle_material: str | None = Field(default=None, description="a rack tool's handle; default: its own material")


class RobotGeometry(Frozen):
    """The arm; its model comes from MuJoCo Menagerie."""

    shape: Literal["robot"] = "robot"
    menagerie_model: str = "franka_emika_panda"


SolidGeometry = GearGeometry | PlateGeometry | ShaftGeometry | BoxGeometry | CylinderGeometry | MeshGeometry
"""Shapes a part or fixed object may have."""

Geometry = Annotated[
    GearGeometry
    | PlateGeometry
    | ShaftGeometry
    | BoxGeometry
    | CylinderGeometry
    | MeshGeometry
    | GripperGeometry
    | RobotGeometry,
    Field(discriminator="shape"),
]

SHAPES: dict[str, tuple[str, ...]] = {
    "part": ("gear", "plate", "bar", "shaft", "peg", "pin", "box", "cylinder", "mesh"),
    "fixed": ("gear", "plate", "bar", "shaft", "peg", "pin", "box", "cylinder", "mesh"),
    "tool": ("gripper",),
    "robot": ("robot",),
}
"""The shapes each object kind may have."""


def bounds(geometry: SolidGeometry) -> Vec3:
    """Half extents (x, y) and the height of a solid's main shape in its own frame (attachments excluded)."""
    if isinstance(geometry, GearGeometry):
        tip = max([geometry.radius * (1 + 2 / geometry.teeth)] + [r * (1 + 2 / t) for r, _, t in geometry.layers])
        return (tip, tip, geometry.thickness + sum(layer[1] for layer in geometry.layers))
    if isinstance(geometry, ShaftGeometry | CylinderGeometry):
        return (geometry.radius, geometry.radius, geometry.height)
    size = geometry.size
    return (0.5 * size[0], 0.5 * size[1], size[2])


def total_height(geometry: SolidGeometry) -> float:
    """Height of the solid's top above its bottom face, attachments included."""
    top = bounds(geometry)[2]
    for a in geometry.attachments:
        h = a.size[2] if isinstance(a, BoxPrimitive) else a.height
        top = max(top, a.position[2] + h)
    return top


def footprint_radius(geometry: SolidGeometry) -> float:
    """Radius of the smallest upright cylinder about the frame's z axis that holds the main shape."""
    hx, hy, _ = bounds(geometry)
    if isinstance(geometry, GearGeometry | ShaftGeometry | CylinderGeometry):
        return hx
    return math.hypot(hx, hy)


ROUND_SHAPES: tuple[str, ...] = ("gear", "shaft", "peg", "pin", "cylinder")
"""Shapes whose main shape is a solid of revolution about z: a camera cannot see their yaw."""


def is_round(geometry: SolidGeometry) -> bool:
    """True for a solid of revolution about its z axis (gear, shaft/peg/pin, cylinder): round seen from above."""
    return geometry.shape in ROUND_SHAPES


class Tier(NamedTuple):
    """One stacked layer of a solid's main shape as seen from above (a compound gear has one per gear, every
    other shape one), from the bottom up."""

    top: float
    """Height of its top face above the solid's bottom face (m)."""
    half: tuple[float, float]
    """Half extents (x, y) of its outline; a round tier's outer radius twice (a gear: its tip circle)."""
    area: float
    """Top-view area of its outline, holes not removed (a gear: its pitch disc, between roots and tips)."""
    rim: float
    """Round tiers: the radius at which its outline is seen (a gear: a quarter module inside the pitch
    circle, where the teeth average out); 0 for rectangular ones."""


def tiers(geometry: SolidGeometry) -> tuple[Tier, ...]:
    """The layers of a solid's main shape from the bottom up (attachments excluded); a mesh is its bounding box."""
    if isinstance(geometry, GearGeometry):
        out, z = [], 0.0
        for radius, thickness, teeth in ((geometry.radius, geometry.thickness, geometry.teeth), *geometry.layers):
            z += thickness
            tip = radius * (1 + 2 / teeth)
            out.append(Tier(z, (tip, tip), math.pi * radius**2, radius - 0.25 * radius / teeth))
        return tuple(out)
    if isinstance(geometry, ShaftGeometry | CylinderGeometry):
        r = geometry.radius
        return (Tier(geometry.height, (r, r), math.pi * r**2, r),)
    sx, sy, sz = geometry.size
    return (Tier(sz, (0.5 * sx, 0.5 * sy), sx * sy, 0.0),)


def wrap_period(angle: float, period: float) -> float:
    """``angle`` modulo ``period`` in (−period/2, period/2]; unchanged for a period of 0 (no symmetry to use)
    or 2π and more (in (−π, π])."""
    if period <= 0:
        return angle
    period = min(period, 2 * math.pi)
    a = (angle + period / 2) % period - period / 2
    return a if a > -period / 2 else a + period


def footprint_period(geometry: SolidGeometry) -> float:
    """The turn (rad) modulo which a camera can tell the solid's yaw from its top-view outline: 0 for a round
    solid (it cannot), π/2 for a square outline, π for any other rectangle (a mesh: its bounding box)."""
    if is_round(geometry):
        return 0.0
    hx, hy, _ = bounds(geometry)
    return 0.5 * math.pi if abs(hx - hy) < 1e-6 else math.pi
