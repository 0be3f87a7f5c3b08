"""The perception runtime on the simulated camera: render → M1 (masks + tracker) → M2 (poses) → UpdateState.

:class:`PerceptionRuntime` renders only what perception needs — depth (and the segmentation where the
ablation reads it) from the RGB-D camera, in *one* render pass at 320×240, with the Panda drawn by its
collision hulls (:func:`coarse_robot`) — adds depth noise, segments, tracks and estimates poses. It is
also a ``PoseSource`` for the skills (:meth:`PerceptionRuntime.pose`) and serves ``retrieve_pose``.

M1 (``PerceptionConfig.m1``, default :data:`schemas.execution.DEFAULT_M1`) is ``"depth"``: masks from the depth
image alone, by the matching stage's detector (:func:`perception.detected.detected_frame`), as a real camera
allows; or ``"segmentation"``: masks from the renderer's segmentation buffer plus seeded errors
(:class:`perception.masks.MaskGenerator`) — ground truth no camera has.

The tracker's names come from the approved match of the matching stage, carried onto the first
frame's masks by 3-D position (:func:`perception.seeding.transfer_match`). When no matching stage ran,
:func:`spec_prior_match` seeds it by assigning the first frame's masks to the scene spec's initial part
poses (nearest, Hungarian): the "spec prior" seed.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from perception.camera import CameraSource, RenderedCamera
from perception.detected import detected_frame
from perception.masks import InstanceFrame, MaskConfig, MaskGenerator, MaskTruth, PerceptionError, layout_from_model
from perception.pose import DepthNoise, PoseConfig, PoseEstimate, PoseEstimates, PoseEstimator
from perception.render import coarse_robot
from perception.seeding import transfer_match
from perception.tracker import MaskObservation, Tracker, TrackerConfig
from perception.update_state import (
    RuleMemory,
    UpdateRules,
    action_parts,
    confirm,
    trusted,
    update_memory,
    update_state,
)
from perception.vacancy import vacated
from schemas.bt import Action
from schemas.execution import DEFAULT_M1, M1, M1_CHOICES
from schemas.match import MaskMatch, MatchResult
from schemas.scene import Pose, Scene
from schemas.world import WorldState

if TYPE_CHECKING:
    from sim.view import WorldView

PoseTuple = tuple[NDArray[np.float64], NDArray[np.float64]]


@dataclass(frozen=True)
class PerceptionConfig:
    """Everything perception can be tuned by; the defaults are the documented noise levels."""

    m1: M1 = DEFAULT_M1
    """M1's masks from depth alone (as on hardware) or from the rendered segmentation (see ``DEFAULT_M1``)."""
    camera: str = "realsense"
    width: int = 320
    height: int = 240
    seed: int = 0
    masks: MaskConfig = field(default_factory=MaskConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    pose: PoseConfig = field(default_factory=PoseConfig)
    depth_noise: DepthNoise = field(default_factory=DepthNoise)
    rules: UpdateRules = field(default_factory=UpdateRules)
    coarse_robot: bool = True
    """Draw the Panda by its collision hulls (3 k triangles, not 135 k): the render is what costs here,
    and the arm only occludes (its hulls are a little larger than its visual meshes: occlusion errs safe)."""
    pose_scope: Literal["all", "action"] = "all"
    """M2 for every tracked object each frame ("all", cheap here) or only the current action's parts."""

    def __post_init__(self) -> None:
        if self.m1 not in M1_CHOICES:
            raise PerceptionError(f"unknown M1 {self.m1!r}; valid: {list(M1_CHOICES)}")

    @classmethod
    def noiseless(cls, **kw: object) -> PerceptionConfig:
        """Perfect masks and depth (for tests that isolate one effect)."""
        base = cls(masks=MaskConfig.perfect(), depth_noise=DepthNoise(sigma_per_m2=0.0, invalid_p=0.0))
        return _replace(base, **kw)


def _replace(cfg: PerceptionConfig, **kw: object) -> PerceptionConfig:
    return replace(cfg, **kw)  # type: ignore[arg-type]


class PerceptionRuntime:
    """M1 + M2 + UpdateState on a world's RGB-D camera (the MuJoCo plant's, or the mirrored Franka simulator's)."""

    def __init__(
        self,
        world: WorldView | None,
        scene: Scene | None = None,
        match: MatchResult | None = None,
        config: PerceptionConfig | None = None,
        *,
        first_frame: InstanceFrame | None = None,
        camera: CameraSource | None = None,
    ) -> None:
        """``camera``: where frames come from (default: the world's own RGB-D camera, rendered). Without a
        world (a real cell) give ``scene`` and ``camera``. ``config.m1`` picks the masks' source; the
        segmentation ablation needs a simulated world and frames that carry a segmentation."""
        if world is None and (scene is None or camera is None):
            raise PerceptionError("perception without a simulated world needs the scene spec and a camera source")
        self.world = world
        self.scene = scene or world.scene  # type: ignore[union-attr]
        self.config = config or PerceptionConfig()
        cfg = self.config
        if camera is None:
            assert world is not None
            model = coarse_robot(world.model) if cfg.coarse_robot else world.model
            segmented = cfg.m1 == "segmentation"  # the depth M1 reads only the depth buffer back
            camera = RenderedCamera(world, model, cfg.camera, cfg.width, cfg.height, segmentation=segmented)
        self.source = camera
        self._rng = np.random.default_rng(cfg.seed)
        self._masks: MaskGenerator | None = None
        if cfg.m1 == "segmentation":
            if world is None:
                raise PerceptionError(
                    "M1 'segmentation' reads the simulator's segmentation: it needs a simulated world"
                )
            layout = layout_from_model(world.model, self.scene, cfg.masks.kinds)
            self._masks = MaskGenerator(layout, cfg.masks, seed=cfg.seed + 1)
        self.camera = camera.capture().camera
        self.estimator = PoseEstimator(self.scene, self.camera, cfg.pose)
        self.memory = RuleMemory()
        self._moved_at: dict[str, float] = {}
        self._moving: frozenset[str] = frozenset()
        if first_frame is None:
            first_frame, self.first_truth = self.frame(errors=False)
        self.first_frame = first_frame
        self.approved = match
        """The matching stage's answer this runtime was seeded from (``None``: the spec prior)."""
        self.match = (
            transfer_match(match, first_frame, self.camera)
            if match is not None
            else spec_prior_match(self.scene, first_frame, self.estimator)
        )
        self.tracker = Tracker(self.match, first_frame, cfg.tracker)
        self.last: tuple[MaskObservation, PoseEstimates] | None = None
        self.last_truth: MaskTruth | None = None
        """What the last frame's masks really showed: for tests and benchmarks only, never read here."""

    # ------------------------------------------------------------------ frames
    def frame(self, *, errors: bool = True) -> tuple[InstanceFrame, MaskTruth]:
        """Take and segment one frame at the world's current time (no tracking).

        M1 "depth": the detector's masks on the depth image, with the sensor's noise added where the frame
        is a render (a real camera brings its own), touching parts told apart by their last poses at rest.
        M1 "segmentation": the ablation's masks."""
        shot = self.source.capture()
        if self.config.m1 == "depth":
            if self.world is not None:
                shot = replace(shot, depth=self.config.depth_noise.apply(shot.depth, self._rng))
            return detected_frame(shot, self.scene, self._at_rest())
        if shot.segmentation is None:
            raise PerceptionError("M1 'segmentation' needs frames with a rendered segmentation; this camera has none")
        return self.segment(shot.segmentation, shot.depth, shot.t, errors=errors)

    def _at_rest(self) -> dict[str, PoseEstimate]:
        """The last trusted estimate of each part the robot neither carries nor moved since (its belief of the
        parts at rest): the depth M1 tells touching parts apart by their footprints there."""
        return {
            n: e
            for n, e in self.memory.previous.items()
            if n not in self._moving and e.t > self._moved_at.get(n, -math.inf)
        }

    def segment(
        self, seg: NDArray[np.int32], depth: NDArray[np.float32], t: float, *, errors: bool = True
    ) -> tuple[InstanceFrame, MaskTruth]:
        """Masks of a rendered (segmentation, depth) pair, and the depth with sensor noise."""
        if self._masks is None:
            raise PerceptionError("segmenting a rendered frame needs the simulated world's model")
        frame, truth = self._masks.generate(seg, depth, t, errors=errors)
        # depth noise only where perception reads depth (the masks' pixels)
        width = depth.shape[1]
        where = [np.flatnonzero(m.pixels[m.bbox[1] : m.bbox[3]]) + m.bbox[1] * width for m in frame.masks]
        idx = np.concatenate(where) if where else np.zeros(0, np.intp)
        noisy = self.config.depth_noise.apply(depth, self._rng, idx)
        return InstanceFrame(t=frame.t, masks=frame.masks, depth=noisy), truth

    def observe(self, now: float | None = None, action: Action | None = None) -> tuple[MaskObservation, PoseEstimates]:
        """One perception frame: M1 (tracked masks) and M2 (poses; of the action's parts when scoped)."""
        frame, truth = self.frame()
        if now is not None:
            frame = InstanceFrame(t=now, masks=frame.masks, depth=frame.depth)
        m1 = self.tracker.update(frame)
        if self.config.pose_scope == "action":
            names: Collection[str] = action_parts(action, self.scene)
        else:
            names = self.tracker.names
        m2: PoseEstimates = {n: self._estimate(m1, n) for n in names}
        self.last, self.last_truth = (m1, m2), truth
        return m1, m2

    def _estimate(self, m1: MaskObservation, name: str) -> PoseEstimate | None:
        track = m1.tracks.get(name)
        if track is None or track.mask is None or track.suspect:
            return None  # not seen, or seen through a mask that likely covers a neighbour too
        return self.estimator.estimate(name, track.mask, m1.frame.depth, m1.t)

    def update_state(
        self, state: WorldState, action: Action | None, now: float | None = None, *, moving: Collection[str] = ()
    ) -> WorldState:
        """Observe a frame and apply the three rules: ω^t from ω^{t−1} (``moving``: parts the robot carries)."""
        m1, m2 = self.observe(now, action)
        self._moving = frozenset(moving)
        for name in moving:
            self._moved_at[name] = m1.t
        gone = self._vacated(m1)
        rules = self.config.rules
        new = update_state(
            state, action, m1, m2, scene=self.scene, memory=self.memory, rules=rules, moving=moving, vacated=gone
        )
        self.memory = update_memory(self.memory, state, new, action, m2, self.scene, rules, moving=moving, vacated=gone)
        return new

    def _vacated(self, m1: MaskObservation) -> frozenset[str]:
        """Parts whose last trusted sighting (made after the robot last moved them) the depth now looks through;
        rule 1 leaves out the ones the robot handles."""
        seen = {n: e for n, e in self.memory.previous.items() if e.t >= self._moved_at.get(n, -math.inf)}
        return vacated(seen, m1.frame.depth, self.camera, self.scene)

    # ------------------------------------------------------------------ poses
    def estimate(self, name: str) -> PoseEstimate | None:
        """A trusted estimate of ``name`` from the latest frame (observing one only if there is none yet)."""
        if self.last is None:
            self.observe()
        assert self.last is not None
        m1, m2 = self.last
        est = m2.get(name)
        if est is None and name in self.tracker.names:
            est = self._estimate(m1, name)
        return est if trusted(est, self.config.rules) else None

    def retrieve_pose(self, name: str) -> Pose | None:
        """``retrieve_pose``: the object's pose now, anchored as confirmed; ``None`` when it is lost."""
        obj = self.scene.object(name)
        if obj.kind == "fixed":
            return obj.pose
        est = self.estimate(name)
        if est is None:
            return None
        self.memory = confirm(self.memory, est)
        return est.pose

    def pose(self, name: str) -> PoseTuple | None:
        """``PoseSource`` for the skills: fixed objects from the spec, parts from the last trusted estimate.

        A part the robot moves (``moving`` of :meth:`update_state`) has a pose only in frames where it
        is seen well; the fingers often hide it, and then it is ``None`` (unknown), never a stale one.
        """
        obj = self.scene.object(name)
        if obj.kind == "fixed":
            yaw = obj.pose.yaw
            return np.asarray(obj.pose.position, float), np.array([math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
        est = self.memory.previous.get(name)
        if est is None and self.last is None:
            est = self.estimate(name)
        moved = self._moved_at.get(name, -math.inf)
        if est is None or est.t < moved or (est.t == moved and name not in self._moving):
            return None  # never seen well, or not seen well since the robot last moved it
        return est.position.copy(), est.quat()

    def forget(self, name: str) -> None:
        """Stop trusting the last estimate of ``name`` (e.g. a failed grasp touched it) until it is seen again."""
        self.memory = replace(self.memory, previous={k: v for k, v in self.memory.previous.items() if k != name})

    def close(self) -> None:
        """Free the camera."""
        self.source.close()


def spec_prior_match(scene: Scene, frame: InstanceFrame, estimator: PoseEstimator, gate: float = 0.06) -> MatchResult:
    """The "spec prior" seed, used only when the matching stage is skipped: each mask of the first
    frame goes to the part whose scene-spec initial position is nearest its estimated position."""
    parts = [o for o in scene.objects if o.kind == "part"]
    if not frame.masks or not parts:
        raise PerceptionError(f"cannot seed the tracker: {len(frame.masks)} masks, parts {[o.id for o in parts]}")
    cost = np.full((len(frame.masks), len(parts)), 1e6)
    for i, m in enumerate(frame.masks):
        for j, obj in enumerate(parts):
            est = estimator.estimate(obj.id, m, frame.depth, frame.t)
            if est is not None:
                dist = math.dist(est.pose.position[:2], obj.pose.position[:2])
                if dist <= gate:
                    cost[i, j] = dist
    rows, cols = linear_sum_assignment(cost)
    pairs = [MaskMatch(mask=frame.masks[r].number, name=parts[c].id) for r, c in zip(rows, cols, strict=True)]
    pairs = [p for p, r, c in zip(pairs, rows, cols, strict=True) if cost[r, c] < 1e6]
    if not pairs:
        raise PerceptionError(f"no mask of the first frame lies within {gate} m of a part's initial pose")
    return MatchResult(pairs=tuple(pairs), matcher="spec_prior")
