"""The scene: objects with geometry, appearance and multilingual aliases; ω_0; constraints; viewpoints."""

from __future__ import annotations

from functools import cached_property

from pydantic import Field, model_validator

from schemas.base import Frozen, Language
from schemas.domain import ObjectKind
from schemas.features import Feature, HoleFeature, PegFeature, SupportFeature, merged_features
from schemas.shapes import (
    SHAPES,
    BoxGeometry,
    CylinderGeometry,
    GearGeometry,
    Geometry,
    GripperGeometry,
    MeshGeometry,
    PlateGeometry,
    RobotGeometry,
    ShaftGeometry,
    SolidGeometry,
    Vec3,
)
from schemas.words import SceneWords
from schemas.world import Fact, WorldState

Fit = tuple[HoleFeature, PegFeature] | tuple[PegFeature, HoleFeature]
"""How a part goes onto a target: (its hole, the target's peg) or (its pin, the target's hole)."""

__all__ = [
    "SHAPES",
    "Appearance",
    "BoxGeometry",
    "CylinderGeometry",
    "Fit",
    "GearGeometry",
    "Geometry",
    "GripperGeometry",
    "MeshGeometry",
    "PlateGeometry",
    "Pose",
    "RobotGeometry",
    "Scene",
    "SceneObject",
    "ShaftGeometry",
    "SolidGeometry",
    "Tolerances",
    "Viewpoint",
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
    features: tuple[Feature, ...] = Field(
        default=(), description="named holes, pegs, supports, grasps, gear meshes; undeclared ones come from the shape"
    )

    @model_validator(mode="after")
    def _shape_fits_kind(self) -> SceneObject:
        valid = SHAPES[self.kind]
        if self.geometry.shape not in valid:
            raise ValueError(f"a {self.kind} cannot have shape {self.geometry.shape!r}; valid: {list(valid)}")
        names = [f.name for f in self.features]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"duplicate feature names: {dup}")
        return self

    def all_features(self) -> tuple[Feature, ...]:
        """The declared features and, for each family none was declared of, those of the shape."""
        return self._all_features

    @cached_property
    def _all_features(self) -> tuple[Feature, ...]:
        # relations ask for features every frame: derive them once per (immutable) object
        return merged_features(self.features, self.geometry)

    def holes(self) -> tuple[HoleFeature, ...]:
        """Its holes and bores."""
        return self._typed[0]

    def pegs(self) -> tuple[PegFeature, ...]:
        """Its own pegs and shafts."""
        return self._typed[1]

    def supports(self) -> tuple[SupportFeature, ...]:
        """The faces something may be placed on."""
        return self._typed[2]

    @cached_property
    def _typed(self) -> tuple[tuple[HoleFeature, ...], tuple[PegFeature, ...], tuple[SupportFeature, ...]]:
        # the relations ask for these per pair and frame: sort the features by kind once
        features = self.all_features()
        return (
            tuple(f for f in features if isinstance(f, HoleFeature)),
            tuple(f for f in features if isinstance(f, PegFeature)),
            tuple(f for f in features if isinstance(f, SupportFeature)),
        )

    def fits(self, target: SceneObject) -> list[tuple[float, Fit]]:
        """Every way this object could go onto ``target``, with its radial clearance (≤ 0: too tight): one of its
        holes over a peg of the target, ``(hole, peg)``, or one of its pegs (a pin) into a hole, ``(peg, hole)``."""
        over: list[tuple[float, Fit]] = [(h.radius - p.radius, (h, p)) for h in self.holes() for p in target.pegs()]
        into: list[tuple[float, Fit]] = [(h.radius - p.radius, (p, h)) for p in self.pegs() for h in target.holes()]
        return over + into

    def best_fit(self, target: SceneObject) -> Fit | None:
        """The fit with the largest positive clearance; None when nothing fits."""
        fitting = [f for f in self.fits(target) if f[0] > 0]
        return max(fitting, key=lambda f: f[0])[1] if fitting else None

    @property
    def solid(self) -> SolidGeometry:
        """The geometry of a part or fixed object (a ``ValueError`` for tools and robots)."""
        g = self.geometry
        if isinstance(g, GripperGeometry | RobotGeometry):
            raise ValueError(f"{self.id!r} is a {self.kind} ({g.shape}), not a solid")
        return g


class Tolerances(Frozen):
    """How exactly a relation must hold to count (defaults: what the gearset's physics settles within)."""

    axis: float = Field(default=0.001, ge=0, description="slack on top of a hole's clearance for concentricity (m)")
    rest: float = Field(default=0.003, ge=0, description="how far above its support a part may be and rest (m)")
    tilt: float = Field(default=0.12, ge=0, description="largest tilt of a part's axis from vertical (rad)")
    hold: float = Field(default=0.006, ge=0, description="how far a held part's axis may be from the tcp (m)")
    mesh: float = Field(default=0.003, ge=0, description="largest axis offset of two stacked meshing gears (m)")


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
    tolerances: Tolerances = Tolerances()
    words: SceneWords = Field(
        default=SceneWords(), description="what narrators call the scene's kinds of things (schemas/words.py)"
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

    def hand_tool(self) -> str | None:
        """The tool that is the robot's own hand (``mount: hand``), if the scene has tools."""
        for o in self.objects:
            if isinstance(o.geometry, GripperGeometry) and o.geometry.mount == "hand":
                return o.id
        return None

    def rack_tools(self) -> tuple[str, ...]:
        """Tools that wait in a holder and are mounted by the hand (``mount: rack``), in spec order."""
        return tuple(
            o.id for o in self.objects if isinstance(o.geometry, GripperGeometry) and o.geometry.mount == "rack"
        )
