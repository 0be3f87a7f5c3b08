"""Compose the gearset world with :class:`mujoco.MjSpec` from the scene spec.

Names: every scene object is a body named by its id (``gear1``, ``shaft2``, ``wide_gripper``…);
its rendered geom carries the same name, collision geoms are ``<id>_c<k>``. The Panda (Menagerie,
found by :func:`sim.menagerie.resolve_panda`) keeps its own names (``link0``…
``hand``, ``actuator1``…``actuator8``); its hand has the ``tcp`` site, the wide gripper the
``wide_gripper_tcp`` site. Part frames sit at the centre of the bottom face, z along the bore.
Grasps and tool mounts are inactive weld equalities (``grasp_<tool>_<part>``, ``mount_<tool>``)
that the skills switch on.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # must precede the first mujoco import to render headless
import mujoco

from schemas.scene import GearGeometry, GripperGeometry, PlateGeometry, Scene, SceneObject, ShaftGeometry
from sim import shapes
from sim.errors import SimError
from sim.menagerie import resolve_panda

PANDA_HOME = (0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853)
"""The Menagerie ``home`` arm configuration."""

TCP_SITE = {"parallel_gripper": "tcp", "wide_gripper": "wide_gripper_tcp"}
"""Tool centre point site of each tool (z towards the fingertips, y along the closing direction)."""

HAND_TCP_OFFSET = 0.1034
"""tcp below the Panda hand flange (between the finger pads)."""

STANDOFF_HEIGHT = 0.045
"""Cover-plate standoffs on the base plate (the cover plate rests on them, above the gear stacks)."""
STANDOFF_XY = (0.042, 0.122)
"""Standoff positions (±x, ±y) on the base plate: under the cover plate's corners, clear of the gears."""

STEEL_DENSITY = 7800.0
ALUMINIUM_DENSITY = 2700.0
TOOL_DENSITY = 1200.0

HANDLE_BITS = 2
"""Collision bits of a tool handle: only the Panda's fingertip pads (boxes) touch it, not the finger
meshes, which would add a costly mesh-box pair for every step the tool is mounted."""
PAD_BITS = 3

WELD_SOLREF = [0.004, 1.0]
"""Grasp and mount welds: stiff (a 1 kg part sags ~0.1 mm), yet stable at the 2 ms timestep."""

# wide gripper (a finger tool the Panda fingers clamp by its handle) — tool frame = handle centre
WIDE_HANDLE_HALF = (0.01, 0.012, 0.012)
WIDE_PALM_HALF = (0.04, 0.085, 0.01)
WIDE_FINGER_HALF_XZ = (0.015, 0.006)
WIDE_TCP_Z = -0.085
RACK_HEIGHT = 0.08


@dataclass(frozen=True)
class CameraSpec:
    """A fixed camera looking from ``pos`` at ``target`` (world frame) with vertical field of view ``fovy``."""

    name: str
    pos: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float = 42.0


REALSENSE = CameraSpec("realsense", pos=(0.98, 0.0, 0.62), target=(0.40, 0.02, 0.0), fovy=42.0)
"""An RGB-D camera like a D435i (colour vertical FOV ~42°) facing the robot over the workspace."""

DEMO = CameraSpec("demo", pos=(0.0, 0.0, 0.75), target=(0.42, 0.0, 0.0), fovy=50.0)
"""The demonstrator's view: from behind the robot base towards +x, so left = +y."""

DEFAULT_CAMERAS: tuple[CameraSpec, ...] = (REALSENSE, DEMO)


def demonstration_cameras(scene: Scene) -> tuple[CameraSpec, ...]:
    """The cameras a demonstration may be filmed from: the world's own (:data:`DEFAULT_CAMERAS`) and the scene's
    named viewpoints. A viewpoint that reuses a world camera's name is a :class:`SimError`."""
    own = {c.name for c in DEFAULT_CAMERAS}
    clash = sorted(v.name for v in scene.viewpoints if v.name in own)
    if clash:
        raise SimError(f"scene {scene.name!r}: viewpoint names {clash} are taken by the world's cameras {sorted(own)}")
    return (*DEFAULT_CAMERAS, *(CameraSpec(v.name, v.position, v.target, v.fovy) for v in scene.viewpoints))


def panda_spec() -> mujoco.MjSpec:
    """The Menagerie Panda with gravity compensation on every body and a ``tcp`` site on the hand."""
    source = resolve_panda()
    try:
        spec = mujoco.MjSpec.from_file(str(source.xml))
    except ValueError as exc:  # MuJoCo's parse errors
        reason = " ".join(str(exc).split())  # MuJoCo's parse errors span lines: the CLI prints one
        raise SimError(f"cannot parse the Menagerie Panda {source.xml} ({source.kind}): {reason}") from None
    for body in spec.bodies:
        if body.name:
            body.gravcomp = 1.0
    for key in list(spec.keys):
        spec.delete(key)
    for finger in ("left_finger", "right_finger"):
        for geom in spec.body(finger).geoms:
            if geom.type == mujoco.mjtGeom.mjGEOM_BOX:
                geom.contype, geom.conaffinity = PAD_BITS, PAD_BITS  # pads also touch tool handles
    hand = spec.body("hand")
    hand.add_site(name="tcp", pos=[0, 0, HAND_TCP_OFFSET], size=[0.004, 0.004, 0.004], group=4)
    for light in list(spec.lights):
        spec.delete(light)  # the world brings its own lights, the same with and without the robot
    return spec


SpecHook = Callable[[mujoco.MjSpec], None]
"""Adds elements to a world spec once the scene's objects are in (e.g. distractor bodies for a study)."""


def build_spec(
    scene: Scene | None = None,
    *,
    with_robot: bool = True,
    cameras: Sequence[CameraSpec] = DEFAULT_CAMERAS,
    extend: SpecHook | None = None,
) -> mujoco.MjSpec:
    """The whole world as an editable spec: table, gearset, tool rack, tools, cameras, and the Panda.

    ``extend``, when given, is called with the spec after everything else has been added.
    """
    if scene is None:
        from specs import load_scene

        scene = load_scene()
    spec = panda_spec() if with_robot else mujoco.MjSpec()
    spec.modelname = f"{scene.name}_world" if with_robot else f"{scene.name}_parts"
    _options(spec)
    _materials(spec, scene)
    _environment(spec)
    for obj in scene.objects:
        if obj.kind == "robot":
            continue
        if obj.kind == "tool":
            _tool(spec, obj, with_robot)
        elif obj.kind == "fixed":
            _fixed(spec, scene, obj)
        else:
            _part(spec, obj)
    _welds(spec, scene, with_robot)
    for cam in cameras:
        spec.worldbody.add_camera(name=cam.name, pos=list(cam.pos), quat=look_at(cam.pos, cam.target), fovy=cam.fovy)
    if extend is not None:
        extend(spec)
    return spec


def build_model(
    scene: Scene | None = None,
    *,
    with_robot: bool = True,
    cameras: Sequence[CameraSpec] = DEFAULT_CAMERAS,
    extend: SpecHook | None = None,
) -> mujoco.MjModel:
    """Compile :func:`build_spec` (``extend`` as there); a compile error becomes a :class:`SimError`."""
    spec = build_spec(scene, with_robot=with_robot, cameras=cameras, extend=extend)
    try:
        return spec.compile()
    except ValueError as exc:
        raise SimError(f"the gearset world does not compile: {exc}") from None


def look_at(pos: Sequence[float], target: Sequence[float]) -> list[float]:
    """Camera quaternion (w, x, y, z) looking from ``pos`` at ``target`` with world z up."""
    f = np.asarray(target, float) - np.asarray(pos, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    mat = np.column_stack([r, u, -f]).flatten()
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat)
    return [float(v) for v in quat]


def yaw_quat(yaw: float) -> list[float]:
    """Quaternion of a rotation by ``yaw`` about world z."""
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def _options(spec: mujoco.MjSpec) -> None:
    spec.option.timestep = 0.002
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    # resting parts go to sleep (contacts skipped); contact, a qpos write or an active weld wakes them
    spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    spec.compiler.inertiagrouprange = [3, 5]  # visual geoms (group 2) carry no mass
    spec.visual.quality.offsamples = 0
    spec.visual.quality.shadowsize = 0
    spec.visual.headlight.ambient = [0.25, 0.25, 0.25]
    spec.visual.headlight.diffuse = [0.25, 0.25, 0.25]
    spec.visual.headlight.specular = [0.05, 0.05, 0.05]
    spec.visual.map.znear = 0.01


def _materials(spec: mujoco.MjSpec, scene: Scene) -> None:
    seen: set[str] = set()
    for obj in scene.objects:
        a = obj.appearance
        if obj.kind == "robot" or a.material in seen:
            continue
        seen.add(a.material)
        spec.add_material(name=a.material, rgba=list(a.rgba), specular=a.specular, shininess=a.shininess)
    spec.add_material(name="table_top", rgba=[0.42, 0.36, 0.3, 1.0], specular=0.1, shininess=0.1)
    spec.add_material(name="floor", rgba=[0.3, 0.31, 0.33, 1.0], specular=0.0, shininess=0.0)
    spec.add_material(name="rack", rgba=[0.25, 0.26, 0.28, 1.0], specular=0.3, shininess=0.3)
    spec.add_material(name="rubber", rgba=[0.08, 0.08, 0.08, 1.0], specular=0.1, shininess=0.1)


def _environment(spec: mujoco.MjSpec) -> None:
    wb = spec.worldbody
    wb.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.05], pos=[0, 0, -0.75], material="floor")
    wb.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.75, 0.8, 0.02], pos=[0.35, 0, -0.02], material="table_top"
    )
    wb.add_light(name="key", pos=[0.6, 0.3, 1.8], dir=[-0.1, -0.15, -1], castshadow=False, diffuse=[0.4, 0.4, 0.4])
    wb.add_light(name="fill", pos=[1.2, -0.6, 1.2], dir=[-0.6, 0.4, -0.6], castshadow=False, diffuse=[0.25, 0.25, 0.25])


def _geom(body: mujoco.MjsBody, name: str, *, visual: bool, **kw: object) -> mujoco.MjsGeom:
    g = body.add_geom(name=name, **kw)
    if visual:
        g.contype = 0
        g.conaffinity = 0
        g.group = 2
    else:
        g.group = 3
    return g


def _fixed(spec: mujoco.MjSpec, scene: Scene, obj: SceneObject) -> None:
    geo = obj.geometry
    parent = spec.worldbody if obj.parent is None else spec.body(obj.parent)
    pos = np.asarray(obj.pose.position, float)
    if obj.parent is not None:
        ppos = np.asarray(scene.object(obj.parent).pose.position, float)
        pos = pos - ppos  # parents are not rotated in the gearset
    body = parent.add_body(name=obj.id, pos=list(pos), quat=yaw_quat(obj.pose.yaw))
    mat = obj.appearance.material
    if isinstance(geo, PlateGeometry):
        box = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * v for v in geo.size], pos=[0, 0, 0.5 * geo.size[2]])
        _geom(body, obj.id, visual=True, material=mat, **box)
        _geom(body, f"{obj.id}_c0", visual=False, **box)
        sx, sy = STANDOFF_XY
        for k, (x, y) in enumerate(((sx, sy), (-sx, sy), (sx, -sy), (-sx, -sy))):
            post = dict(
                type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                size=[0.005, 0.5 * STANDOFF_HEIGHT, 0],
                pos=[x, y, geo.size[2] + 0.5 * STANDOFF_HEIGHT],
            )
            _geom(body, f"{obj.id}_standoff{k}", visual=True, material="polished_steel", **post)
            _geom(body, f"{obj.id}_c{k + 1}", visual=False, **post)
    elif isinstance(geo, ShaftGeometry):
        h = 0.5 * geo.height
        _geom(
            body,
            obj.id,
            visual=True,
            material=mat,
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[geo.radius, h, 0],
            pos=[0, 0, h],
        )
        # a capsule: its rounded top is the chamfer that guides a bore onto the shaft
        _geom(
            body,
            f"{obj.id}_c0",
            visual=False,
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[geo.radius, h - geo.radius, 0],
            pos=[0, 0, h],
            friction=[0.3, 0.005, 0.0001],
        )
        body.add_site(name=f"{obj.id}_top", pos=[0, 0, geo.height], size=[0.003, 0.003, 0.003], group=4)
    else:
        raise SimError(f"fixed object {obj.id!r} has unsupported shape {geo.shape!r}; valid: plate, shaft")


def _part(spec: mujoco.MjSpec, obj: SceneObject) -> None:
    geo = obj.geometry
    pos = list(obj.pose.position)
    body = spec.worldbody.add_body(name=obj.id, pos=pos, quat=yaw_quat(obj.pose.yaw))
    body.add_freejoint(name=f"{obj.id}_free")
    body.add_site(name=obj.id, pos=[0, 0, 0], size=[0.003, 0.003, 0.003], group=4)
    mat = obj.appearance.material
    if isinstance(geo, GearGeometry):
        layers = [(geo.radius, geo.thickness, geo.teeth), *geo.layers]
        z = 0.0
        k = 0
        for li, (radius, thick, teeth) in enumerate(layers):
            verts, faces = shapes.gear_mesh(radius, teeth, geo.bore_radius, z, thick)
            mesh_name = f"{obj.id}_mesh{li}"
            spec.add_mesh(name=mesh_name, uservert=verts.flatten().tolist(), userface=faces.flatten().tolist())
            gname = obj.id if li == 0 else f"{obj.id}_layer{li}"
            _geom(body, gname, visual=True, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh_name, material=mat)
            outer = shapes.collision_radius(radius, teeth)
            for box in shapes.ring_boxes(geo.bore_radius, outer, z, thick):
                _geom(
                    body,
                    f"{obj.id}_c{k}",
                    visual=False,
                    type=mujoco.mjtGeom.mjGEOM_BOX,
                    size=list(box.half),
                    pos=list(box.pos),
                    quat=yaw_quat(box.yaw),
                    density=STEEL_DENSITY,
                )
                k += 1
            z += thick
        body.add_site(name=f"{obj.id}_top", pos=[0, 0, z], size=[0.003, 0.003, 0.003], group=4)
    elif isinstance(geo, PlateGeometry):
        strips = shapes.plate_strips(geo.size, geo.holes, geo.hole_radius)
        for k, (center, half) in enumerate(strips):
            strip = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(half), pos=list(center))
            _geom(body, obj.id if k == 0 else f"{obj.id}_v{k}", visual=True, material=mat, **strip)
            _geom(body, f"{obj.id}_c{k}", visual=False, density=ALUMINIUM_DENSITY, **strip)
        body.add_site(name=f"{obj.id}_top", pos=[0, 0, geo.size[2]], size=[0.003, 0.003, 0.003], group=4)
    else:
        raise SimError(f"part {obj.id!r} has unsupported shape {geo.shape!r}; valid: gear, plate")


def _tool(spec: mujoco.MjSpec, obj: SceneObject, with_robot: bool) -> None:
    geo = obj.geometry
    if not isinstance(geo, GripperGeometry):
        raise SimError(f"tool {obj.id!r} must have gripper geometry, got {geo.shape!r}")
    if obj.id == "parallel_gripper":
        return  # the Panda hand's own fingers
    _wide_gripper(spec, obj, geo)


def _wide_gripper(spec: mujoco.MjSpec, obj: SceneObject, geo: GripperGeometry) -> None:
    """A finger tool with its own actuated fingers, resting in a rack; the Panda clamps its handle."""
    x, y, _ = obj.pose.position
    yaw = obj.pose.yaw
    rack = spec.worldbody.add_body(name=f"{obj.id}_rack", pos=[x, y, 0.0], quat=yaw_quat(yaw))
    rail_x = WIDE_PALM_HALF[0] - 0.007
    for k, sx in enumerate((rail_x, -rail_x)):
        rail = dict(
            type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.006, 0.09, 0.5 * RACK_HEIGHT], pos=[sx, 0, 0.5 * RACK_HEIGHT]
        )
        _geom(rack, f"{obj.id}_rack_v{k}", visual=True, material="rack", **rail)
        _geom(rack, f"{obj.id}_rack_c{k}", visual=False, **rail)
    z0 = RACK_HEIGHT + 2 * WIDE_PALM_HALF[2] + WIDE_HANDLE_HALF[2]
    body = spec.worldbody.add_body(name=obj.id, pos=[x, y, z0], quat=yaw_quat(yaw))
    body.add_freejoint(name=f"{obj.id}_free")
    mat = obj.appearance.material
    handle = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(WIDE_HANDLE_HALF), pos=[0, 0, 0])
    _geom(body, f"{obj.id}_handle", visual=True, material="polished_steel", **handle)
    grip = _geom(body, f"{obj.id}_c0", visual=False, density=TOOL_DENSITY, friction=[1.5, 0.01, 0.001], **handle)
    grip.contype, grip.conaffinity = HANDLE_BITS, HANDLE_BITS
    palm_z = -WIDE_HANDLE_HALF[2] - WIDE_PALM_HALF[2]
    palm = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(WIDE_PALM_HALF), pos=[0, 0, palm_z])
    _geom(body, obj.id, visual=True, material=mat, **palm)
    _geom(body, f"{obj.id}_c1", visual=False, density=TOOL_DENSITY, **palm)
    flip = [0.0, 1.0, 0.0, 0.0]  # z down, like the hand's tcp
    body.add_site(name=TCP_SITE[obj.id], pos=[0, 0, WIDE_TCP_Z], quat=flip, size=[0.004, 0.004, 0.004], group=4)
    fx, fz = WIDE_FINGER_HALF_XZ
    length = geo.finger_length
    top = palm_z - WIDE_PALM_HALF[2]
    stroke = 0.5 * geo.max_opening
    for side, sign in (("left", 1.0), ("right", -1.0)):
        finger = body.add_body(name=f"{obj.id}_{side}_finger", pos=[0, sign * fz, top - 0.5 * length])
        finger.add_joint(
            name=f"{obj.id}_{side}_slide",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, sign, 0],
            range=[0, stroke],
            damping=5.0,
            armature=0.01,
        )
        blade = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[fx, fz, 0.5 * length], pos=[0, 0, 0])
        _geom(finger, f"{obj.id}_{side}_finger", visual=True, material="rubber", **blade)
        _geom(finger, f"{obj.id}_{side}_c", visual=False, density=TOOL_DENSITY, friction=[1.5, 0.01, 0.001], **blade)
    tendon = spec.add_tendon(name=f"{obj.id}_split")
    tendon.wrap_joint(f"{obj.id}_left_slide", 0.5)
    tendon.wrap_joint(f"{obj.id}_right_slide", 0.5)
    spec.add_equality(
        name=f"{obj.id}_mirror",
        type=mujoco.mjtEq.mjEQ_JOINT,
        name1=f"{obj.id}_left_slide",
        name2=f"{obj.id}_right_slide",
        objtype=mujoco.mjtObj.mjOBJ_JOINT,
        solref=[0.005, 1.0],
        solimp=[0.95, 0.99, 0.001, 0.5, 2.0],
    )
    spec.add_actuator(
        name=f"{obj.id}_fingers",
        trntype=mujoco.mjtTrn.mjTRN_TENDON,
        target=f"{obj.id}_split",
        ctrlrange=[0.0, stroke],
        forcerange=[-60.0, 60.0],
        gainprm=[300.0] + [0.0] * 9,
        biasprm=[0.0, -300.0, -20.0] + [0.0] * 7,
        biastype=mujoco.mjtBias.mjBIAS_AFFINE,
    )


def _welds(spec: mujoco.MjSpec, scene: Scene, with_robot: bool) -> None:
    """Inactive weld equalities for every tool–part grasp and every tool mount."""
    if not with_robot:
        return
    holders = {"parallel_gripper": "hand", "wide_gripper": "wide_gripper"}
    for tool in scene.ids("tool"):
        if tool not in holders:
            raise SimError(f"no gripper model for tool {tool!r}; modelled tools: {sorted(holders)}")
        if tool != "parallel_gripper":
            spec.add_equality(
                name=f"mount_{tool}",
                type=mujoco.mjtEq.mjEQ_WELD,
                name1="hand",
                name2=tool,
                objtype=mujoco.mjtObj.mjOBJ_BODY,
                active=False,
                solref=WELD_SOLREF,
            )
        for part in scene.ids("part"):
            spec.add_equality(
                name=f"grasp_{tool}_{part}",
                type=mujoco.mjtEq.mjEQ_WELD,
                name1=holders[tool],
                name2=part,
                objtype=mujoco.mjtObj.mjOBJ_BODY,
                active=False,
                solref=WELD_SOLREF,
            )
