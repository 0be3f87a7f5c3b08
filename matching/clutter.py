"""Cluttered views of a scene's parts, harder than the plain ones of :mod:`.layouts` (like a real bench).

2–4 non-part distractors (boxes, cylinders, thin discs, small L-brackets, some in the parts' metallic
greys) stand on the free table area, parts may touch (sometimes a pair side by side), the arm hides a
part more often, and the lights vary more in intensity and colour; the camera jitter stays the plain
one, so the detector's calibration stays honest. Distractors are a fixed pool of free bodies in the
world's spec (:func:`add_distractor_pool`), reshaped, recoloured and placed per view
(:class:`DistractorPool`), the unused ones hidden under the table. Ground truth labels their pixels
:data:`.layouts.DISTRACTOR_LABEL`: they are never parts.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from matching.base import part_names
from matching.errors import MatchError
from matching.placement import Disc, TrialConfig, apart, in_free_area, part_discs, place_rest
from schemas.scene import Scene, SceneObject
from schemas.shapes import bounds, is_round

if TYPE_CHECKING:
    import mujoco

    from sim.world import SimWorld

Kind = Literal["box", "cylinder", "disc", "bracket"]
KINDS: tuple[Kind, ...] = ("box", "cylinder", "disc", "bracket")
PREFIX = "distractor"
"""Pool bodies are ``distractor0``…; their geoms ``distractor<k>_box``, ``_cyl``, ``_flange``."""
SHOWN_GROUP, HIDDEN_GROUP = 2, 5
"""Geom groups: 2 is rendered (like every visual geom), 5 is not (MuJoCo's default visual options)."""
TOUCH_GAP = 0.0005
"""Footprint gap of a deliberately touching pair: in contact, never interpenetrating."""


@dataclass(frozen=True)
class ClutterConfig:
    """How a cluttered view differs from a plain one (metres unless noted)."""

    pool: int = 4
    """Distractor bodies in the world; a view uses ``count`` of them."""
    count: tuple[int, int] = (2, 4)
    size: tuple[float, float] = (0.015, 0.06)
    """Footprint length, width or diameter of a distractor."""
    height: tuple[float, float] = (0.005, 0.04)
    disc_height: tuple[float, float] = (0.005, 0.008)
    metallic_share: float = 0.5
    """Share of distractors in metallic greys like the parts (the others get random colours)."""
    part_clearance: float = 0.01
    """Distractor footprints stay this far from part footprints (distractors may touch each other)."""
    min_visible: float = 0.6
    """Every part keeps at least this share of its pixels behind the distractors (else they are redrawn)."""
    clearance: tuple[float, float] = (0.0, 0.006)
    """Clearance between part footprints (0: they may touch)."""
    touch_probability: float = 0.3
    """Chance that one pair of parts is placed side by side, footprints touching."""
    occlusion_probability: float = 0.7
    light_scale: tuple[float, float] = (0.3, 1.8)
    light_tint: tuple[float, float] = (0.8, 1.2)
    """Per-light, per-channel scale of the diffuse colour."""

    def __post_init__(self) -> None:
        lo, hi = self.count
        if not 0 <= lo <= hi <= self.pool:
            raise MatchError(f"ClutterConfig.count {self.count} must satisfy 0 <= min <= max <= pool ({self.pool})")
        for name in ("size", "height", "disc_height", "clearance", "light_scale", "light_tint"):
            a, b = getattr(self, name)
            if not 0.0 <= a <= b:
                raise MatchError(f"ClutterConfig.{name} {(a, b)} must be a range 0 <= low <= high")


@dataclass(frozen=True)
class Distractor:
    """One distractor of a view: shape, footprint pose on the table, colour."""

    kind: Kind
    x: float
    y: float
    yaw: float
    length: float
    """Footprint extent along the object's x (the diameter of a cylinder or disc)."""
    width: float
    height: float
    rgba: tuple[float, float, float, float]
    specular: float

    @property
    def radius(self) -> float:
        """Radius of a disc covering the footprint."""
        if self.kind in ("cylinder", "disc"):
            return 0.5 * self.length
        return 0.5 * math.hypot(self.length, self.width)


def add_distractor_pool(spec: mujoco.MjSpec, size: int) -> None:
    """Add ``size`` hidden distractor bodies (free, massive, collision-free) parked under the table.

    Usable as the ``extend`` hook of :class:`sim.world.SimWorld` via ``functools.partial``.
    """
    import mujoco

    for k in range(size):
        name = f"{PREFIX}{k}"
        spec.add_material(name=name, rgba=[0.5, 0.5, 0.5, 1.0])
        # explicit inertia: visual geoms carry no mass in this world (inertiagrouprange)
        body = spec.worldbody.add_body(
            name=name, pos=[0.2 + 0.1 * k, 0.0, -0.4], mass=0.05, inertia=[1e-5] * 3, explicitinertial=True
        )
        body.add_freejoint(name=f"{name}_free")
        for suffix, gtype in (("box", "BOX"), ("cyl", "CYLINDER"), ("flange", "BOX")):
            g = body.add_geom(name=f"{name}_{suffix}", type=getattr(mujoco.mjtGeom, f"mjGEOM_{gtype}"))
            g.size = [0.01, 0.01, 0.01]
            g.material = name
            g.contype, g.conaffinity, g.group = 0, 0, HIDDEN_GROUP


class DistractorPool:
    """The distractor bodies of a built world: hides them, or shapes and places a view's distractors."""

    def __init__(self, world: SimWorld, size: int) -> None:
        import mujoco

        m = world.model
        self.world = world
        self.bodies = [f"{PREFIX}{k}" for k in range(size)]
        missing = [b for b in self.bodies if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) < 0]
        if missing:
            raise MatchError(f"the world lacks distractor bodies {missing}; build it with add_distractor_pool({size})")
        self.geoms = [[int(m.geom(f"{b}_{s}").id) for s in ("box", "cyl", "flange")] for b in self.bodies]
        # compiled at the body origin, MuJoCo would copy the body pose and ignore the offsets staged later
        m.geom_sameframe[self.geom_ids] = int(mujoco.mjtSameFrame.mjSAMEFRAME_NONE)
        self.materials = [int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, b)) for b in self.bodies]
        self.parked = [tuple(tuple(float(v) for v in a) for a in world.body_pose(b)) for b in self.bodies]

    @property
    def geom_ids(self) -> list[int]:
        """Every distractor geom id (for ground-truth labels)."""
        return [g for gs in self.geoms for g in gs]

    def hide(self) -> None:
        """Hide every distractor and park it under the table."""
        m = self.world.model
        for body, geoms, (pos, quat) in zip(self.bodies, self.geoms, self.parked, strict=True):
            m.geom_group[geoms] = HIDDEN_GROUP
            self.world.set_body_pose(body, pos, quat)

    def stage(self, distractors: Sequence[Distractor]) -> None:
        """Show ``distractors`` (at most the pool size) in the first pool bodies; hide the rest."""
        if len(distractors) > len(self.bodies):
            raise MatchError(f"{len(distractors)} distractors but the pool has {len(self.bodies)} bodies")
        self.hide()
        m = self.world.model
        for d, body, (box, cyl, flange), mat in zip(distractors, self.bodies, self.geoms, self.materials, strict=False):
            # a bracket's base plate: a fifth of its height, 4–6 mm (the detector sees 4 mm and up)
            half_l, half_w, t = 0.5 * d.length, 0.5 * d.width, min(max(0.2 * d.height, 0.004), 0.006)
            if d.kind in ("cylinder", "disc"):
                shown = {cyl: ((half_l, 0.5 * d.height, 0.0), (0.0, 0.0, 0.5 * d.height))}
            elif d.kind == "box":
                shown = {box: ((half_l, half_w, 0.5 * d.height), (0.0, 0.0, 0.5 * d.height))}
            else:  # an L: a base plate with an upright flange at one end
                rise = d.height - t
                shown = {
                    box: ((half_l, half_w, 0.5 * t), (0.0, 0.0, 0.5 * t)),
                    flange: ((0.5 * t, half_w, 0.5 * rise), (half_l - 0.5 * t, 0.0, t + 0.5 * rise)),
                }
            for g, (size, pos) in shown.items():
                m.geom_size[g] = size
                m.geom_pos[g] = pos
                m.geom_group[g] = SHOWN_GROUP
                # bounds follow the size (a cylinder's size is radius, half-height)
                half = (size[0], size[0], size[1]) if g == cyl else size
                m.geom_aabb[g] = (0.0, 0.0, 0.0, *half)
                m.geom_rbound[g] = math.hypot(*half)
            m.mat_rgba[mat], m.mat_specular[mat], m.mat_shininess[mat] = d.rgba, d.specular, d.specular
            quat = (math.cos(d.yaw / 2), 0.0, 0.0, math.sin(d.yaw / 2))
            self.world.set_body_pose(body, (d.x, d.y, 0.0), quat)


def sample_parts(
    scene: Scene, rng: np.random.Generator, cfg: TrialConfig, clutter: ClutterConfig
) -> dict[str, tuple[float, float, float]]:
    """Random (x, y, yaw) per part, footprints apart by a small clearance (0: touching), sometimes one
    pair side by side in contact. Footprints never overlap."""
    names = part_names(scene)
    for _ in range(200):
        clearance = float(rng.uniform(*clutter.clearance))
        placed: dict[str, tuple[float, float, float]] = {}
        if len(names) >= 2 and rng.random() < clutter.touch_probability:
            a, b = (names[int(i)] for i in rng.choice(len(names), 2, replace=False))
            pair = _touching_pair(scene, rng, cfg, a, b)
            if pair is None:
                continue
            placed = pair
        layout = place_rest(scene, rng, cfg, placed, clearance)
        if layout is not None:
            return layout
    raise MatchError("could not place the parts on the free table area; widen TrialConfig.region_*")


def sample_distractors(
    scene: Scene,
    rng: np.random.Generator,
    cfg: TrialConfig,
    clutter: ClutterConfig,
    layout: dict[str, tuple[float, float, float]],
) -> list[Distractor]:
    """``clutter.count`` random distractors on the free table area, off the fixtures, clear of the parts."""
    taken = [d for n, p in layout.items() for d in part_discs(scene, n, p)]
    fixtures = [o for o in scene.objects if o.kind == "fixed" and o.parent is None]
    want = int(rng.integers(clutter.count[0], clutter.count[1] + 1))
    out: list[Distractor] = []
    for _ in range(400):
        if len(out) == want:
            return out
        d = _random_distractor(rng, cfg, clutter)
        disc = (d.x, d.y, d.radius)
        if (
            in_free_area(disc, cfg)
            and apart([disc], taken, clutter.part_clearance)
            and apart([disc], [(o.x, o.y, o.radius) for o in out], 0.0)
            and all(_off_fixture(disc, o, clutter.part_clearance) for o in fixtures)
        ):
            out.append(d)
    if len(out) < clutter.count[0]:
        raise MatchError(f"placed {len(out)} distractors, fewer than ClutterConfig.count {clutter.count}")
    return out


def tinted_lights(base: NDArray[np.float64], rng: np.random.Generator, clutter: ClutterConfig) -> NDArray[np.float64]:
    """Light diffuse colours (nlight, 3): ``base`` scaled by one intensity and a per-light colour tint."""
    scale = rng.uniform(*clutter.light_scale)
    tint = rng.uniform(*clutter.light_tint, size=base.shape)
    return np.asarray(base * scale * tint, np.float64)


def _touching_pair(
    scene: Scene, rng: np.random.Generator, cfg: TrialConfig, a: str, b: str
) -> dict[str, tuple[float, float, float]] | None:
    """Parts ``a`` and ``b`` side by side, ``b`` slid along a random direction until its footprint
    just clears ``a``'s (gap :data:`TOUCH_GAP`); None when that pair falls off the free area."""
    for _ in range(100):
        pa = (float(rng.uniform(*cfg.region_x)), float(rng.uniform(*cfg.region_y)), _yaw(rng))
        yaw_b, theta = _yaw(rng), _yaw(rng)
        u = np.array([math.cos(theta), math.sin(theta)])
        da = part_discs(scene, a, pa)
        db0 = part_discs(scene, b, (pa[0], pa[1], yaw_b))
        # b's disc j at distance t along u overlaps a's disc i while |w - t·u| < r_i + r_j, w = a_i - b_j;
        # past the last such interval every pair is clear and one pair touches
        t = 0.0
        for ax, ay, ar in da:
            for bx, by, br in db0:
                w = np.array([ax - bx, ay - by])
                along = float(w @ u)
                perp2 = float(w @ w) - along**2
                reach = (ar + br + TOUCH_GAP) ** 2 - perp2
                if reach > 0:
                    t = max(t, along + math.sqrt(reach))
        pb = (pa[0] + t * float(u[0]), pa[1] + t * float(u[1]), yaw_b)
        both = da + part_discs(scene, b, pb)
        if all(in_free_area(d, cfg) for d in both):
            return {a: pa, b: pb}
    return None


def _random_distractor(rng: np.random.Generator, cfg: TrialConfig, clutter: ClutterConfig) -> Distractor:
    kind = KINDS[int(rng.integers(len(KINDS)))]
    length = float(rng.uniform(*clutter.size))
    width = float(rng.uniform(*clutter.size))
    height = float(rng.uniform(*clutter.height))
    if kind in ("cylinder", "disc"):
        width = length
    if kind == "disc":
        length = width = max(length, 0.02)  # a washer-like disc smaller than this would be a dot
        height = float(rng.uniform(*clutter.disc_height))
    if kind == "bracket":
        height = max(height, 0.015)  # the flange must stand up
    if rng.random() < clutter.metallic_share:
        g = float(rng.uniform(0.4, 0.8))
        rgba = (g, g + 0.01, g + 0.03, 1.0)  # the parts' slightly bluish steel greys
        specular = float(rng.uniform(0.4, 0.9))
    else:
        r, gr, b = colorsys.hsv_to_rgb(rng.uniform(), rng.uniform(0.3, 0.9), rng.uniform(0.2, 0.9))
        rgba = (r, gr, b, 1.0)
        specular = float(rng.uniform(0.05, 0.4))
    x, y = float(rng.uniform(*cfg.region_x)), float(rng.uniform(*cfg.region_y))
    return Distractor(kind, x, y, _yaw(rng), length, width, height, rgba, specular)


def _yaw(rng: np.random.Generator) -> float:
    return float(rng.uniform(-math.pi, math.pi))


def _off_fixture(disc: Disc, fixture: SceneObject, margin: float) -> bool:
    """True unless ``disc`` comes within ``margin`` of a fixed object's footprint (a disc for a round one,
    else its rectangle)."""
    (x, y, r), (px, py, _) = disc, fixture.pose.position
    hx, hy, _ = bounds(fixture.solid)
    if is_round(fixture.solid):
        return math.hypot(x - px, y - py) > hx + r + margin
    c, s = math.cos(-fixture.pose.yaw), math.sin(-fixture.pose.yaw)
    lx, ly = c * (x - px) - s * (y - py), s * (x - px) + c * (y - py)
    return math.hypot(max(abs(lx) - hx, 0.0), max(abs(ly) - hy, 0.0)) > r + margin
