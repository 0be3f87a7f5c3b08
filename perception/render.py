"""Rendering for perception: segmentation and metric depth from one draw of a fixed MuJoCo camera.

:func:`coarse_robot` makes a render copy of a model in which the robot is drawn by its collision hulls
(the render is what costs; the arm only occludes). Robots are recognised by their root bodies
(:data:`perception.masks.ROBOT_ROOTS`): the Menagerie Panda of the MuJoCo plant and franky-sim's FR3.
"""

from __future__ import annotations

import copy
import os
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from perception.masks import ROBOT_ROOTS, PerceptionError
from perception.pose import CameraModel

if TYPE_CHECKING:
    import mujoco

VISUAL_GROUP, COLLISION_GROUP, HIDDEN_GROUP = 2, 3, 5
"""Menagerie's geom groups: visual meshes (drawn by default), collision geoms (hidden); 5 is drawn by no one."""


def coarse_robot(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` for perception renders, in which the robot's collision geoms are drawn instead
    of its visual meshes. It renders the same ``MjData`` (only the geom groups differ)."""
    out = copy.deepcopy(model)
    names = [out.body(i).name for i in range(out.nbody)]
    roots = {int(out.body_rootid[i]) for i, n in enumerate(names) if n in ROBOT_ROOTS}
    swap = {VISUAL_GROUP: HIDDEN_GROUP, COLLISION_GROUP: VISUAL_GROUP}
    for g in range(out.ngeom):
        if int(out.body_rootid[int(out.geom_bodyid[g])]) in roots:
            group = int(out.geom_group[g])
            out.geom_group[g] = swap.get(group, group)
    return out


class DepthSegRenderer:
    """Segmentation (geom ids) and metric depth from one draw of a fixed camera."""

    def __init__(self, model: mujoco.MjModel, camera: str, width: int, height: int) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import mujoco

        self._mj = mujoco
        self.model = model
        cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam_id < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise PerceptionError(f"unknown camera {camera!r}; cameras: {names}")
        self.cam_id = int(cam_id)
        model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
        model.vis.global_.offheight = max(height, model.vis.global_.offheight)
        self.width, self.height = width, height
        self._gl = mujoco.GLContext(width, height)
        self._gl.make_current()
        self._ctx = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._ctx)
        self._ctx.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=10000)
        self._opt = mujoco.MjvOption()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = self.cam_id
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._depth = np.empty((height, width), np.float32)

    def camera_model(self, data: mujoco.MjData) -> CameraModel:
        """The pinhole model of the camera now (intrinsics from fovy and the render size)."""
        return CameraModel(
            width=self.width,
            height=self.height,
            fovy=float(self.model.cam_fovy[self.cam_id]),
            pos=data.cam_xpos[self.cam_id].copy(),
            rot=data.cam_xmat[self.cam_id].reshape(3, 3).copy(),
        )

    def render(
        self, data: mujoco.MjData, *, segmentation: bool = True
    ) -> tuple[NDArray[np.int32] | None, NDArray[np.float32]]:
        """(segmentation (H, W, 2) as (geom id, type) with −1 for background, depth (H, W) in metres); with
        ``segmentation=False`` only the depth buffer is read back (the id colours stay the cheapest shading)."""
        mj = self._mj
        self._gl.make_current()
        mj.mjv_updateScene(self.model, data, self._opt, None, self._cam, mj.mjtCatBit.mjCAT_ALL.value, self._scene)
        flags = self._scene.flags
        flags[mj.mjtRndFlag.mjRND_SHADOW] = 0
        flags[mj.mjtRndFlag.mjRND_REFLECTION] = 0
        flags[mj.mjtRndFlag.mjRND_SEGMENT] = 1
        flags[mj.mjtRndFlag.mjRND_IDCOLOR] = 1
        mj.mjr_render(self._rect, self._scene, self._ctx)
        mj.mjr_readPixels(self._rgb if segmentation else None, self._depth, self._rect, self._ctx)
        return (self._segmentation() if segmentation else None), self._metric_depth()

    def _segmentation(self) -> NDArray[np.int32]:
        rgb = np.flipud(self._rgb).astype(np.int32)
        segid = rgb[..., 0] + (rgb[..., 1] << 8) + (rgb[..., 2] << 16)
        n = self._scene.ngeom
        lut = np.full((n + 1, 2), -1, np.int32)
        geoms = self._scene.geoms
        for i in range(n):
            g = geoms[i]
            if g.segid >= 0:
                lut[g.segid + 1] = (g.objid, g.objtype)
        return np.asarray(lut[np.clip(segid, 0, n)], np.int32)

    def _metric_depth(self) -> NDArray[np.float32]:
        extent = self.model.stat.extent
        near = np.float32(self.model.vis.map.znear * extent)
        far = np.float32(self.model.vis.map.zfar * extent)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        c, d = np.float32(-0.5) * c - np.float32(0.5), np.float32(-0.5) * d
        raw = np.flipud(self._depth).astype(np.float64)
        return (d / (raw + c)).astype(np.float32)

    def close(self) -> None:
        """Free the GL context."""
        self._gl.make_current()
        self._ctx.free()
        self._gl.free()
