"""M1, first half: class-agnostic instance masks from a rendered segmentation, the stand-in for SAM2.

The renderer's segmentation says which geom every pixel shows. A segmenter seeded on the parts
would see each part as one blob and know nothing of names, so :class:`MaskGenerator` keeps only
the pixels of movable parts (background, table, robot, tools and fixed fixtures are dropped), hides
the ids by numbering the blobs left to right (1…N, 0 = no mask), and adds the errors a real
segmenter makes: a mask missing now and then (more often when the arm occludes the part) and two
touching masks fused into one (mostly under occlusion).

Which object each mask really shows is returned separately as a :class:`MaskTruth`, for tests and
benchmarks to score against; the tracker and ``update_state`` never see it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import cv2
import numpy as np
from numpy.typing import NDArray

from schemas.errors import ExitCode, Video2BTError
from schemas.scene import Scene

if TYPE_CHECKING:
    import mujoco

GEOM_TYPE = 5
"""``int(mujoco.mjtObj.mjOBJ_GEOM)``: compare the segmentation's type channel with an int, not the enum."""


class PerceptionError(Video2BTError):
    """Perception (masks, tracking, pose, world-state update) was given something it cannot use."""

    exit_code = ExitCode.PERCEPTION


@dataclass(frozen=True)
class MaskConfig:
    """Error model of the stand-in segmenter (probabilities are per mask and frame)."""

    dropout_p: float = 0.02
    """Chance a clearly visible mask is missing from a frame."""
    occluded_dropout_p: float = 0.6
    """Extra drop-out chance, scaled by how much of the mask's rim the arm or a tool covers (0…1)."""
    merge_touching_p: float = 0.02
    """Chance two touching masks are fused when neither is occluded."""
    merge_occluded_p: float = 0.15
    """Chance two touching masks are fused when the arm covers more than ``occluded_rim`` of either's rim."""
    occluded_rim: float = 0.15
    """Rim fraction covered by an occluder above which a mask counts as occluded for merging."""
    occlusion_rim_px: int = 3
    """Width of the rim around a mask that is checked for occluders and for touching masks."""
    min_pixels: int = 25
    """Masks smaller than this are not reported (a segmenter does not return specks)."""
    kinds: tuple[str, ...] = ("part",)
    """Scene object kinds the segmenter is seeded on."""

    def __post_init__(self) -> None:
        for name in ("dropout_p", "occluded_dropout_p", "merge_touching_p", "merge_occluded_p"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise PerceptionError(f"MaskConfig.{name} = {value} must be a probability in [0, 1]")

    @classmethod
    def perfect(cls) -> MaskConfig:
        """No drop-outs and no merges: the renderer's masks exactly."""
        return cls(dropout_p=0.0, occluded_dropout_p=0.0, merge_touching_p=0.0, merge_occluded_p=0.0)


@dataclass(frozen=True, eq=False)
class InstanceMask:
    """One anonymous mask of a frame: its number, pixels and image statistics."""

    number: int
    pixels: NDArray[np.bool_]
    area: int
    centroid: tuple[float, float]
    """(u, v) pixel centroid; u to the right, v down."""
    depth: float
    """Median depth (m) of the mask's pixels."""
    bbox: tuple[int, int, int, int]
    """(u0, v0, u1, v1), exclusive upper bounds."""
    occlusion: float = 0.0
    """Fraction (0…1) of the mask's rim covered by a closer occluder (arm, tool)."""

    @property
    def size(self) -> float:
        """Area × depth²: the mask's area on a plane facing the camera, up to the focal length² (pixel·m²);
        unlike the pixel area it does not change as a part moves nearer or farther."""
        return self.area * self.depth**2

    @property
    def extent(self) -> float:
        """Longer bounding-box side × depth: the outline's span, up to the focal length (pixel·m); a ring
        whose middle is hidden keeps the extent of its whole outline."""
        return max(self.bbox[2] - self.bbox[0], self.bbox[3] - self.bbox[1]) * self.depth

    def iou(self, other: InstanceMask) -> float:
        """Intersection over union with another mask of the same image size."""
        u0, v0 = min(self.bbox[0], other.bbox[0]), min(self.bbox[1], other.bbox[1])
        u1, v1 = max(self.bbox[2], other.bbox[2]), max(self.bbox[3], other.bbox[3])
        a, b = self.pixels[v0:v1, u0:u1], other.pixels[v0:v1, u0:u1]
        inter = int(np.count_nonzero(a & b))
        union = self.area + other.area - inter
        return inter / union if union else 0.0


@dataclass(frozen=True, eq=False)
class InstanceFrame:
    """What the segmenter returns for one frame: anonymous masks and the (noisy) depth image."""

    t: float
    masks: tuple[InstanceMask, ...]
    depth: NDArray[np.float32]

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width) of the image."""
        h, w = self.depth.shape
        return int(h), int(w)

    def mask(self, number: int) -> InstanceMask:
        """The mask with this number; PerceptionError lists the valid numbers."""
        for m in self.masks:
            if m.number == number:
                return m
        raise PerceptionError(f"frame at t={self.t:.3f}s has no mask {number}; masks: {[m.number for m in self.masks]}")


@dataclass(frozen=True)
class MaskTruth:
    """For scoring only: the object names each numbered mask really covers (two after a merge)."""

    names: dict[int, tuple[str, ...]] = field(default_factory=dict)
    dropped: tuple[str, ...] = ()


@dataclass(frozen=True)
class SegmentationLayout:
    """Per-geom lookup tables built once from the model: which object a geom belongs to, occluders."""

    objects: tuple[str, ...]
    geom_object: NDArray[np.int32]
    """geom id → index into ``objects`` (−1: not segmented)."""
    geom_occluder: NDArray[np.bool_]
    """geom id → True for the robot and the tools (what occludes parts)."""


ROBOT_ROOTS = ("link0", "hand", "robot0_base")
"""Bodies whose kinematic trees are a robot: the Menagerie Panda's arm and hand, franky-sim's first FR3."""


def layout_from_model(model: mujoco.MjModel, scene: Scene, kinds: tuple[str, ...] = ("part",)) -> SegmentationLayout:
    """Lookup tables from the model: a geom belongs to the scene object named like its body."""
    ngeom = int(model.ngeom)
    body_of = np.asarray(model.geom_bodyid)
    root_of = np.asarray(model.body_rootid)
    body_names = [model.body(i).name for i in range(int(model.nbody))]
    objects = tuple(o.id for o in scene.objects if o.kind in kinds and o.id in body_names)
    tools = {o.id for o in scene.objects if o.kind == "tool"}
    index = {name: k for k, name in enumerate(objects)}
    robot_roots = {int(root_of[i]) for i, n in enumerate(body_names) if n in ROBOT_ROOTS}
    geom_object = np.full(ngeom + 1, -1, dtype=np.int32)
    geom_occluder = np.zeros(ngeom + 1, dtype=np.bool_)
    for g in range(ngeom):
        b = int(body_of[g])
        name = body_names[b]
        if name in index:
            geom_object[g] = index[name]
        root_name = body_names[int(root_of[b])]
        if int(root_of[b]) in robot_roots or _tool_body(name, tools) or _tool_body(root_name, tools):
            geom_occluder[g] = True
    return SegmentationLayout(objects=objects, geom_object=geom_object, geom_occluder=geom_occluder)


def _tool_body(name: str, tools: set[str]) -> bool:
    """A tool's own body, or one of its parts named after it (``wide_gripper_left`` in the Franka world)."""
    return name in tools or any(name.startswith(f"{t}_") for t in tools)


class MaskGenerator:
    """Turns (segmentation, depth) renders into anonymous instance masks with seeded errors."""

    def __init__(self, layout: SegmentationLayout, config: MaskConfig | None = None, seed: int = 0) -> None:
        self.layout = layout
        self.config = config or MaskConfig()
        self._rng = np.random.default_rng(seed)
        r = self.config.occlusion_rim_px
        self._kernel = np.ones((2 * r + 1, 2 * r + 1), np.uint8)

    def generate(
        self, segmentation: NDArray[np.generic], depth: NDArray[np.float32], t: float, *, errors: bool = True
    ) -> tuple[InstanceFrame, MaskTruth]:
        """Masks of one frame; ``errors=False`` skips drop-outs and merges (e.g. a matching frame)."""
        seg = np.asarray(segmentation)
        if seg.ndim != 3 or seg.shape[2] != 2 or seg.shape[:2] != depth.shape:
            raise PerceptionError(f"segmentation must be (H, W, 2) matching depth {depth.shape}, got {seg.shape}")
        ids, types = seg[..., 0], seg[..., 1]
        is_geom = types == GEOM_TYPE
        gid = np.where(is_geom, ids, self.layout.geom_object.shape[0] - 1)
        label = self.layout.geom_object[gid].ravel()
        occluder = self.layout.geom_occluder[gid] & is_geom
        flat = np.flatnonzero(label >= 0)
        labs = label[flat]
        order = np.argsort(labs, kind="stable")
        flat, labs = flat[order], labs[order]
        bounds = np.searchsorted(labs, np.arange(len(self.layout.objects) + 1))
        width = depth.shape[1]
        blobs: list[_Blob] = []
        for k, name in enumerate(self.layout.objects):
            where = flat[bounds[k] : bounds[k + 1]]
            if where.size < self.config.min_pixels:
                continue
            blob = _Blob([name], where, *divmod(where, width))
            blob.occlusion = self._occlusion(blob, occluder, depth)
            blobs.append(blob)
        dropped: list[str] = []
        if errors:
            blobs, dropped = self._apply_errors(blobs, depth.shape)
        masks, truth = self._number(blobs, depth)
        return InstanceFrame(t=t, masks=masks, depth=depth), MaskTruth(names=truth, dropped=tuple(dropped))

    def _crop(self, blob: _Blob, shape: tuple[int, ...]) -> tuple[tuple[int, int, int, int], NDArray[np.bool_]]:
        pad = self.config.occlusion_rim_px + 1
        h, w = shape[0], shape[1]
        u0, v0 = max(0, int(blob.us.min()) - pad), max(0, int(blob.vs.min()) - pad)
        u1, v1 = min(w, int(blob.us.max()) + 1 + pad), min(h, int(blob.vs.max()) + 1 + pad)
        sub = np.zeros((v1 - v0, u1 - u0), bool)
        sub[blob.vs - v0, blob.us - u0] = True
        return (u0, v0, u1, v1), sub

    def _occlusion(self, blob: _Blob, occluder: NDArray[np.bool_], depth: NDArray[np.float32]) -> float:
        (u0, v0, u1, v1), sub = self._crop(blob, depth.shape)
        rim = cv2.dilate(sub.astype(np.uint8), self._kernel).astype(bool) & ~sub
        n = int(np.count_nonzero(rim))
        if not n:
            return 0.0
        closer = depth[v0:v1, u0:u1] < float(np.median(depth[blob.vs, blob.us]))
        return float(np.count_nonzero(rim & occluder[v0:v1, u0:u1] & closer)) / n

    def _touching(self, a: _Blob, b: _Blob, shape: tuple[int, ...]) -> bool:
        (u0, v0, u1, v1), sub = self._crop(a, shape)
        inside = (b.us >= u0) & (b.us < u1) & (b.vs >= v0) & (b.vs < v1)
        if not np.any(inside):
            return False
        grown = cv2.dilate(sub.astype(np.uint8), self._kernel).astype(bool)
        return bool(np.any(grown[b.vs[inside] - v0, b.us[inside] - u0]))

    def _apply_errors(self, blobs: list[_Blob], shape: tuple[int, ...]) -> tuple[list[_Blob], list[str]]:
        cfg = self.config
        merged = list(blobs)
        i = 0
        while i < len(merged):
            j = i + 1
            while j < len(merged):
                a, b = merged[i], merged[j]
                p = cfg.merge_occluded_p if max(a.occlusion, b.occlusion) > cfg.occluded_rim else cfg.merge_touching_p
                if p > 0 and self._touching(a, b, shape) and self._rng.random() < p:
                    merged[i] = a.fuse(b)
                    del merged[j]
                    continue
                j += 1
            i += 1
        kept, dropped = [], []
        for blob in merged:
            p = min(1.0, cfg.dropout_p + cfg.occluded_dropout_p * blob.occlusion)
            if self._rng.random() < p:
                dropped.extend(blob.names)
            else:
                kept.append(blob)
        return kept, dropped

    def _number(
        self, blobs: list[_Blob], depth: NDArray[np.float32]
    ) -> tuple[tuple[InstanceMask, ...], dict[int, tuple[str, ...]]]:
        # numbered left to right: the number says nothing of the identity
        ordered = sorted(blobs, key=lambda b: (float(b.us.mean()), float(b.vs.mean())))
        masks, truth = [], {}
        for n, b in enumerate(ordered, start=1):
            px = np.zeros(depth.shape, bool)
            px.flat[b.flat] = True
            masks.append(
                InstanceMask(
                    number=n,
                    pixels=px,
                    area=int(b.flat.size),
                    centroid=(float(b.us.mean()), float(b.vs.mean())),
                    depth=float(np.median(depth.flat[b.flat])),
                    bbox=(int(b.us.min()), int(b.vs.min()), int(b.us.max()) + 1, int(b.vs.max()) + 1),
                    occlusion=b.occlusion,
                )
            )
            truth[n] = tuple(sorted(b.names))
        return tuple(masks), truth


@dataclass
class _Blob:
    """Pixels of one (possibly fused) mask while a frame is being made: flat indices, rows, columns."""

    names: list[str]
    flat: NDArray[np.intp]
    vs: NDArray[np.intp]
    us: NDArray[np.intp]
    occlusion: float = 0.0

    def fuse(self, other: _Blob) -> _Blob:
        return _Blob(
            self.names + other.names,
            np.concatenate([self.flat, other.flat]),
            np.concatenate([self.vs, other.vs]),
            np.concatenate([self.us, other.us]),
            max(self.occlusion, other.occlusion),
        )
