"""Relations read from geometry: where the parts are, not what a flag says.

- ``is_inserted_to(part, shaft)``: the bore is concentric with the shaft (within its clearance),
  the part is upright and rests low on the shaft (on the plate, or on the parts below it).
- ``is_engaged_with(a, b)``: gear ``a`` sits coaxially on top of gear ``b``.
- ``is_placed_on(part, target)``: the part is level, over the target's footprint, resting on its
  support surface (the base plate's standoffs, a part's top).
- ``hold(panda, tool)`` / ``hold(tool, part)``: both fingers touch the held thing.

:func:`geometric_relations` works on any pose function, so skills and perception can evaluate
the same rules on estimated poses; :func:`relations` evaluates them on the simulator's state.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from schemas.scene import GearGeometry, PlateGeometry, Scene, SceneObject, ShaftGeometry
from schemas.world import Fact
from sim.model import TCP_SITE, WIDE_HANDLE_HALF
from sim.parts import bore_clearance, grip, height, support_top
from sim.poses import PoseTuple, tilt_of, yaw_of

REST_TOL = 0.003
"""How far above its support a part may be and still count as resting (m)."""
TILT_TOL = 0.12
"""Largest tilt of a part's axis from vertical for any relation (rad)."""
AXIS_TOL = 0.001
"""Slack on top of the bore clearance for concentricity (m)."""
HOLD_TOL = 0.006
"""How far a held part's axis (or a mounted tool's handle) may be from the tcp (m)."""

PoseFn = Callable[[str], PoseTuple | None]


def fact(predicate: str, *args: str) -> Fact:
    """A ground fact."""
    return Fact(predicate=predicate, args=tuple(args))


def geometric_relations(scene: Scene, pose: PoseFn) -> set[Fact]:
    """``is_inserted_to``, ``is_engaged_with`` and ``is_placed_on`` from object poses."""
    poses = {o.id: pose(o.id) for o in scene.objects if o.kind in ("part", "fixed")}
    parts = [o for o in scene.objects if o.kind == "part" and poses[o.id] is not None]
    shafts = [o for o in scene.objects if isinstance(o.geometry, ShaftGeometry) and poses[o.id] is not None]
    out: set[Fact] = set()
    for part in parts:
        p = poses[part.id]
        assert p is not None
        if tilt_of(p[1]) > TILT_TOL:
            continue
        for shaft in shafts:
            if _inserted(part, shaft, scene, poses):
                out.add(fact("is_inserted_to", part.id, shaft.id))
        for other in parts:
            if other.id != part.id and _engaged(part, other, poses):
                out.add(fact("is_engaged_with", part.id, other.id))
        for target in scene.objects:
            if (
                target.id == part.id
                or poses.get(target.id) is None
                or fact("is_engaged_with", part.id, target.id) in out
            ):
                continue  # a gear stacked on a gear is engaged with it, not merely placed on it
            if _placed(part, target, poses):
                out.add(fact("is_placed_on", part.id, target.id))
    return out


def relations(model: mujoco.MjModel, data: mujoco.MjData, scene: Scene) -> set[Fact]:
    """Every relation that holds in the simulation now (geometry + finger contacts; the grasp relations only
    in the MuJoCo plant's world, whose Panda has the ``tcp`` site they are measured from)."""

    def pose(name: str) -> PoseTuple | None:
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        return None if b < 0 else (data.xpos[b].copy(), data.xquat[b].copy())

    out = geometric_relations(scene, pose)
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp") >= 0:
        out |= hold_relations(model, data, scene)
    return out


def hold_relations(model: mujoco.MjModel, data: mujoco.MjData, scene: Scene) -> set[Fact]:
    """``hold(robot, tool)`` for the mounted tool and ``hold(tool, part)`` for a part closed between its fingers.

    Geometry: the Panda fingers are closed on a tool's handle centred at the hand's tcp; a tool's
    fingers are closed to about the part's width around the part's axis at the tool's tcp.
    """
    out: set[Fact] = set()
    hand = _site(model, data, "tcp")
    panda_width = _width(model, data, ("finger_joint1", "finger_joint2"))
    mounted = "parallel_gripper"
    for tool in scene.ids("tool"):
        if tool == "parallel_gripper":
            continue
        b = model.body(tool).id
        local = hand[1].T @ (data.xpos[b] - hand[0])
        if np.linalg.norm(local) < HOLD_TOL and panda_width < 2 * WIDE_HANDLE_HALF[1] + 0.003:
            mounted = tool
    out.add(fact("hold", scene.robot, mounted))
    if mounted == "parallel_gripper":
        tcp, width = hand, panda_width
    else:
        tcp = _site(model, data, TCP_SITE[mounted])
        width = _width(model, data, (f"{mounted}_left_slide", f"{mounted}_right_slide"))
    for obj in scene.objects:
        if obj.kind != "part":
            continue
        spec = grip(obj)
        b = model.body(obj.id).id
        local = tcp[1].T @ (data.xpos[b] - tcp[0])  # the part's origin (bottom centre) in the tcp frame
        centred = float(np.hypot(local[0], local[1])) < HOLD_TOL
        # the tcp frame's z points down: the part's bottom lies below the tcp, within the fingers' reach
        depth = float(local[2])
        if centred and -0.002 < depth < spec.z_high + 0.02 and 0.5 * spec.width < width < spec.max_width + 0.002:
            out.add(fact("hold", mounted, obj.id))
    return out


def _site(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> tuple[np.ndarray, np.ndarray]:
    s = model.site(name).id
    return data.site_xpos[s].copy(), data.site_xmat[s].reshape(3, 3).copy()


def _width(model: mujoco.MjModel, data: mujoco.MjData, joints: tuple[str, str]) -> float:
    return float(sum(data.qpos[model.joint(j).qposadr[0]] for j in joints))


def _xy_dist(a: PoseTuple, b: PoseTuple) -> float:
    return float(np.hypot(a[0][0] - b[0][0], a[0][1] - b[0][1]))


def _inserted(part: SceneObject, shaft: SceneObject, scene: Scene, poses: dict[str, PoseTuple | None]) -> bool:
    if not isinstance(part.geometry, GearGeometry):
        return False
    p, s = poses[part.id], poses[shaft.id]
    assert p is not None and s is not None
    clearance = bore_clearance(part, shaft)
    if clearance <= 0 or _xy_dist(p, s) > clearance + AXIS_TOL:
        return False
    bottom = float(p[0][2])
    base = float(s[0][2])
    if not base - REST_TOL <= bottom <= base + height(shaft) - 0.5 * height(part):
        return False
    support = base
    for other, q in poses.items():
        if other == part.id or q is None or scene.object(other).kind != "part":
            continue
        if _xy_dist(q, s) < clearance + AXIS_TOL and float(q[0][2]) < bottom - 0.001:
            support = max(support, float(q[0][2]) + height(scene.object(other)))
    return bottom - support <= REST_TOL


def _engaged(part: SceneObject, other: SceneObject, poses: dict[str, PoseTuple | None]) -> bool:
    if not (isinstance(part.geometry, GearGeometry) and isinstance(other.geometry, GearGeometry)):
        return False
    p, q = poses[part.id], poses[other.id]
    assert p is not None and q is not None
    if _xy_dist(p, q) > 0.003:
        return False
    return abs(float(p[0][2]) - (float(q[0][2]) + height(other))) <= REST_TOL


def _placed(part: SceneObject, target: SceneObject, poses: dict[str, PoseTuple | None]) -> bool:
    p, t = poses[part.id], poses[target.id]
    assert p is not None and t is not None
    if isinstance(target.geometry, ShaftGeometry) or tilt_of(t[1]) > TILT_TOL:
        return False
    if abs(float(p[0][2]) - (float(t[0][2]) + support_top(target))) > REST_TOL:
        return False
    d = p[0][:2] - t[0][:2]
    yaw = yaw_of(t[1])
    local = (np.cos(yaw) * d[0] + np.sin(yaw) * d[1], -np.sin(yaw) * d[0] + np.cos(yaw) * d[1])
    g = target.geometry
    if isinstance(g, PlateGeometry):
        return abs(local[0]) <= 0.5 * g.size[0] and abs(local[1]) <= 0.5 * g.size[1]
    if isinstance(g, GearGeometry):
        return float(np.hypot(*local)) <= g.radius
    return False
