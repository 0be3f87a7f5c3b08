"""Hypothesis renders for visual evidence: the scene as it would look from the demonstrator's camera.

The scene spec (part geometry, initial poses, named viewpoints) is prior knowledge a real deployment
also has; which camera filmed a video is not: :mod:`evidence.camera` registers it and sets it here.
:class:`StateRenderer` renders any arrangement of the parts (a :data:`State`) with MuJoCo from that camera,
with the demo video's render settings (no shadows, no multisampling), so an observed still frame can be
compared with "what it would look like if part p had gone to place L".
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

os.environ.setdefault("MUJOCO_GL", "egl")  # before sim.poses imports mujoco (through mink): render headless

from evidence.errors import EvidenceError
from schemas.scene import Scene, SceneObject
from schemas.shapes import bounds, footprint_radius
from sim.poses import planar_point

if TYPE_CHECKING:
    import mujoco

    from sim.model import CameraSpec

FITTED = "fitted"
"""The camera slot a fitted pose (not one of the named cameras) is written into."""


@dataclass(frozen=True)
class PartPose:
    """Where a part rests: its bottom-centre position (m, world frame) and yaw (rad); ``quat`` (w, x, y, z), when
    set, is the full orientation (a part resting tilted) and overrides ``yaw``."""

    x: float
    y: float
    z: float
    yaw: float = 0.0
    quat: tuple[float, float, float, float] | None = None

    def qpos(self) -> list[float]:
        """The free joint's 7 coordinates."""
        q = self.quat or (math.cos(self.yaw / 2), 0.0, 0.0, math.sin(self.yaw / 2))
        return [self.x, self.y, self.z, *q]


SETTLE_MAX_S = 0.6
HIDDEN = PartPose(0.35, 0.0, -1.5)
"""Where a part goes to be out of view: under the floor, hidden by it from any camera above the table (only ever
rendered, never simulated)."""
DROP_CLEARANCE = 0.004

State = Mapping[str, PartPose]
"""Each movable part's pose."""


def initial_state(scene: Scene) -> dict[str, PartPose]:
    """The parts' poses in the scene spec (ω_0)."""
    return {
        o.id: PartPose(o.pose.position[0], o.pose.position[1], o.pose.position[2], o.pose.yaw)
        for o in scene.objects
        if o.kind == "part"
    }


def part_height(scene: Scene, part: str) -> float:
    """A part's height above its bottom face: its main shape's (all gear layers, a plate's thickness, a pin's
    length…), as the relations measure stacking (:func:`schemas.shapes.bounds`)."""
    return bounds(scene.object(part).solid)[2]


def part_reach(scene: Scene, part: str) -> float:
    """Horizontal reach of a part about its origin (the radius of its footprint: tooth tips, a plate's half
    diagonal), m."""
    return footprint_radius(scene.object(part).solid)


AXIS_SPREAD = 0.01
"""Another part counts as under a round part only this close to its axis (m): round parts side by side (gears in
mesh) stand beside each other, not on each other."""


def is_round(scene: Scene, part: str) -> bool:
    """Whether a part's footprint is a disc about its origin (a gear, a pin, a cylinder): turning it about its axis
    changes nothing that matters for where it rests."""
    hx, hy, _ = bounds(scene.object(part).solid)
    return math.isclose(hx, hy) and math.isclose(footprint_radius(scene.object(part).solid), hx)


def spread(scene: Scene, part: str) -> float:
    """How far from a part's axis another part counts as under it: its reach, or :data:`AXIS_SPREAD` when round."""
    return AXIS_SPREAD if is_round(scene, part) else part_reach(scene, part)


def _over(obj: SceneObject, xy: tuple[float, float]) -> bool:
    """Whether ``xy`` lies over the main shape's footprint of a fixed object (its bounding rectangle, turned)."""
    hx, hy, _ = bounds(obj.solid)
    dx, dy = xy[0] - obj.pose.position[0], xy[1] - obj.pose.position[1]
    c, s = math.cos(obj.pose.yaw), math.sin(obj.pose.yaw)
    return abs(c * dx + s * dy) <= hx and abs(-s * dx + c * dy) <= hy


def fixed_top(obj: SceneObject, xy: tuple[float, float]) -> float | None:
    """The height a part lowered at ``xy`` meets on a fixed object: the foot of its peg when ``xy`` is on a peg's
    axis (the part's hole goes over the peg), else its main top; None when ``xy`` is not over it."""
    if not _over(obj, xy):
        return None
    for peg in obj.pegs():
        x, y = planar_point(obj.pose.position, obj.pose.yaw, peg.position)
        if math.hypot(x - xy[0], y - xy[1]) <= peg.radius:
            return obj.pose.position[2] + peg.position[2]
    return obj.pose.position[2] + bounds(obj.solid)[2]


def rest_height(scene: Scene, part: str, xy: tuple[float, float], state: State, through: str | None = None) -> float:
    """Where ``part`` comes to rest when lowered at ``xy``: on the highest other part under it (on the same axis
    for a round part, anywhere under its footprint else, :func:`spread`), else on what a fixed object offers there
    (:func:`fixed_top`; not ``through``, whose hole a pin passes), else on the table (z = 0)."""
    z = 0.0
    for o in scene.objects:
        top = fixed_top(o, xy) if o.kind == "fixed" and o.id != through else None
        if top is not None:
            z = max(z, top)
    reach = spread(scene, part)
    for other, pose in state.items():
        if other != part and math.hypot(pose.x - xy[0], pose.y - xy[1]) < reach:
            z = max(z, pose.z + part_height(scene, other))
    return z


class StateRenderer:
    """Renders arrangements of the parts from one camera of the scene's world (parts-only model)."""

    def __init__(self, scene: Scene, width: int, height: int, camera: str | CameraSpec = "demo") -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import mujoco

        from sim.errors import SimError
        from sim.model import CameraSpec, build_model, demonstration_cameras

        self._mj = mujoco
        try:
            self.cameras: tuple[CameraSpec, ...] = demonstration_cameras(scene)
            """The named cameras: the world's own and the scene's viewpoints."""
            self.model: mujoco.MjModel = build_model(
                scene, with_robot=False, cameras=(*self.cameras, CameraSpec(FITTED, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)))
            )
        except SimError as exc:
            raise EvidenceError(str(exc)) from None
        self.camera = "demo"
        if isinstance(camera, CameraSpec):
            self.set_camera(camera)
        else:
            self.use_camera(camera)
        self.model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)  # settle() writes qpos every step
        self.model.vis.global_.offwidth = max(width, self.model.vis.global_.offwidth)
        self.model.vis.global_.offheight = max(height, self.model.vis.global_.offheight)
        self.data = mujoco.MjData(self.model)
        self.parts = tuple(o.id for o in scene.objects if o.kind == "part")
        self._reach = {p: spread(scene, p) for p in self.parts}
        self._adr = {p: int(self.model.joint(f"{p}_free").qposadr[0]) for p in self.parts}
        dof = {p: int(self.model.joint(f"{p}_free").dofadr[0]) for p in self.parts}
        self._dof = {p: slice(d, d + 6) for p, d in dof.items()}
        self.renderer = mujoco.Renderer(self.model, height, width)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0

    def camera_spec(self, name: str) -> CameraSpec:
        """The named camera ``name``; :class:`EvidenceError` lists the valid names."""
        for c in self.cameras:
            if c.name == name:
                return c
        raise EvidenceError(f"unknown camera {name!r}; valid: {[c.name for c in self.cameras]}")

    def use_camera(self, name: str) -> None:
        """Render from the named camera ``name`` from now on."""
        self.camera_spec(name)
        self.camera = name

    def set_camera(self, spec: CameraSpec) -> None:
        """Render from the pose ``spec`` (any position, target and field of view) from now on."""
        from sim.model import look_at

        cam = self.model.camera(FITTED).id
        self.model.cam_pos[cam] = spec.pos
        self.model.cam_quat[cam] = look_at(spec.pos, spec.target)
        self.model.cam_fovy[cam] = spec.fovy
        self.camera = FITTED

    def render(self, state: State) -> NDArray[np.uint8]:
        """RGB (H×W×3) of the parts at ``state``; parts missing from it keep their model poses."""
        mj = self._mj
        self.data.qpos[:] = self.model.qpos0
        for part, pose in state.items():
            a = self._adr[part]
            self.data.qpos[a : a + 7] = [
                pose.x,
                pose.y,
                pose.z,
                math.cos(pose.yaw / 2),
                0.0,
                0.0,
                math.sin(pose.yaw / 2),
            ]
        mj.mj_kinematics(self.model, self.data)
        mj.mj_camlight(self.model, self.data)
        self.renderer.update_scene(self.data, camera=self.camera)
        return np.asarray(self.renderer.render())

    def _camera_frame(self) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """The current camera's position, rotation (columns: x right, y up, z backwards) and focal length in pixels."""
        mj = self._mj
        mj.mj_kinematics(self.model, self.data)
        mj.mj_camlight(self.model, self.data)
        cam = self.model.camera(self.camera)
        origin = np.asarray(self.data.cam_xpos[cam.id], float)
        rot = np.asarray(self.data.cam_xmat[cam.id], float).reshape(3, 3)
        f = 0.5 * self.renderer.height / math.tan(math.radians(float(self.model.cam_fovy[cam.id])) / 2)
        return origin, rot, f

    def pixel_to_plane(self, u: float, v: float, z: float) -> tuple[float, float] | None:
        """The world xy where the ray through pixel (u right, v down) of the camera meets the plane at height z."""
        origin, rot, f = self._camera_frame()
        h, w = self.renderer.height, self.renderer.width
        ray = rot @ np.array([(u + 0.5 - w / 2) / f, -(v + 0.5 - h / 2) / f, -1.0])  # MuJoCo cameras look down -z
        if abs(ray[2]) < 1e-9:
            return None
        t = (z - origin[2]) / ray[2]
        if t <= 0:
            return None
        hit = origin + t * ray
        return float(hit[0]), float(hit[1])

    def project(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Pixel coordinates (u right, v down; N×2) of world points (N×3) in the current camera; points behind the
        camera come out as NaN."""
        origin, rot, f = self._camera_frame()
        h, w = self.renderer.height, self.renderer.width
        local = (np.asarray(points, float) - origin) @ rot  # camera frame: x right, y up, looking down -z
        depth = -local[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = f * local[:, 0] / depth + w / 2 - 0.5
            v = -f * local[:, 1] / depth + h / 2 - 0.5
        out = np.column_stack([u, v])
        out[depth <= 1e-6] = np.nan
        return out

    def settle(self, state: State, part: str, pose: PartPose, max_s: float = SETTLE_MAX_S) -> PartPose:
        """Where ``part`` comes to rest when let go at ``pose``'s xy and yaw, just above every shaft or part top
        under it, with the others held at ``state``, by physics (a plate laid on one gear tilts)."""
        mj = self._mj
        data = mj.MjData(self.model)
        data.qpos[:] = self.model.qpos0
        for other, p in state.items():
            if other != part:
                data.qpos[self._adr[other] : self._adr[other] + 7] = p.qpos()
        a = self._adr[part]
        data.qpos[a : a + 7] = PartPose(pose.x, pose.y, -1.0, pose.yaw, pose.quat).qpos()  # out of the way
        mj.mj_kinematics(self.model, data)
        reach = self._reach[part]
        tops = [pose.z]
        for sid in range(self.model.nsite):
            name = self.model.site(sid).name
            xyz = data.site_xpos[sid]
            if name.endswith("_top") and name != f"{part}_top" and math.hypot(xyz[0] - pose.x, xyz[1] - pose.y) < reach:
                tops.append(float(xyz[2]))
        data.qpos[a : a + 7] = PartPose(pose.x, pose.y, max(tops) + DROP_CLEARANCE, pose.yaw, pose.quat).qpos()
        held = {o: data.qpos[self._adr[o] : self._adr[o] + 7].copy() for o in state if o != part}
        mj.mj_forward(self.model, data)
        for k in range(int(max_s / self.model.opt.timestep)):
            mj.mj_step(self.model, data)
            for o, q in held.items():  # the others stay where the belief has them
                data.qpos[self._adr[o] : self._adr[o] + 7] = q
                data.qvel[self._dof[o]] = 0.0
            if k > 50 and k % 25 == 0 and float(np.abs(data.qvel[self._dof[part]]).max()) < 2e-3:
                break
        q = data.qpos[a : a + 7]
        quat = (float(q[3]), float(q[4]), float(q[5]), float(q[6]))
        return PartPose(float(q[0]), float(q[1]), float(q[2]), pose.yaw, quat)

    def close(self) -> None:
        """Free the GL context."""
        self.renderer.close()

    def __enter__(self) -> StateRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
