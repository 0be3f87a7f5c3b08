"""The gearset inside franky-sim's world: an FR3 served over the Franka network protocol, our parts beside it.

franky-sim (the optional extra ``franka``) builds its MuJoCo scene as MJCF elements and lets a caller add
bodies before it starts. This module turns the scene spec's base plate, shafts and parts into such elements,
from the same :func:`sim.model.build_spec` the MuJoCo plant uses, so both robots meet the same objects.
The Panda and its tools stay out (the simulator brings its own arm and hand; the wide gripper becomes
blades on the FR3 fingers and a rack, :mod:`sim.franky_tool`); the world's cameras come along, so perception can
render the simulator's state from where the D435i stands. Each body carries an explicit ``<inertial>``
from our compiled model: our compiler counts only collision geoms for mass, the simulator's counts every geom.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import TYPE_CHECKING

from schemas.scene import Scene
from sim.errors import SimError
from sim.franky_tool import add_blades, rack_body

if TYPE_CHECKING:
    import mujoco

FRANKA_EXTRA = "pip install 'video2bt[franka]'"
"""How to get franky-control and franky-sim."""

KINDS_IN_WORLD = ("part", "fixed")
"""Scene objects the simulator's world gets: the gearset; not the robot, tools or tool rack."""


@dataclass(frozen=True)
class GearsetElements:
    """What to add to a franky-sim scene: assets (materials, meshes), top-level bodies and cameras."""

    assets: tuple[ET.Element, ...]
    bodies: tuple[ET.Element, ...]
    scene: Scene | None = None
    """the scene spec, for the wide gripper's blades on the fingers (:func:`sim.franky_tool.add_blades`)"""


def gearset_elements(scene: Scene) -> GearsetElements:
    """The scene's fixed objects and parts as MJCF elements with explicit inertials."""
    from sim.model import build_spec

    spec = build_spec(scene, with_robot=False)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise SimError(f"the gearset world does not compile: {exc}") from None
    root = ET.fromstring(spec.to_xml())
    wanted = {o.id for o in scene.objects if o.kind in KINDS_IN_WORLD}
    worldbody = root.find("worldbody")
    asset = root.find("asset")
    if worldbody is None or asset is None:
        raise SimError("the gearset spec exported no worldbody or asset section")
    bodies = tuple(b for b in worldbody if b.tag == "body" and b.get("name") in wanted)
    for body in bodies:
        _explicit_inertials(body, model)
    cameras = tuple(c for c in worldbody if c.tag == "camera")
    rack = rack_body(scene)
    extra = (rack,) if rack is not None else ()
    return GearsetElements(assets=tuple(asset), bodies=(*bodies, *cameras, *extra), scene=scene)


def _explicit_inertials(body: ET.Element, model: mujoco.MjModel) -> None:
    """Give ``body`` and its children the mass and inertia our compiler computed for them."""
    import mujoco

    for elem in body.iter("body"):
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, elem.get("name", ""))
        if bid < 0 or model.body_mass[bid] <= 0:
            continue
        for old in elem.findall("inertial"):
            elem.remove(old)
        inertial = ET.Element(
            "inertial",
            pos=" ".join(f"{v:.9g}" for v in model.body_ipos[bid]),
            quat=" ".join(f"{v:.9g}" for v in model.body_iquat[bid]),
            mass=f"{model.body_mass[bid]:.9g}",
            diaginertia=" ".join(f"{max(v, 1e-9):.9g}" for v in model.body_inertia[bid]),
        )
        elem.insert(0, inertial)


def add_gearset(scene_root: ET.Element, worldbody: ET.Element, elements: GearsetElements) -> None:
    """Append the gearset to a franky-sim scene before it starts; a name both define is an error."""
    taken = {str(e.get("name")) for e in scene_root.iter() if e.get("name")}
    ours = {str(e.get("name")) for el in (*elements.assets, *elements.bodies) for e in el.iter() if e.get("name")}
    clash = sorted(taken & ours)
    if clash:
        raise SimError(f"the simulator's world already has {clash}; rename them in the scene spec")
    asset = scene_root.find("asset")
    if asset is None:
        asset = ET.SubElement(scene_root, "asset")
    asset.extend(elements.assets)
    worldbody.extend(elements.bodies)
    if elements.scene is not None:
        add_blades(scene_root, elements.scene)
