"""The demonstration world: the gearset without the robot, plus a kinematic human hand; assembled goal poses.

The hand is four mocap bodies (palm, two fingers, forearm) with skin-coloured capsules and boxes that
never collide. Goal poses are found by physics: each part is held aligned just above its target and
dropped, in step order, onto the already assembled parts, and the pose it comes to rest in is the goal.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from demo.mesh import meshing_yaw
from demo.motion import Grip, HandPose, Placement, quat_yaw, yaw_quat
from demo.values import DemoError
from schemas.scene import Scene
from schemas.shapes import bounds, is_round, total_height
from schemas.task import Subtask

PALM, FINGER_A, FINGER_B, FOREARM = "demo_palm", "demo_finger_a", "demo_finger_b", "demo_forearm"
SKIN = (0.87, 0.68, 0.56, 1.0)
SLEEVE = (0.18, 0.27, 0.45, 1.0)
PALM_HALF = (0.04, 0.03, 0.011)
PALM_BACK = 0.035
"""The palm's centre lies this far behind the grasp point, towards the shoulder."""
FINGER_RADIUS = 0.008
FINGER_HALF = 0.018
FINGER_DROP = 0.03
"""Finger capsule centre below the palm centre; the fingertip is ``FINGER_DROP + FINGER_HALF + FINGER_RADIUS`` down."""
FOREARM_RADIUS = 0.024
FOREARM_HALF = 0.13
SHOULDER = (0.40, -0.75, 0.40)
"""Where the forearm points: the demonstrator stands at the camera's right, so the arm never hides the part."""
REST = Placement((0.30, -0.62, 0.28))
"""The hand between steps: off the right edge of the demo camera's view."""
DROP_CLEARANCE = 0.006
SEAT_TOLERANCE = 0.004
SETTLE_MAX_S = 2.0


def add_hand(spec: mujoco.MjSpec) -> None:
    """Add the kinematic hand (mocap bodies, no collisions) to a world spec."""
    spec.add_material(name="demo_skin", rgba=list(SKIN), specular=0.15, shininess=0.3)
    spec.add_material(name="demo_sleeve", rgba=list(SLEEVE), specular=0.05, shininess=0.1)
    wb = spec.worldbody

    def body(name: str) -> mujoco.MjsBody:
        return wb.add_body(name=name, mocap=True, pos=list(REST.pos))

    def geom(b: mujoco.MjsBody, **kw: object) -> None:
        g = b.add_geom(**kw)
        g.contype, g.conaffinity, g.group = 0, 0, 1

    palm = body(PALM)
    geom(palm, name=PALM, type=mujoco.mjtGeom.mjGEOM_BOX, size=list(PALM_HALF), material="demo_skin")
    for name in (FINGER_A, FINGER_B):
        geom(
            body(name),
            name=name,
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[FINGER_RADIUS, FINGER_HALF, 0],
            material="demo_skin",
        )
    geom(
        body(FOREARM),
        name=FOREARM,
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[FOREARM_RADIUS, FOREARM_HALF, 0],
        material="demo_sleeve",
    )


def set_hand(model: mujoco.MjModel, data: mujoco.MjData, hand: HandPose) -> None:
    """Move the hand's mocap bodies to ``hand``: fingers ``spread`` either side of the grasp point along the hand's
    x axis, the palm just behind it, the forearm towards the shoulder."""
    grasp = np.asarray(hand.palm.pos)
    yaw = quat_yaw(hand.palm.quat)
    across = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    back = np.asarray(SHOULDER) - grasp  # the palm sits behind the grasp point, towards the arm: the part shows
    back[2] = 0.0
    palm = grasp + PALM_BACK * back / max(float(np.linalg.norm(back)), 1e-9)
    poses = {PALM: (palm, hand.palm.quat)}
    for name, sign in ((FINGER_A, 1.0), (FINGER_B, -1.0)):
        poses[name] = (grasp + sign * hand.spread * across - np.array([0, 0, FINGER_DROP]), hand.palm.quat)
    wrist = palm + np.array([0.0, 0.0, PALM_HALF[2]])
    u = np.asarray(SHOULDER) - wrist
    u /= np.linalg.norm(u)
    poses[FOREARM] = (wrist + FOREARM_HALF * u, _z_to(u))
    for name, (pos, quat) in poses.items():
        mocap = int(model.body_mocapid[model.body(name).id])
        data.mocap_pos[mocap] = pos
        data.mocap_quat[mocap] = quat


def part_grip(scene: Scene, part: str, start: Placement) -> Grip:
    """How the hand takes ``part``: fingertips at mid-height, pinching along world x (across the arm); a round
    part across its outer circle (turning with it), any other across its x extent."""
    geo = scene.object(part).solid
    hx, _, _ = bounds(geo)
    height = 0.5 * total_height(geo) + FINGER_DROP + FINGER_HALF + FINGER_RADIUS
    if is_round(geo):
        return Grip(height=height, spread=hx + FINGER_RADIUS, yaw=-quat_yaw(start.quat))
    return Grip(height=height, spread=hx + FINGER_RADIUS, yaw=0.0)


def placement(data: mujoco.MjData, body: str) -> Placement:
    """A body's current world pose."""
    b = data.body(body)
    p, q = b.xpos, b.xquat
    return Placement((float(p[0]), float(p[1]), float(p[2])), (float(q[0]), float(q[1]), float(q[2]), float(q[3])))


def settle_goals(model: mujoco.MjModel, steps: Sequence[Subtask], scene: Scene) -> tuple[Placement, ...]:
    """The assembled pose of each step's part: dropped aligned over its target, in order, settled by physics.

    A gear inserted next to a seated gear it meshes with is turned so that the teeth interleave.
    """
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    goals: list[Placement] = []
    for i, step in enumerate(steps):
        xy, yaw, z_drop = _drop_pose(model, data, step)
        if step.skill == "insert":
            seated = {s.part: g for s, g in zip(steps, goals, strict=False)}
            base_z = float(data.body(step.target).xpos[2])
            yaw = meshing_yaw(scene, step.part, (xy[0], xy[1], base_z), yaw, seated)
        joint = model.joint(f"{step.part}_free")
        adr, vadr = int(joint.qposadr[0]), int(joint.dofadr[0])
        data.qpos[adr : adr + 7] = [xy[0], xy[1], z_drop, *yaw_quat(yaw)]
        data.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(model, data)
        for k in range(int(SETTLE_MAX_S / model.opt.timestep)):
            mujoco.mj_step(model, data)
            if k > 50 and k % 25 == 0 and np.abs(data.qvel).max() < 2e-3:
                break
        goal = placement(data, step.part)
        off = math.dist(goal.pos[:2], xy)
        if off > SEAT_TOLERANCE or goal.pos[2] > z_drop - 0.004:
            raise DemoError(
                f"step {i} ({step}): {step.part} did not seat on {step.target} "
                f"(rest at {tuple(round(v, 4) for v in goal.pos)}, {off * 1000:.1f} mm off the axis)"
            )
        goals.append(goal)
    return tuple(goals)


def _drop_pose(model: mujoco.MjModel, data: mujoco.MjData, step: Subtask) -> tuple[tuple[float, float], float, float]:
    """Where to hold a part before letting go: over the target's axis, just above everything there."""
    target = data.body(step.target)
    xy = (float(target.xpos[0]), float(target.xpos[1]))
    part = data.body(step.part)
    yaw = quat_yaw(tuple(float(v) for v in part.xquat))  # type: ignore[arg-type]
    if step.skill == "place":
        yaw = quat_yaw(tuple(float(v) for v in target.xquat))  # type: ignore[arg-type]
    # the highest shaft or part top under the part: on the drop axis, or anywhere under a plate
    reach = 0.2 if step.skill == "place" else 0.01
    tops = [float(target.xpos[2])]
    for sid in range(model.nsite):
        name = model.site(sid).name
        pos = data.site_xpos[sid]
        if name.endswith("_top") and name != f"{step.part}_top" and math.dist((pos[0], pos[1]), xy) < reach:
            tops.append(float(pos[2]))
    z_drop = max(tops) + DROP_CLEARANCE
    return xy, yaw, z_drop


def _z_to(u: np.ndarray) -> tuple[float, float, float, float]:
    """A quaternion turning +z onto the unit vector ``u``."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, u)
    s, c = float(np.linalg.norm(axis)), float(z @ u)
    if s < 1e-9:
        return (1.0, 0.0, 0.0, 0.0) if c > 0 else (0.0, 1.0, 0.0, 0.0)
    axis /= s
    half = math.atan2(s, c) / 2
    return (math.cos(half), *(float(v) * math.sin(half) for v in axis))  # type: ignore[return-value]
