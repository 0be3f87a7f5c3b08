"""``SimWorld``: one MuJoCo model + data of the gearset, stepped, posed and rendered.

Rendering follows DESIGN.md: no multisampling, no shadows (~35 fps at 640×480 on these machines);
one :class:`mujoco.Renderer` per image size is reused.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from schemas.scene import Scene
from sim.model import DEFAULT_CAMERAS, PANDA_HOME, CameraSpec, SimError, SpecHook, build_model

Pose = tuple[NDArray[np.float64], NDArray[np.float64]]
"""(position (3,), quaternion w, x, y, z (4,)) in the world frame."""

PANDA_JOINTS = tuple(f"joint{i}" for i in range(1, 8))
PANDA_ACTUATORS = tuple(f"actuator{i}" for i in range(1, 8))
HAND_ACTUATOR = "actuator8"
WARNING_CHECK_EVERY = 20
"""``step_physics`` calls between two reads of MuJoCo's warning counters."""
HAND_OPEN_CTRL = 255.0
"""``actuator8`` control that opens the Panda fingers fully (0 closes them)."""


class SimWorld:
    """The simulated gearset: model, data, named poses, physics stepping and camera rendering."""

    def __init__(
        self,
        scene: Scene | None = None,
        *,
        with_robot: bool = True,
        cameras: Sequence[CameraSpec] = DEFAULT_CAMERAS,
        extend: SpecHook | None = None,
    ) -> None:
        """Build the world of ``scene``; ``extend`` adds elements to its spec (see :func:`sim.model.build_spec`)."""
        import mujoco

        if scene is None:
            from specs import load_scene

            scene = load_scene()
        self.scene = scene
        self.with_robot = with_robot
        self.model = build_model(scene, with_robot=with_robot, cameras=cameras, extend=extend)
        self.data = mujoco.MjData(self.model)
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._mj = mujoco
        self._calls = 0
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Back to the scene's initial poses, the arm at home, the hand open, every weld off."""
        mj = self._mj
        mj.mj_resetData(self.model, self.data)
        if self.with_robot:
            for name, q in zip(PANDA_JOINTS, PANDA_HOME, strict=True):
                self.data.joint(name).qpos[0] = q
                self.data.actuator(PANDA_ACTUATORS[PANDA_JOINTS.index(name)]).ctrl[0] = q
            self.data.actuator(HAND_ACTUATOR).ctrl[0] = HAND_OPEN_CTRL
            for side in ("finger_joint1", "finger_joint2"):
                self.data.joint(side).qpos[0] = 0.04
        for i in range(self.model.nu):
            if self.model.actuator(i).name.endswith("_fingers"):
                self.data.ctrl[i] = self.model.actuator_ctrlrange[i][1]
        self.data.eq_active[:] = self.model.eq_active0
        mj.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        """Simulated seconds since the last reset."""
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        """Physics step in seconds."""
        return float(self.model.opt.timestep)

    def step_physics(self, n: int = 1) -> None:
        """Advance physics by ``n`` steps; raise :class:`SimError` once MuJoCo has warned (instability…).

        Warnings are cumulative in MuJoCo, so they are checked every few calls (reading them costs
        as much as a physics step).
        """
        mj = self._mj
        for _ in range(n):
            mj.mj_step(self.model, self.data)
        self._calls += 1
        if self._calls % WARNING_CHECK_EVERY == 0:
            self.check_warnings()

    def check_warnings(self) -> None:
        """Raise :class:`SimError` when MuJoCo has warned since the last reset."""
        found = self.warnings()
        if found:
            raise SimError(f"MuJoCo warned while stepping (t={self.time:.3f}s): {found}")

    def forward(self) -> None:
        """Recompute derived quantities (poses, contacts) after writing the state."""
        self._mj.mj_forward(self.model, self.data)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far, by name (empty when clean)."""
        return {self._mj.mjtWarning(i).name: int(w.number) for i, w in enumerate(self.data.warning) if w.number}

    # ------------------------------------------------------------------ poses
    def body_pose(self, name: str) -> Pose:
        """World pose of a body (copy)."""
        b = self._body(name)
        return self.data.xpos[b].copy(), self.data.xquat[b].copy()

    def site_pose(self, name: str) -> Pose:
        """World pose of a site (copy)."""
        mj = self._mj
        sid = mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_SITE, name)
        if sid < 0:
            raise SimError(f"unknown site {name!r}; sites: {self.names('site')}")
        quat = np.zeros(4)
        mj.mju_mat2Quat(quat, self.data.site_xmat[sid])
        return self.data.site_xpos[sid].copy(), quat

    def set_body_pose(self, name: str, pos: Sequence[float], quat: Sequence[float] | None = None) -> None:
        """Teleport a free body (a part or tool) and zero its velocity; wakes it if asleep."""
        j = self._free_joint(name)
        adr, vadr = self.model.jnt_qposadr[j], self.model.jnt_dofadr[j]
        self.data.qpos[adr : adr + 3] = pos
        if quat is not None:
            q = np.asarray(quat, float)
            self.data.qpos[adr + 3 : adr + 7] = q / np.linalg.norm(q)
        self.data.qvel[vadr : vadr + 6] = 0.0
        self.forward()

    def names(self, kind: str) -> list[str]:
        """Names of one kind of MuJoCo element: body, geom, site, camera, joint, actuator, equality."""
        mj = self._mj
        counts = {
            "body": self.model.nbody,
            "geom": self.model.ngeom,
            "site": self.model.nsite,
            "camera": self.model.ncam,
            "joint": self.model.njnt,
            "actuator": self.model.nu,
            "equality": self.model.neq,
        }
        if kind not in counts:
            raise SimError(f"unknown element kind {kind!r}; valid: {sorted(counts)}")
        obj = getattr(mj.mjtObj, f"mjOBJ_{kind.upper()}")
        return [mj.mj_id2name(self.model, obj, i) or "" for i in range(counts[kind])]

    def _body(self, name: str) -> int:
        mj = self._mj
        b = mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_BODY, name)
        if b < 0:
            raise SimError(f"unknown body {name!r}; bodies: {self.names('body')}")
        return int(b)

    def _free_joint(self, name: str) -> int:
        b = self._body(name)
        j = int(self.model.body_jntadr[b])
        if j < 0 or self.model.jnt_type[j] != self._mj.mjtJoint.mjJNT_FREE:
            raise SimError(f"body {name!r} is not free to move (it is fixed or part of the robot)")
        return j

    # ------------------------------------------------------------------ rendering
    def render(
        self,
        camera: str,
        *,
        depth: bool = False,
        segmentation: bool = False,
        width: int = 640,
        height: int = 480,
    ) -> NDArray[np.generic]:
        """An image from a named camera: RGB uint8 (H, W, 3), depth float32 metres (H, W), or
        segmentation int32 (H, W, 2) with (object id, object type) per pixel (-1 for background).
        """
        mj = self._mj
        if depth and segmentation:
            raise SimError("render either depth or segmentation, not both")
        if mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_CAMERA, camera) < 0:
            raise SimError(f"unknown camera {camera!r}; cameras: {self.names('camera')}")
        r = self._renderer(width, height)
        r.disable_depth_rendering()
        r.disable_segmentation_rendering()
        if depth:
            r.enable_depth_rendering()
        elif segmentation:
            r.enable_segmentation_rendering()
        r.update_scene(self.data, camera=camera)
        r.scene.flags[mj.mjtRndFlag.mjRND_SHADOW] = 0
        r.scene.flags[mj.mjtRndFlag.mjRND_REFLECTION] = 0
        out = r.render()
        if depth:
            return np.asarray(out, dtype=np.float32)
        return np.asarray(out)

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            if self.model.vis.global_.offwidth < width or self.model.vis.global_.offheight < height:
                self.model.vis.global_.offwidth = max(width, self.model.vis.global_.offwidth)
                self.model.vis.global_.offheight = max(height, self.model.vis.global_.offheight)
            self._renderers[key] = self._mj.Renderer(self.model, height=height, width=width)
        return self._renderers[key]

    def close(self) -> None:
        """Free the renderers' GL contexts."""
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()
