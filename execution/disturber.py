"""The external disturber of the study: types I, II, III from ``specs/disturbances/*.yaml``, seeded.

- I (trigger ``approach``): while the robot approaches the part of the current stage's pick-up, the
  part is pushed ``displacement_m`` across the table.
- II (``stage_start``): at the start of a stage, a part not used yet is pushed.
- III (``after_insert``): right after an insert/engage succeeds, a part inserted in an *earlier* stage
  (nothing stacked on it) is pulled off its shaft and dropped on the table; in a one-subtask assembly it
  is the part just inserted.

Each trial gets one disturbance; the stage it hits is drawn from the seed (``DisturbanceSpec.stage``
fixes it). Parts are moved by teleporting their free body to a clear spot on the table (away from the
other parts, the base plate and the tool rack, within reach), as a person's hand would put them.
This is the executor's own disturber; it reads the simulator (it *is* the outside world), never ω^t.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from execution.plant import Disturbance, Moment
from schemas import DisturbanceSpec, Scene, Subtask
from schemas.scene import GearGeometry, PlateGeometry

if TYPE_CHECKING:
    from execution.sim_plant import SimPlant

INSERTING = ("insert", "engage")
"""Actions after which type III may strike (not ``place``: the cover plate then shields the shafts)."""

TABLE_X = (0.22, 0.66)
TABLE_Y = (-0.45, 0.45)
REACH = 0.72
PLATE_KEEP_OUT = ((0.47, 0.63), (-0.17, 0.17))
RACK_KEEP_OUT = ((0.05, 0.25), (0.33, 0.57))
FINGER_MARGIN = 0.03
"""Room around a moved part for the fingers to close on it (m)."""


def footprint(scene: Scene, part: str) -> float:
    """Radius of the circle that covers the part seen from above (m)."""
    g = scene.object(part).geometry
    if isinstance(g, GearGeometry):
        return g.radius + 0.004
    if isinstance(g, PlateGeometry):
        return 0.5 * math.hypot(g.size[0], g.size[1])
    return 0.05


class Disturber:
    """One seeded disturbance per trial, applied at its trigger."""

    def __init__(self, spec: DisturbanceSpec, seed: int) -> None:
        self.spec = spec
        self.rng = np.random.default_rng([seed, 7919, ord(spec.type[-1]) + len(spec.type)])
        self.stage: int | None = spec.stage
        self.done = False

    def __call__(self, moment: Moment, plant: SimPlant) -> tuple[Disturbance, ...]:
        """Apply the disturbance when its trigger comes; at most once per trial."""
        if self.done:
            return ()
        if self.stage is None:
            self.stage = self._draw_stage(moment.subtasks)
        if moment.stage != self.stage:
            return ()
        kind = self.spec.type
        if kind == "I" and moment.trigger == "tick":
            return self._type_i(moment, plant)
        if kind == "II" and moment.trigger == "stage_start":
            return self._type_ii(moment, plant)
        if kind == "III" and moment.trigger == "action_done":
            return self._type_iii(moment, plant)
        return ()

    # ------------------------------------------------------------------ triggers
    def _draw_stage(self, subtasks: tuple[Subtask, ...]) -> int:
        n = len(subtasks)
        if self.spec.type == "III":
            eligible = [i for i, s in enumerate(subtasks) if s.skill in INSERTING and (i > 0 or n == 1)]
            return int(self.rng.choice(eligible)) if eligible else 0
        if self.spec.type == "II" and n > 1:
            return int(self.rng.integers(0, n - 1))  # a stage with parts still unused after it
        return int(self.rng.integers(0, n))

    def _type_i(self, moment: Moment, plant: SimPlant) -> tuple[Disturbance, ...]:
        part = moment.subtasks[moment.stage].part
        running = moment.running
        active = plant.bt_world.active
        if running is None or running.action != "pick_up" or part not in running.args or active is None:
            return ()
        if active[1].phase != "approach":
            return ()
        return self._push(plant, part, moment, "moved during the approach")

    def _type_ii(self, moment: Moment, plant: SimPlant) -> tuple[Disturbance, ...]:
        used = {s.part for s in moment.subtasks[: moment.stage + 1]}
        later = [s.part for s in moment.subtasks[moment.stage + 1 :] if s.part not in used]
        others = [p for p in plant.scene.ids("part") if p not in used and p not in later]
        pool = later or others
        if not pool:
            self.done = True
            return ()
        for part in self.rng.permutation(sorted(pool)):
            applied = self._push(plant, str(part), moment, "an unused part moved")
            if applied:
                return applied
        return ()

    def _type_iii(self, moment: Moment, plant: SimPlant) -> tuple[Disturbance, ...]:
        running = moment.running
        if running is None or running.action not in INSERTING:
            return ()
        subtasks = moment.subtasks
        if len(subtasks) == 1:
            candidates = [0]
        else:
            stacked = {s.target for s in subtasks if s.skill == "engage"}
            candidates = [
                j
                for j in moment.completed
                if j < moment.stage and subtasks[j].skill == "insert" and subtasks[j].part not in stacked
            ]
        if not candidates:
            self.done = True
            return ()
        j = int(self.rng.choice(candidates))
        return self._push(plant, subtasks[j].part, moment, f"pulled off {subtasks[j].target}", lift=True)

    # ------------------------------------------------------------------ moving parts
    def _push(
        self, plant: SimPlant, part: str, moment: Moment, why: str, *, lift: bool = False
    ) -> tuple[Disturbance, ...]:
        sim = plant.sim
        pos, quat = sim.body_pose(part)
        lo, hi = self.spec.displacement_m
        spot = self._clear_spot(plant, part, pos, lo, hi)
        if spot is None:
            return ()
        x, y, d = spot
        yaw = float(self.rng.uniform(-math.pi, math.pi)) if lift else None
        q = [float(v) for v in quat] if yaw is None else [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        sim.set_body_pose(part, (x, y, 0.0005), q)
        self.done = True
        stage = next((i for i, s in enumerate(moment.subtasks) if s.part == part), None)
        detail = f"{why}: {d:.3f} m to ({x:.3f}, {y:.3f})"
        return (Disturbance(type=self.spec.type, part=part, stage=stage, detail=detail),)

    def _clear_spot(
        self, plant: SimPlant, part: str, pos: np.ndarray, lo: float, hi: float
    ) -> tuple[float, float, float] | None:
        scene = plant.scene
        radius = footprint(scene, part)
        others = [(plant.sim.body_pose(p)[0], footprint(scene, p)) for p in scene.ids("part") if p != part]
        for _ in range(200):
            d = float(self.rng.uniform(lo, hi))
            a = float(self.rng.uniform(-math.pi, math.pi))
            x, y = float(pos[0]) + d * math.cos(a), float(pos[1]) + d * math.sin(a)
            if self._free(x, y, radius, others):
                return x, y, d
        for _ in range(400):  # far from its old place is fine too (III: off the plate)
            x, y = float(self.rng.uniform(*TABLE_X)), float(self.rng.uniform(*TABLE_Y))
            d = math.hypot(x - float(pos[0]), y - float(pos[1]))
            if lo <= d and self._free(x, y, radius, others):
                return x, y, d
        return None

    @staticmethod
    def _free(x: float, y: float, radius: float, others: list[tuple[np.ndarray, float]]) -> bool:
        edge = min(radius, 0.07)  # a plate may reach over the work area's edge, the table goes on
        if not (TABLE_X[0] + edge <= x <= TABLE_X[1] - edge and TABLE_Y[0] + edge <= y <= TABLE_Y[1] - edge):
            return False
        if math.hypot(x, y) > REACH:
            return False
        room = radius + FINGER_MARGIN
        for (x0, x1), (y0, y1) in (PLATE_KEEP_OUT, RACK_KEEP_OUT):
            if x0 - room < x < x1 + room and y0 - room < y < y1 + room:
                return False
        return all(math.hypot(x - float(p[0]), y - float(p[1])) > radius + r + 0.02 for p, r in others)
