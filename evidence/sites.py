"""Where a moved part can have gone, read from the scene's features: sites, resting poses and target names.

A *site* is a place on the fixed objects a part can be put: the axis of a peg or shaft (a part's hole goes over
it), of a hole (a part's pin goes in), or the centre of a support face (a part is placed on it). Sites closer than
:data:`SAME_SITE_M` are one (a back plate's face centred on its middle shaft). How a part rests at a site follows
the same features the relations use (:meth:`schemas.scene.SceneObject.best_fit`, ``supports``):

- *over an axis*: the part's fitting hole (or pin) on the axis, the part keeping its own yaw (a round fit leaves
  the turn free), lowered onto what is already on that axis (:func:`evidence.render.rest_height`);
- *on a face*: the part centred over the face, turned as the face's object, resting on the face or on the parts
  under its footprint.

Which of the two a part takes at a site where both are possible is what the scene's constraints pair it with
(``can_place_on(front_plate, back_plate)``: the face); otherwise a fit wins over a face. Nothing here knows a
shape by name: any part the scene schema allows works.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from evidence.render import PartPose, State, rest_height
from schemas.features import PegFeature, SupportFeature
from schemas.scene import Scene, SceneObject
from sim.poses import planar_point

SAME_SITE_M = 0.012
"""Two places closer than this (m) are one site; a part whose origin or fitting feature is this close to a site's
axis sits on it."""

Mode = Literal["axis", "face", "free"]


@dataclass(frozen=True)
class Site:
    """A place a part can be put: an xy position and the fixed objects there (axes first, then faces)."""

    name: str
    xy: tuple[float, float]
    objects: tuple[str, ...]


@dataclass(frozen=True)
class Placement:
    """How a part rests at a site: its pose, whether over an axis or on a face, and the object that decides it
    (the fixed object whose peg, hole or face it is; None when the site offers it neither)."""

    pose: PartPose
    mode: Mode
    onto: str | None


def _world_xy(obj: SceneObject, local: tuple[float, ...]) -> tuple[float, float]:
    x, y = planar_point(obj.pose.position, obj.pose.yaw, local)
    return float(x), float(y)


def _axes(obj: SceneObject) -> list[tuple[float, float, float]]:
    """Local positions of an object's pegs, then its holes."""
    return [f.position for f in obj.pegs()] + [f.position for f in obj.holes()]


def axis_points(obj: SceneObject) -> tuple[tuple[float, float], ...]:
    """World xy of the axes of an object's pegs and holes (at its spec pose)."""
    return tuple(_world_xy(obj, position) for position in _axes(obj))


def face_points(obj: SceneObject) -> tuple[tuple[float, float], ...]:
    """World xy of the centres of an object's support faces (at its spec pose)."""
    return tuple(_world_xy(obj, f.position) for f in obj.supports())


def sites(scene: Scene) -> tuple[Site, ...]:
    """Every axis (peg, shaft, hole) and support face of the fixed objects as a place to put a part, axes first;
    places within :data:`SAME_SITE_M` of each other share one site, named after its first object."""
    fixed = [o for o in scene.objects if o.kind == "fixed"]
    points = [(xy, o.id) for o in fixed for xy in axis_points(o)]
    points += [(xy, o.id) for o in fixed for xy in face_points(o)]
    found: list[Site] = []
    for xy, oid in points:
        for i, s in enumerate(found):
            if math.dist(s.xy, xy) < SAME_SITE_M:
                if oid not in s.objects:
                    found[i] = Site(s.name, s.xy, (*s.objects, oid))
                break
        else:
            found.append(Site(oid, xy, (oid,)))
    return tuple(found)


def allowed_targets(scene: Scene, part: str) -> set[str]:
    """What the scene's constraints let ``part`` go onto: the second argument of every binary constraint whose
    first is the part and whose second is a part or a fixed object (``can_insert_to(separator, left_peg)``)."""
    movable = set(scene.ids("part")) | set(scene.ids("fixed"))
    return {f.args[1] for f in scene.constraints if len(f.args) == 2 and f.args[0] == part and f.args[1] in movable}


@dataclass(frozen=True)
class _Fit:
    local: tuple[float, float]
    """The part's fitting feature in its own frame (xy)."""
    pin_floor: float | None
    """For a pin into a hole: the world height of the hole's lower opening (the pin passes the hole's object)."""


def _fit_at(part: SceneObject, target: SceneObject, xy: tuple[float, float]) -> _Fit | None:
    """The part's feature that fits a feature of ``target`` whose axis is at ``xy`` (of several, the one nearest
    the part's centre, then the loosest), else None."""
    options: list[tuple[float, float, int, _Fit]] = []
    for k, (clearance, (mine, theirs)) in enumerate(part.fits(target)):
        if clearance <= 0 or math.dist(_world_xy(target, theirs.position), xy) >= SAME_SITE_M:
            continue
        local = (mine.position[0], mine.position[1])
        floor = target.pose.position[2] + theirs.position[2] if isinstance(mine, PegFeature) else None
        options.append((math.hypot(*local), -clearance, k, _Fit(local, floor)))
    return min(options)[3] if options else None


def _face_at(target: SceneObject, xy: tuple[float, float]) -> SupportFeature | None:
    for face in target.supports():
        if math.dist(_world_xy(target, face.position), xy) < SAME_SITE_M:
            return face
    return None


def placement(scene: Scene, part: str, site: Site, state: State) -> Placement:
    """How ``part`` comes to rest at ``site`` from ``state`` (see the module docstring), by geometry alone."""
    obj = scene.object(part)
    yaw = state[part].yaw if part in state else obj.pose.yaw
    others = {k: v for k, v in state.items() if k != part}
    allowed = allowed_targets(scene, part)
    axes = [(o, local) for o in site.objects if (local := _fit_at(obj, scene.object(o), site.xy)) is not None]
    faces = [(o, face) for o in site.objects if (face := _face_at(scene.object(o), site.xy)) is not None]
    face_first = any(o in allowed for o, _ in faces) and not any(o in allowed for o, _ in axes)
    if axes and not face_first:
        onto, fit = next(((o, v) for o, v in axes if o in allowed), axes[0])
        (lx, ly), c, s = fit.local, math.cos(yaw), math.sin(yaw)
        x, y = site.xy[0] - (c * lx - s * ly), site.xy[1] - (s * lx + c * ly)
        if fit.pin_floor is None:
            z = rest_height(scene, part, (x, y), others)
        else:  # a pin goes through its hole's object, down to the hole's lower opening or what is under it
            z = max(fit.pin_floor, rest_height(scene, part, (x, y), others, through=onto))
        return Placement(PartPose(x, y, z, yaw), "axis", onto)
    if faces:
        onto, face = next(((o, f) for o, f in faces if o in allowed), faces[0])
        owner = scene.object(onto)
        z = rest_height(scene, part, site.xy, others)
        if not face.raised_by:  # a face of the object itself (standoffs): it is there whatever is assembled
            z = max(z, owner.pose.position[2] + face.height)
        return Placement(PartPose(site.xy[0], site.xy[1], z, owner.pose.yaw), "face", onto)
    return Placement(PartPose(site.xy[0], site.xy[1], rest_height(scene, part, site.xy, others), yaw), "free", None)


def _feature_points(scene: Scene, name: str, pose: PartPose) -> list[tuple[float, float]]:
    """World xy of a part's origin and of its holes' and pegs' axes at ``pose``."""
    obj = scene.object(name)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    local = [(0.0, 0.0)] + [(x, y) for x, y, _ in _axes(obj)]
    return [(pose.x + c * lx - s * ly, pose.y + s * lx + c * ly) for lx, ly in local]


def stacked_at(state: State, xy: tuple[float, float], exclude: str = "", scene: Scene | None = None) -> tuple[str, ...]:
    """Parts resting on the axis through ``xy``, top first: their origin there, or (with ``scene``) one of their
    holes or pegs."""
    here = []
    for name, p in state.items():
        if name == exclude:
            continue
        points = _feature_points(scene, name, p) if scene is not None else [(p.x, p.y)]
        if any(math.dist(q, xy) < SAME_SITE_M for q in points):
            here.append((p.z, name))
    return tuple(name for _, name in sorted(here, reverse=True))


def name_target(scene: Scene, part: str, site: Site, state: State) -> tuple[str, bool]:
    """The object ``part`` was put onto at ``site``, and whether the scene's constraints allow it.

    Candidates in order: the top part already stacked there, the other stacked parts, the site's fixed objects.
    The first one a constraint pairs with ``part`` (:func:`allowed_targets`) wins; otherwise the face's object
    when the part rests on a face, else the top candidate (the part under it, or the axis it is on).
    """
    candidates = (*stacked_at(state, site.xy, exclude=part, scene=scene), *site.objects)
    allowed = allowed_targets(scene, part)
    for c in candidates:
        if c in allowed:
            return c, True
    how = placement(scene, part, site, state)
    if how.mode == "face" and how.onto is not None:
        return how.onto, False
    return candidates[0], False


__all__ = [
    "SAME_SITE_M",
    "Placement",
    "Site",
    "allowed_targets",
    "axis_points",
    "face_points",
    "name_target",
    "placement",
    "sites",
    "stacked_at",
]
