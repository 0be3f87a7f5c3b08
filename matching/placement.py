"""Where parts may stand in a randomized view: the free table area, footprint discs, random layouts.

Shared by the plain views (:mod:`.layouts`) and the cluttered ones (:mod:`.clutter`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from matching.base import part_names
from matching.errors import MatchError
from schemas.scene import Scene
from schemas.shapes import bounds, is_round

Disc = tuple[float, float, float]
"""(x, y, radius) of a footprint disc, metres."""


@dataclass(frozen=True)
class TrialConfig:
    """How much a randomized view varies."""

    region_x: tuple[float, float] = (0.16, 0.47)
    region_y: tuple[float, float] = (-0.37, 0.37)
    keep_out: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.14), (0.15, 0.45, 0.14))
    """(x, y, radius) discs parts stay out of: the robot base and the tool rack."""
    clearance: tuple[float, float] = (0.01, 0.04)
    occlusion_probability: float = 0.4
    min_visible: float = 0.4
    """An occluded part keeps at least this fraction of its unoccluded pixels."""
    light_scale: tuple[float, float] = (0.6, 1.4)
    light_shift: float = 0.3
    camera_shift: float = 0.015
    camera_tilt_deg: float = 1.5
    fovy_jitter_deg: float = 1.0
    rgb_noise: float = 2.5
    depth_noise: float = 0.0012
    """Depth noise σ = depth_noise · z² (metres), then 1 mm quantisation, like a D435 at short range."""


def footprint_discs(scene: Scene, name: str) -> list[Disc]:
    """Discs (x, y, r) in the part frame covering its top-view footprint: one for a round part, a row along
    the long side for a rectangular one (a plate, a bar, a block, a mesh's bounding box)."""
    geo = scene.object(name).solid
    hx, hy, _ = bounds(geo)
    if is_round(geo):
        return [(0.0, 0.0, hx)]
    sx, sy = 2 * hx, 2 * hy
    long_y = sy >= sx
    length, short = (sy, sx) if long_y else (sx, sy)
    n = max(2, math.ceil(length / short) + 1)
    step = (length - short) / (n - 1)
    r = math.hypot(0.5 * short, 0.5 * step + 1e-9) + 0.002
    offs = [-0.5 * (length - short) + k * step for k in range(n)]
    return [(0.0, o, r) if long_y else (o, 0.0, r) for o in offs]


def part_discs(scene: Scene, name: str, pose: tuple[float, float, float]) -> list[Disc]:
    """World footprint discs of part ``name`` at (x, y, yaw)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * dx - s * dy, y + s * dx + c * dy, r) for dx, dy, r in footprint_discs(scene, name)]


def sample_layout(scene: Scene, rng: np.random.Generator, cfg: TrialConfig) -> dict[str, tuple[float, float, float]]:
    """Random (x, y, yaw) per part on the free table area, footprints apart by a random clearance."""
    for _ in range(200):
        clearance = float(rng.uniform(*cfg.clearance))
        layout = place_rest(scene, rng, cfg, {}, clearance)
        if layout is not None:
            return layout
    raise MatchError("could not place the parts on the free table area; widen TrialConfig.region_*")


def place_rest(
    scene: Scene,
    rng: np.random.Generator,
    cfg: TrialConfig,
    placed: dict[str, tuple[float, float, float]],
    clearance: float,
) -> dict[str, tuple[float, float, float]] | None:
    """``placed`` completed with a random (x, y, yaw) for every other part, largest first, each footprint
    ``clearance`` apart from the others (300 tries a part); ``None`` when one finds no spot."""
    out = dict(placed)
    discs = [d for n, p in placed.items() for d in part_discs(scene, n, p)]
    for name in sorted(part_names(scene), key=lambda n: -sum(r for _, _, r in footprint_discs(scene, n))):
        if name in out:
            continue
        for _ in range(300):
            x, y = float(rng.uniform(*cfg.region_x)), float(rng.uniform(*cfg.region_y))
            pose = (x, y, float(rng.uniform(-math.pi, math.pi)))  # drawn in this order: x, y, then yaw
            world = part_discs(scene, name, pose)
            if all(in_free_area(d, cfg) for d in world) and apart(world, discs, clearance):
                out[name] = pose
                discs.extend(world)
                break
        else:
            return None
    return out


def apart(new: Sequence[Disc], old: Sequence[Disc], clearance: float) -> bool:
    """True when every disc of ``new`` keeps ``clearance`` from every disc of ``old``."""
    return all(math.hypot(a[0] - b[0], a[1] - b[1]) > a[2] + b[2] + clearance for a in new for b in old)


def in_free_area(disc: Disc, cfg: TrialConfig) -> bool:
    """True when ``disc`` lies inside the table region and outside every keep-out disc."""
    x, y, r = disc
    if not (cfg.region_x[0] + r <= x <= cfg.region_x[1] - r and cfg.region_y[0] + r <= y <= cfg.region_y[1] - r):
        return False
    return all(math.hypot(x - kx, y - ky) > kr + r for kx, ky, kr in cfg.keep_out)
