"""The robot's pose knowledge: estimates from M2 (``retrieve_pose``), kept up by tracking (thread B).

Skills ask a :class:`sim.poses.PoseSource`; here that is :class:`BeliefPoses`, which answers from the
estimates only — a part whose pose is unknown, or was lost, has no answer. Fixed objects and tools are
known a priori (the cell's calibration). A held part's pose follows the robot's own kinematics.

The observation model (the stand-in for the perception runtime's M2 and tracker) is
:class:`NoisyObserver`: the true pose plus Gaussian noise (default σ = 0.5 mm in position, 0.5° in
yaw: ``DEFAULT_NOISE``), seeded per trial. It is the default perception noise of the study.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.poses import PoseTuple
from sim.world import SimWorld


@dataclass(frozen=True)
class Noise:
    """Perception noise: position σ (m) per axis, yaw σ (rad), and the chance a look finds nothing."""

    position_m: float = 0.0005
    yaw_rad: float = math.radians(0.5)
    miss: float = 0.02


DEFAULT_NOISE = Noise()
"""The study's default perception noise (not zero)."""


class NoisyObserver:
    """Observes object poses from the simulation with seeded noise (M2 / tracker stand-in)."""

    def __init__(self, world: SimWorld, noise: Noise = DEFAULT_NOISE, seed: int = 0) -> None:
        self.world = world
        self.noise = noise
        self.rng = np.random.default_rng(seed)

    def observe(self, name: str, *, may_miss: bool = False) -> PoseTuple | None:
        """One noisy observation of ``name``; ``None`` on a miss (only when ``may_miss``)."""
        if may_miss and self.rng.random() < self.noise.miss:
            return None
        pos, quat = self.world.body_pose(name)
        pos = pos + self.rng.normal(0.0, self.noise.position_m, 3) * np.array([1.0, 1.0, 0.5])
        dyaw = float(self.rng.normal(0.0, self.noise.yaw_rad))
        rot = np.array([math.cos(dyaw / 2), 0.0, 0.0, math.sin(dyaw / 2)])
        return pos, _qmul(rot, quat)


class BeliefPoses:
    """What the robot knows of poses: estimates per object, a priori poses for fixed objects and tools."""

    def __init__(self, world: SimWorld, observer: NoisyObserver, held: Callable[[], str | None]) -> None:
        self.world = world
        self.observer = observer
        self.estimates: dict[str, PoseTuple] = {}
        self._known = {o.id for o in world.scene.objects if o.kind in ("fixed", "tool")}
        self._held = held

    def pose(self, name: str) -> PoseTuple | None:
        """The estimate of ``name`` (the held part: observed live), or None when unknown."""
        if name in self._known:
            return self.world.body_pose(name)
        if name == self._held():
            seen = self.observer.observe(name)
            if seen is not None:
                self.estimates[name] = seen
            return seen
        return self.estimates.get(name)

    def forget(self, name: str) -> None:
        """The pose of ``name`` is lost."""
        self.estimates.pop(name, None)


class RetrieveSource:
    """The pose source a ``retrieve_pose`` skill gets: a fresh M2 estimate, stored as the belief."""

    def __init__(self, belief: BeliefPoses) -> None:
        self.belief = belief

    def pose(self, name: str) -> PoseTuple | None:
        """Estimate ``name`` now (may miss) and remember it."""
        if name in self.belief._known:
            return self.belief.pose(name)
        seen = self.belief.observer.observe(name, may_miss=True)
        if seen is not None:
            self.belief.estimates[name] = seen
        return seen


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
