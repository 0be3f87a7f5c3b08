"""Randomized views of a scene's parts in MuJoCo, for training the learned matcher and for the matching study.

A trial places the parts at random positions and yaws on the free table area (with clearance),
jitters the lights and the camera pose, sometimes poses the arm between the camera and a part
(partial occlusion), renders RGB + depth with D435-like noise, and keeps the simulator's
segmentation only as ground truth for scoring and for labelling training crops.
With a :class:`.clutter.ClutterConfig` the views are cluttered (distractor objects, touching parts,
more occlusion, tinted lights; see :mod:`.clutter`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from matching.base import part_names
from matching.detect import Camera
from matching.placement import TrialConfig, sample_layout
from schemas.scene import Scene

if TYPE_CHECKING:
    from matching.clutter import ClutterConfig, Distractor, DistractorPool

CAMERA = "realsense"
WIDTH, HEIGHT = 640, 480
DISTRACTOR_LABEL = -2
"""Ground-truth label of pixels showing a distractor (a non-part object of a cluttered view)."""


@dataclass(frozen=True)
class Capture:
    """One rendered RGB-D view with its ground truth."""

    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    camera: Camera
    labels: NDArray[np.int32]
    """Per pixel: index into ``names`` of the part seen there, :data:`DISTRACTOR_LABEL` (-2) where a
    distractor is seen (cluttered views only), -1 elsewhere (ground truth only)."""
    names: tuple[str, ...]
    occluded: str | None

    @property
    def distractor(self) -> NDArray[np.bool_]:
        """Pixels showing a distractor (all False in a plain view)."""
        return np.asarray(self.labels == DISTRACTOR_LABEL, np.bool_)


class TrialWorld:
    """The scene's SimWorld (with the Panda) restaged for each randomized view.

    With ``clutter`` the world also holds a pool of distractor bodies and every view is cluttered;
    without it no distractor exists and the views are the plain ones.
    """

    def __init__(self, scene: Scene, cfg: TrialConfig | None = None, clutter: ClutterConfig | None = None) -> None:
        from sim.world import SimWorld

        self.scene = scene
        self.cfg = cfg or TrialConfig()
        self.clutter = clutter
        self._pool: DistractorPool | None = None
        if clutter is None:
            self.world = SimWorld(scene, with_robot=True)
        else:
            from functools import partial

            from matching.clutter import add_distractor_pool

            self.world = SimWorld(scene, with_robot=True, extend=partial(add_distractor_pool, size=clutter.pool))
        import mujoco

        self._mj = mujoco
        m = self.world.model
        self._cam = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA)
        self._cam0 = (m.cam_pos[self._cam].copy(), m.cam_quat[self._cam].copy(), float(m.cam_fovy[self._cam]))
        self._light0 = (m.light_pos.copy(), m.light_diffuse.copy())
        self._names = part_names(scene)
        body_of = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n): i for i, n in enumerate(self._names)}
        self._geom_label = np.full(m.ngeom + 1, -1, np.int32)
        for g in range(m.ngeom):
            self._geom_label[g] = body_of.get(int(m.geom_bodyid[g]), -1)
        if clutter is not None:
            from matching.clutter import DistractorPool

            self._pool = DistractorPool(self.world, clutter.pool)
            self._geom_label[self._pool.geom_ids] = DISTRACTOR_LABEL
        self._home = self.world.data.qpos.copy()

    def capture(self, seed: int) -> Capture:
        """Stage and render the randomized view of ``seed`` (deterministic; cluttered with a clutter config)."""
        rng = np.random.default_rng(seed)
        if self.clutter is not None:
            return self._capture_cluttered(rng, self.clutter)
        cfg = self.cfg
        w = self.world
        layout = sample_layout(self.scene, rng, cfg)
        self._jitter(rng)
        # the reset's full forward pass is what places the (static, world-mounted) camera: with sleeping
        # enabled, a later mj_forward does not recompute a world camera after its model pose changed
        w.reset()
        for name, (x, y, yaw) in layout.items():
            w.set_body_pose(name, (x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
        occluded = None
        if rng.random() < cfg.occlusion_probability:
            occluded = self._occlude(rng, layout)
        return self.shoot(rng, occluded)

    def _capture_cluttered(self, rng: np.random.Generator, clutter: ClutterConfig) -> Capture:
        from matching.clutter import sample_parts, tinted_lights

        w = self.world
        layout = sample_parts(self.scene, rng, self.cfg, clutter)
        self._jitter(rng)  # the plain camera jitter: the detector's calibration stays honest
        w.model.light_diffuse[:] = tinted_lights(self._light0[1], rng, clutter)
        w.reset()  # places the jittered camera (see capture)
        for name, (x, y, yaw) in layout.items():
            w.set_body_pose(name, (x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
        self._stage_distractors(rng, layout, clutter)
        occluded = None
        if rng.random() < clutter.occlusion_probability:
            occluded = self._occlude(rng, layout)
        return self.shoot(rng, occluded)

    def _stage_distractors(
        self, rng: np.random.Generator, layout: dict[str, tuple[float, float, float]], clutter: ClutterConfig
    ) -> None:
        """Place a view's distractors so that each part keeps ``clutter.min_visible`` of its pixels
        (a few redraws; else the draw that hides least)."""
        from matching.clutter import sample_distractors

        assert self._pool is not None  # built with the clutter config
        self._pool.hide()
        counts0 = self._part_pixels()
        best: tuple[float, list[Distractor]] = (-1.0, [])
        for _ in range(8):
            drawn = sample_distractors(self.scene, rng, self.cfg, clutter, layout)
            self._pool.stage(drawn)
            share = float((self._part_pixels() / np.maximum(counts0, 1)).min())
            if share >= clutter.min_visible:
                return
            if share > best[0]:
                best = (share, drawn)
        self._pool.stage(best[1])

    def _part_pixels(self) -> NDArray[np.int64]:
        seen = self._labels()
        return np.bincount(seen[seen >= 0], minlength=len(self._names))

    def shoot(self, rng: np.random.Generator, occluded: str | None = None) -> Capture:
        """Render the current staging with camera noise (after :meth:`capture` or manual posing)."""
        cfg = self.cfg
        w = self.world
        rgb = np.asarray(w.render(CAMERA, width=WIDTH, height=HEIGHT), np.float64)
        depth = np.asarray(w.render(CAMERA, depth=True, width=WIDTH, height=HEIGHT), np.float64)
        labels = self._labels()
        rgb8 = np.clip(rgb + rng.normal(0, cfg.rgb_noise, rgb.shape), 0, 255).astype(np.uint8)
        depth = depth + rng.normal(0, 1, depth.shape) * cfg.depth_noise * depth**2
        depth32 = (np.round(depth / 0.001) * 0.001).astype(np.float32)
        return Capture(rgb8, depth32, self.camera(), labels, self._names, occluded)

    def camera(self) -> Camera:
        """The calibrated camera of the current staging."""
        m, d = self.world.model, self.world.data
        fy = 0.5 * HEIGHT / math.tan(math.radians(float(m.cam_fovy[self._cam])) / 2)
        rot = d.cam_xmat[self._cam].reshape(3, 3)
        px, py, pz = (float(v) for v in d.cam_xpos[self._cam])
        return Camera(
            width=WIDTH,
            height=HEIGHT,
            fx=fy,
            fy=fy,
            cx=WIDTH / 2,
            cy=HEIGHT / 2,
            position=(px, py, pz),
            rotation=tuple(tuple(float(v) for v in row) for row in rot),
        )

    def _labels(self) -> NDArray[np.int32]:
        seg = np.asarray(self.world.render(CAMERA, segmentation=True, width=WIDTH, height=HEIGHT))
        geom = int(self._mj.mjtObj.mjOBJ_GEOM)
        ids = np.where(seg[..., 1] == geom, seg[..., 0], -1)
        return np.where(ids >= 0, self._geom_label[ids], -1).astype(np.int32)

    def _jitter(self, rng: np.random.Generator) -> None:
        cfg = self.cfg
        m = self.world.model
        pos0, quat0, fovy0 = self._cam0
        m.cam_pos[self._cam] = pos0 + rng.normal(0, cfg.camera_shift, 3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = math.radians(rng.uniform(-cfg.camera_tilt_deg, cfg.camera_tilt_deg))
        dq = np.array([math.cos(angle / 2), *(math.sin(angle / 2) * axis)])
        q = np.zeros(4)
        self._mj.mju_mulQuat(q, dq, quat0)
        m.cam_quat[self._cam] = q
        m.cam_fovy[self._cam] = fovy0 + rng.uniform(-cfg.fovy_jitter_deg, cfg.fovy_jitter_deg)
        lp, ld = self._light0
        m.light_pos[:] = lp + rng.uniform(-cfg.light_shift, cfg.light_shift, lp.shape)
        m.light_diffuse[:] = ld * rng.uniform(*cfg.light_scale)

    def _occlude(self, rng: np.random.Generator, layout: dict[str, tuple[float, float, float]]) -> str | None:
        """Pose the hand between the camera and one part so that part is partly hidden."""
        base = self._labels()
        counts0 = np.bincount(base[base >= 0], minlength=len(self._names))
        for _ in range(4):
            name = self._names[int(rng.integers(len(self._names)))]
            x, y, _ = layout[name]
            cam = np.asarray(self.camera().position)
            part = np.array([x, y, 0.01])
            h = rng.uniform(0.09, 0.16)
            t = (h - part[2]) / (cam[2] - part[2])
            target = part + t * (cam - part)
            ray = (cam - part)[:2] / np.linalg.norm((cam - part)[:2])
            side = np.array([-ray[1], ray[0], 0.0]) * rng.uniform(-0.04, 0.04)
            if not self._reach(target + side):
                continue
            seen = self._labels()
            counts = np.bincount(seen[seen >= 0], minlength=len(self._names))
            frac = counts / np.maximum(counts0, 1)
            if frac.min() >= self.cfg.min_visible and not self._split_any(seen):
                return name if frac[self._names.index(name)] < 0.98 else None
        self.home_arm()
        return None

    def _split_any(self, labels: NDArray[np.int32]) -> bool:
        """True when the arm cuts some part's visible region in two (partial occlusion means one region)."""
        import cv2

        kernel = np.ones((3, 3), np.uint8)
        for k in range(len(self._names)):
            region = cv2.morphologyEx((labels == k).astype(np.uint8), cv2.MORPH_OPEN, kernel)
            _, _, stats, _ = cv2.connectedComponentsWithStats(region, connectivity=4)
            if int((stats[1:, cv2.CC_STAT_AREA] >= 60).sum()) > 1:
                return True
        return False

    def home_arm(self) -> None:
        """Put the arm back at its home configuration (out of the camera's view of the table)."""
        from sim.world import PANDA_JOINTS

        for j in PANDA_JOINTS:
            self.world.data.joint(j).qpos[0] = self._home[self.world.model.joint(j).qposadr[0]]
        self.world.forward()

    def _reach(self, target: NDArray[np.float64]) -> bool:
        """Least-squares IK: put the ``tcp`` site at ``target`` pointing down. True when close."""
        from scipy.optimize import least_squares

        from sim.world import PANDA_JOINTS

        mj, m, d = self._mj, self.world.model, self.world.data
        adr = [int(m.joint(j).qposadr[0]) for j in PANDA_JOINTS]
        lo = np.array([m.joint(j).range[0] for j in PANDA_JOINTS])
        hi = np.array([m.joint(j).range[1] for j in PANDA_JOINTS])
        site = mj.mj_name2id(m, mj.mjtObj.mjOBJ_SITE, "tcp")
        q0 = np.clip(self._home[adr], lo + 1e-3, hi - 1e-3)
        q0[0] = math.atan2(target[1], target[0])

        def resid(q: NDArray[np.float64]) -> NDArray[np.float64]:
            d.qpos[adr] = q
            mj.mj_kinematics(m, d)
            zaxis = d.site_xmat[site].reshape(3, 3)[:, 2]
            return np.concatenate([d.site_xpos[site] - target, 0.05 * (zaxis - [0.0, 0.0, -1.0])])

        sol = least_squares(resid, q0, bounds=(lo, hi), max_nfev=200)
        resid(sol.x)
        self.world.forward()
        return bool(np.linalg.norm(d.site_xpos[site] - target) < 0.01)

    def close(self) -> None:
        """Free the renderer."""
        self.world.close()


def mask_truth(labels: NDArray[np.int32], names: tuple[str, ...], pixels: NDArray[np.bool_]) -> str | None:
    """The part a mask shows: the majority ground-truth label of its pixels.

    None when fewer than half its pixels show a part: mostly table, arm or distractor
    (:data:`DISTRACTOR_LABEL` is negative, so a distractor's mask is never a part)."""
    lab = labels[pixels]
    lab = lab[lab >= 0]
    if lab.size < 0.5 * pixels.sum():
        return None
    return names[int(np.bincount(lab).argmax())]


def truth(detection_masks: tuple[tuple[int, NDArray[np.bool_]], ...], capture: Capture) -> dict[int, str | None]:
    """Ground truth name per mask number."""
    return {num: mask_truth(capture.labels, capture.names, px) for num, px in detection_masks}
