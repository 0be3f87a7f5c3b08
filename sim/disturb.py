"""The external disturber: seeded, reproducible disturbances of the paper's three types.

- I (``approach``): move the part of the current action while the robot approaches it;
- II (``stage_start``): move a part that has not been used yet;
- III (``after_insert``): pull a previously inserted part off its shaft and drop it on the table.

The executor calls :meth:`Disturber.maybe_apply` every tick with the stage, the current action
and the running skill's phase; the disturber fires once, at its trigger, and reports what it did.
It is the environment, so it may read and write the simulator directly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from schemas.pipeline import DisturbanceSpec
from schemas.scene import GearGeometry, PlateGeometry, SceneObject
from sim.relations import relations
from sim.view import WorldView

WORKSPACE_X = (0.25, 0.62)
WORKSPACE_Y = (-0.40, 0.40)
REACH_XY = (0.32, 0.68)
"""Disturbed parts land where the robot can still reach them top-down (m from its base axis): closer than
about 0.3 m the folded arm cannot hover a tool over a part (a part dropped at 0.25 m was unreachable)."""
KEEP_OUT = ((0.15, 0.45, 0.14),)
"""(x, y, radius) discs a part must not land in: the tool rack."""
GAP = 0.012
"""Free space kept around a part that lands on the table (m)."""
MAX_TRIES = 200


@dataclass(frozen=True)
class DisturbanceEvent:
    """What the disturber did."""

    type: str
    name: str
    part: str
    stage: int
    t: float
    before: tuple[float, float, float]
    after: tuple[float, float, float]

    @property
    def distance(self) -> float:
        """Horizontal distance the part was moved (m)."""
        return math.hypot(self.after[0] - self.before[0], self.after[1] - self.before[1])

    @property
    def detail(self) -> str:
        """One line for the execution trace."""
        b, a = (f"({v[0]:.3f}, {v[1]:.3f}, {v[2]:.3f})" for v in (self.before, self.after))
        return f"disturbance {self.type} ({self.name}): moved {self.part} {self.distance:.3f} m from {b} to {a}"


class Disturber:
    """Applies one disturbance of ``spec`` at its trigger; ``seed`` fixes stage, part and landing spot."""

    def __init__(self, spec: DisturbanceSpec, seed: int = 0, *, n_stages: int = 5) -> None:
        self.spec = spec
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        first = 1 if spec.type == "III" else 0
        if spec.stage is not None:
            self.stage = spec.stage
        else:
            self.stage = int(self._rng.integers(first, max(first + 1, n_stages)))
        self.fired: DisturbanceEvent | None = None
        """The event once the disturbance has happened (it happens at most once)."""

    def maybe_apply(
        self, world: WorldView, stage: int, current_action: Sequence[str] | None, phase: str
    ) -> DisturbanceEvent | None:
        """Apply the disturbance if this is its trigger; returns the event when it fired now.

        ``current_action`` is ``(action, *args)`` of the running step (e.g.
        ``("pick_up", "panda", "parallel_gripper", "gear1")``) or None; ``phase`` is the running
        skill's phase (``approach``, ``descend``…) or ``"stage_start"`` when a stage begins.
        """
        if self.fired is not None or stage != self.stage:
            return None
        spec = self.spec
        part: str | None
        if spec.type == "I":
            if not current_action or current_action[0] != "pick_up" or phase != "approach":
                return None
            part = current_action[-1]
            if world.body_pose(part)[0][2] > 0.01:
                return None  # only a part resting on the table is pushed around
        elif phase != "stage_start":
            return None
        elif spec.type == "II":
            part = self._unused_part(world, current_action)
        else:
            part = self._inserted_part(world, current_action)
        if part is None:
            return None
        return self._move(world, part, stage)

    # ------------------------------------------------------------------ choices
    def _unused_part(self, world: WorldView, current_action: Sequence[str] | None) -> str | None:
        facts = relations(world.model, world.data, world.scene)
        used = {f.args[0] for f in facts if f.predicate != "hold"} | {f.args[1] for f in facts if f.predicate == "hold"}
        used |= {f.args[1] for f in facts if f.predicate in ("is_engaged_with", "is_placed_on")}
        busy = set(current_action or ())
        candidates = [p for p in world.scene.ids("part") if p not in used and p not in busy]
        return str(self._rng.choice(candidates)) if candidates else None

    def _inserted_part(self, world: WorldView, current_action: Sequence[str] | None) -> str | None:
        facts = relations(world.model, world.data, world.scene)
        covered = {f.args[1] for f in facts if f.predicate in ("is_engaged_with", "is_placed_on")}
        held = {f.args[1] for f in facts if f.predicate == "hold"}
        busy = set(current_action or ())
        candidates = sorted(
            f.args[0] for f in facts if f.predicate == "is_inserted_to" and f.args[0] not in covered | held | busy
        )
        return str(self._rng.choice(candidates)) if candidates else None

    # ------------------------------------------------------------------ moving
    def _move(self, world: WorldView, part: str, stage: int) -> DisturbanceEvent | None:
        pos, _quat = world.body_pose(part)
        obj = world.scene.object(part)
        lo, hi = self.spec.displacement_m
        for _ in range(MAX_TRIES):
            d = float(self._rng.uniform(lo, hi))
            a = float(self._rng.uniform(-math.pi, math.pi))
            x, y = float(pos[0]) + d * math.cos(a), float(pos[1]) + d * math.sin(a)
            if self._free(world, obj, x, y):
                break
        else:
            return None
        turn = math.pi if isinstance(obj.geometry, GearGeometry) else 0.3  # plates keep roughly their yaw
        yaw = float(self._rng.uniform(-turn, turn))
        world.set_body_pose(part, (x, y, 0.0005), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))
        event = DisturbanceEvent(
            type=self.spec.type,
            name=self.spec.name,
            part=part,
            stage=stage,
            t=world.time,
            before=(float(pos[0]), float(pos[1]), float(pos[2])),
            after=(x, y, 0.0),
        )
        self.fired = event
        return event

    def _free(self, world: WorldView, obj: SceneObject, x: float, y: float) -> bool:
        r = _radius(obj)
        if not (WORKSPACE_X[0] <= x <= WORKSPACE_X[1] and WORKSPACE_Y[0] <= y <= WORKSPACE_Y[1]):
            return False
        if not REACH_XY[0] <= math.hypot(x, y) <= REACH_XY[1]:
            return False
        if any(math.hypot(x - kx, y - ky) < kr + r for kx, ky, kr in KEEP_OUT):
            return False
        for other in world.scene.objects:
            if other.id == obj.id or other.kind not in ("part", "fixed") or other.parent is not None:
                continue
            p, q = world.body_pose(other.id)
            g = other.geometry
            if isinstance(g, PlateGeometry):
                yaw = 2 * math.atan2(float(q[3]), float(q[0]))
                dx, dy = x - float(p[0]), y - float(p[1])
                lx = math.cos(yaw) * dx + math.sin(yaw) * dy
                ly = -math.sin(yaw) * dx + math.cos(yaw) * dy
                if abs(lx) < 0.5 * g.size[0] + r + GAP and abs(ly) < 0.5 * g.size[1] + r + GAP:
                    return False
            elif math.hypot(x - float(p[0]), y - float(p[1])) < _radius(other) + r + GAP:
                return False
        return True


def _radius(obj: SceneObject) -> float:
    g = obj.geometry
    if isinstance(g, GearGeometry):
        return g.radius + 2 * g.radius / g.teeth
    if isinstance(g, PlateGeometry):
        return 0.5 * math.hypot(g.size[0], g.size[1])
    return 0.05
