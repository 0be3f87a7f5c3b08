"""The scene: objects with geometry, appearance and multilingual aliases; ω_0; constraints; viewpoints."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from schemas.base import Frozen, Language
from schemas.domain import ObjectKind
from schemas.world import Fact, WorldState

Vec3 = tuple[float, float, float]


class GearGeometry(Frozen):
    """A spur gear with a bore; ``layers`` > 1 stacks smaller gears on top (compound gear)."""

    shape: Literal["gear"] = "gear"
    radius: float = Field(gt=0, description="pitch-circle radius, m")
    thickness: float = Field(gt=0)
    bore_radius: float = Field(gt=0)
    teeth: int = Field(ge=6)
    layers: tuple[tuple[float, float, int], ...] = Field(
        default=(), description="extra stacked layers as (radius, thickness, teeth)"
    )


class PlateGeometry(Frozen):
    """A flat rectangular plate, optionally with bores at local xy positions."""

    shape: Literal["plate"] = "plate"
    size: Vec3
    holes: tuple[tuple[float, float], ...] = ()
    hole_radius: float = 0.0


class ShaftGeometry(Frozen):
    """A vertical cylindrical shaft standing on the base plate."""

    shape: Literal["shaft"] = "shaft"
    radius: float = Field(gt=0)
    height: float = Field(gt=0)


class GripperGeometry(Frozen):
    """A parallel gripper (tool) with its finger opening range."""

    shape: Literal["gripper"] = "gripper"
    max_opening: float = Field(gt=0)
    finger_length: float = Field(gt=0)
    finger_width: float = Field(gt=0)


class RobotGeometry(Frozen):
    """The arm; its model comes from MuJoCo Menagerie."""

    shape: Literal["robot"] = "robot"
    menagerie_model: str = "franka_emika_panda"


Geometry = Annotated[
    GearGeometry | PlateGeometry | ShaftGeometry | GripperGeometry | RobotGeometry,
    Field(discriminator="shape"),
]


class Appearance(Frozen):
    """Surface look. Gearset parts share metal finishes: tell them apart by size and shape."""

    material: str = "steel"
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.72, 1.0)
    specular: float = Field(default=0.5, ge=0, le=1)
    shininess: float = Field(default=0.5, ge=0, le=1)


class Pose(Frozen):
    """Planar placement: position (m) in the world frame and yaw (rad)."""

    position: Vec3
    yaw: float = 0.0


class Viewpoint(Frozen):
    """A named camera a demonstration may be filmed from: it looks from ``position`` at ``target`` (world
    frame, m) with world z up and vertical field of view ``fovy`` (degrees)."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    position: Vec3
    target: Vec3
    fovy: float = Field(default=45.0, gt=0, lt=180)

    @model_validator(mode="after")
    def _looks_somewhere(self) -> Viewpoint:
        d = [t - p for t, p in zip(self.target, self.position, strict=True)]
        if sum(v * v for v in d) < 1e-6:
            raise ValueError(f"viewpoint {self.name!r}: target {self.target} is its position")
        if d[0] * d[0] + d[1] * d[1] < 1e-8:
            raise ValueError(f"viewpoint {self.name!r} looks straight up or down; tilt it (z is the image's up)")
        return self


class SceneObject(Frozen):
    """One object of the scene."""

    id: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    kind: ObjectKind
    geometry: Geometry
    pose: Pose
    appearance: Appearance = Appearance()
    aliases: dict[Language, tuple[str, ...]] = Field(default_factory=dict)
    parent: str | None = Field(default=None, description="object it is mounted on (shafts on the base plate)")


class Scene(Frozen):
    """Objects, the initial world state ω_0 and the static constraints C."""

    name: str
    domain: str
    robot: str
    objects: tuple[SceneObject, ...]
    initial_state: WorldState
    constraints: tuple[Fact, ...] = ()
    viewpoints: tuple[Viewpoint, ...] = Field(
        default=(), description="named cameras a demonstration may be filmed from (besides the world's own)"
    )

    @model_validator(mode="after")
    def _unique_ids(self) -> Scene:
        ids = [o.id for o in self.objects]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ValueError(f"duplicate object ids: {dup}")
        names = [v.name for v in self.viewpoints]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"duplicate viewpoint names: {dup}")
        if self.robot not in ids:
            raise ValueError(f"robot {self.robot!r} is not an object of the scene; objects: {ids}")
        return self

    def object(self, object_id: str) -> SceneObject:
        """The object with this id; KeyError lists the valid ids."""
        for o in self.objects:
            if o.id == object_id:
                return o
        raise KeyError(f"unknown object {object_id!r}; valid: {[o.id for o in self.objects]}")

    def ids(self, kind: ObjectKind | None = None) -> tuple[str, ...]:
        """Object ids, optionally of one kind, in spec order."""
        return tuple(o.id for o in self.objects if kind is None or o.kind == kind)
