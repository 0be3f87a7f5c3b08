"""Hypothesis search for visual evidence: where could the moved part have gone, and which render fits best.

A *site* is a place a part can be put, read from the fixed objects' features (:mod:`evidence.sites`: a peg's or
hole's axis, a support face). A *hypothesis* is "part p went to site L" (or "nothing moved"), rendered from the
demo camera and scored by its mean absolute difference to the observed still frame. Targets are named from the
site with the scene's constraints.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from evidence.render import HIDDEN, PartPose, State, StateRenderer, is_round, part_height, rest_height
from evidence.sites import SAME_SITE_M, Site, name_target, placement, sites, stacked_at
from schemas.scene import Scene

__all__ = [
    "SAME_SITE_M",
    "Hypothesis",
    "Registration",
    "SettleCache",
    "Site",
    "best_step",
    "confidence",
    "explained",
    "free_placement",
    "hypotheses",
    "image_error",
    "name_target",
    "register",
    "sites",
    "stacked_at",
]


@dataclass(frozen=True)
class Hypothesis:
    """Part ``part`` moved to ``site`` at ``pose``, with the error of its render against the frame (and the render).

    ``part`` None: nothing moved. ``site`` None with a part: put down somewhere that is no site."""

    part: str | None
    site: Site | None
    pose: PartPose | None
    error: float
    render: NDArray[np.uint8] | None = field(default=None, compare=False, repr=False)


def image_error(render: NDArray[np.uint8], observed: NDArray[np.float32]) -> float:
    """Mean absolute RGB difference (0–255) between a render and an observed frame, both lightly blurred."""
    import cv2

    a = cv2.GaussianBlur(render.astype(np.float32), (5, 5), 1.0)
    b = cv2.GaussianBlur(observed, (5, 5), 1.0)
    return float(np.abs(a - b).mean())


def explained(before: NDArray[np.uint8], after: NDArray[np.uint8], observed: NDArray[np.float32]) -> float:
    """Share of the error of ``before`` that ``after`` removes, where the two renders differ (1: all, ≤ 0: none)."""
    import cv2

    a = cv2.GaussianBlur(before.astype(np.float32), (5, 5), 1.0)
    b = cv2.GaussianBlur(after.astype(np.float32), (5, 5), 1.0)
    o = cv2.GaussianBlur(observed, (5, 5), 1.0)
    region = np.abs(a - b).max(axis=2) > 8.0
    if not region.any():
        return 0.0
    err_a = float(np.abs(a - o)[region].sum())
    err_b = float(np.abs(b - o)[region].sum())
    return (err_a - err_b) / max(err_a, 1e-6)


SettleCache = dict[tuple[str, str, tuple[tuple[str, PartPose], ...]], PartPose]
"""Settled poses by (part, site, the others' poses): the belief changes only at a movement."""
REFINE_TOP = 3
"""A hypothesis of a part that is not round among this many best is settled by physics and scored again."""


def hypotheses(scene: Scene, state: State, site_list: Sequence[Site]) -> Iterator[tuple[str, Site, PartPose]]:
    """Every (part, site, resting pose) a single step could lead to from ``state``, by geometry alone
    (:func:`evidence.sites.placement`: a hole over the site's peg, a pin in its hole, or laid on its face). A pose
    the part already has, or one another site already led to, is not repeated."""
    for part, pose in state.items():
        seen: list[PartPose] = [pose]
        for site in site_list:
            new = placement(scene, part, site, state).pose
            if any(math.dist((new.x, new.y), (q.x, q.y)) < SAME_SITE_M and abs(new.z - q.z) < 1e-3 for q in seen):
                continue
            seen.append(new)
            yield part, site, new


def best_step(
    scene: Scene,
    state: State,
    observed: NDArray[np.float32],
    renderer: StateRenderer,
    site_list: Sequence[Site],
    cache: SettleCache | None = None,
) -> list[Hypothesis]:
    """All hypotheses for one still frame, best (lowest error) first; "nothing moved" is among them.

    The best hypothesis of a part that is not round (:func:`evidence.render.is_round`: a plate, a bar, a box) among
    the :data:`REFINE_TOP` best is then settled by physics (it may rest on stand-offs or tilt over a part under
    it) and scored again; its settled pose replaces the geometric one.
    """
    still = renderer.render(state)
    out = [Hypothesis(None, None, None, image_error(still, observed), still)]
    for part, site, pose in hypotheses(scene, state, site_list):
        img = renderer.render({**state, part: pose})
        out.append(Hypothesis(part, site, pose, image_error(img, observed), img))
    out.sort(key=lambda h: h.error)
    cache = {} if cache is None else cache
    for i, h in enumerate(out[:REFINE_TOP]):
        if h.part is None or h.site is None or h.pose is None:
            continue
        if is_round(scene, h.part):
            continue
        if any(not is_round(scene, o.part) for o in out[:i] if o.part):
            break  # only the best hypothesis of a part that may tilt is worth the physics
        others = {k: v for k, v in state.items() if k != h.part}
        key = (h.part, h.site.name, tuple(sorted(others.items())))
        if key not in cache:
            cache[key] = renderer.settle(others, h.part, h.pose)
        pose = cache[key]
        img = renderer.render({**state, h.part: pose})
        out[i] = Hypothesis(h.part, h.site, pose, image_error(img, observed), img)
    return sorted(out, key=lambda h: h.error)


def confidence(
    ranked: Sequence[Hypothesis], state: State, observed: NDArray[np.float32], renderer: StateRenderer
) -> float:
    """How clearly the best hypothesis wins: the smallest share of the error it removes against "nothing moved",
    the best hypothesis with another part, and the best with the same part at another site, each measured
    where the two renders differ."""
    best = ranked[0]
    if best.part is None or best.pose is None:
        return 0.0

    def render(h: Hypothesis) -> NDArray[np.uint8]:
        if h.render is not None:
            return h.render
        return renderer.render(state if h.part is None or h.pose is None else {**state, h.part: h.pose})

    mine = render(best)
    rivals = [
        next((h for h in ranked if h.part is None), None),
        next((h for h in ranked if h.part not in (None, best.part)), None),
        next((h for h in ranked if h.part == best.part and h is not best), None),
    ]
    shares = [explained(render(h), mine, observed) for h in rivals if h is not None]
    return float(np.clip(min(shares, default=1.0), 0.0, 1.0))


RESIDUAL_LEVEL = 30.0
"""Grey difference (0–255) above which a pixel of the residual counts as changed."""
MIN_BLOB_PX = 12


def free_placement(
    scene: Scene, state: State, part: str, observed: NDArray[np.float32], renderer: StateRenderer
) -> Hypothesis | None:
    """``part`` put down somewhere that is no site: with the part out of view, the largest region the render
    still misses is where it went; the ray through its centre meets the table (or a plate) at half the part's
    height. None when nothing is missing."""
    import cv2

    hidden = renderer.render({**state, part: HIDDEN})
    a = cv2.GaussianBlur(hidden.astype(np.float32), (5, 5), 1.0)
    o = cv2.GaussianBlur(observed, (5, 5), 1.0)
    mask = (np.abs(a - o).max(axis=2) > RESIDUAL_LEVEL).astype(np.uint8)
    n, _, stats, centroids = cv2.connectedComponentsWithStats(mask)
    if n < 2:
        return None
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    if stats[k, cv2.CC_STAT_AREA] < MIN_BLOB_PX:
        return None
    u, v = float(centroids[k][0]), float(centroids[k][1])
    half = 0.5 * part_height(scene, part)
    others = {o_: p for o_, p in state.items() if o_ != part}
    hit = renderer.pixel_to_plane(u, v, half)
    if hit is None:
        return None
    z = rest_height(scene, part, hit, others)
    if z > 0:  # on a plate or a part: aim the ray at that height instead
        hit = renderer.pixel_to_plane(u, v, z + half) or hit
        z = rest_height(scene, part, hit, others)
    pose = PartPose(hit[0], hit[1], z, state[part].yaw)
    img = renderer.render({**state, part: pose})
    return Hypothesis(part, None, pose, image_error(img, observed), img)


@dataclass(frozen=True)
class Registration:
    """How an observed frame maps onto the renders: a shift (px) and a per-channel gain and offset, fitted once
    on the first arrangement (ω_0), then applied to every still frame of the video."""

    dx: float = 0.0
    dy: float = 0.0
    gain: tuple[float, float, float] = (1.0, 1.0, 1.0)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def apply(self, observed: NDArray[np.float32]) -> NDArray[np.float32]:
        """The observed frame shifted and colour-corrected onto the render's grid."""
        import cv2

        out = observed
        if abs(self.dx) > 0.25 or abs(self.dy) > 0.25:
            m = np.array([[1.0, 0.0, -self.dx], [0.0, 1.0, -self.dy]], dtype=np.float32)
            h, w = observed.shape[:2]
            warped = cv2.warpAffine(observed, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            out = np.asarray(warped, dtype=np.float32)
        g, o = np.asarray(self.gain, np.float32), np.asarray(self.offset, np.float32)
        return np.asarray(np.clip(out * g + o, 0, 255), dtype=np.float32)


MAX_SHIFT_PX = 12.0


def register(render: NDArray[np.uint8], observed: NDArray[np.float32]) -> Registration:
    """Fit :class:`Registration` of ``observed`` to ``render`` (the same arrangement): the shift by phase
    correlation of the grey images, then gain and offset per channel by least squares. A shift larger than
    :data:`MAX_SHIFT_PX` is not trusted (left at zero)."""
    import cv2

    a = cv2.cvtColor(render, cv2.COLOR_RGB2GRAY).astype(np.float32)
    b = cv2.cvtColor(np.clip(observed, 0, 255).astype(np.uint8), cv2.COLOR_RGB2GRAY).astype(np.float32)
    window = cv2.createHanningWindow((a.shape[1], a.shape[0]), cv2.CV_32F)
    (dx, dy), _ = cv2.phaseCorrelate(a, b, window)
    if math.hypot(dx, dy) > MAX_SHIFT_PX:
        dx = dy = 0.0
    shifted = Registration(dx=float(dx), dy=float(dy)).apply(observed)
    gain, offset = [], []
    for c in range(3):
        x = shifted[:, :, c].ravel().astype(np.float64)
        y = render[:, :, c].ravel().astype(np.float64)
        slope, icept = np.polyfit(x, y, 1)
        gain.append(float(np.clip(slope, 0.5, 2.0)))
        offset.append(float(np.clip(icept, -60.0, 60.0)))
    return Registration(float(dx), float(dy), (gain[0], gain[1], gain[2]), (offset[0], offset[1], offset[2]))
