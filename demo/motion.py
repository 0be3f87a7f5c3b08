"""Kinematic motion of a demonstration: when and where the hand carries each part, timed to the narration.

Pure geometry and timing (no MuJoCo): the renderer asks :meth:`MotionPlan.at` for the poses at time t.
For each step the hand starts reaching at the onset of the step's first sentence, carries the part
above its goal, lowers it along the vertical (onto the shaft, onto the gear, over the shafts) and
lets go; it is back at rest shortly after the step's last sentence, and the scene is still until the
next step begins.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from demo.values import Sentence, StepTiming
from schemas.task import Subtask

Vec = tuple[float, float, float]
Quat = tuple[float, float, float, float]

CARRY_Z = 0.14
"""Height of a carried part's origin during the carry: clears the 0.082 m shaft tops."""
HOVER = 0.07
"""How far above its grasp point the hand hovers before it descends onto a part."""
AFTER_SPEECH_S = 1.0
"""The motion may run this long past the end of its last sentence."""
STILL_GAP_S = 0.35
"""Minimum still time before the next step's motion starts and at the end of the video."""

# phase boundaries as fractions of a step's motion window
_REACH, _DESCEND, _CLOSE, _LIFT, _CARRY, _LOWER, _OPEN = 0.18, 0.26, 0.31, 0.40, 0.62, 0.82, 0.87


@dataclass(frozen=True)
class Placement:
    """A body pose: position (m) and unit quaternion (w, x, y, z)."""

    pos: Vec
    quat: Quat = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class HandPose:
    """The hand: palm pose, and the half-distance between the two fingers (m)."""

    palm: Placement
    spread: float


@dataclass(frozen=True)
class Grip:
    """How the hand holds a part: palm height above the part origin, finger half-spread when closed, and the
    hand's yaw relative to the part (the fingers close along the hand's x axis)."""

    height: float
    spread: float
    yaw: float = 0.0


@dataclass(frozen=True)
class StepMotion:
    """One step's motion: its part, window [t0, t1], start and goal poses and the grip."""

    step: int
    part: str
    t0: float
    t1: float
    start: Placement
    goal: Placement
    grip: Grip

    def time(self, fraction: float) -> float:
        """The time at a fraction of this step's window."""
        return self.t0 + fraction * (self.t1 - self.t0)

    @property
    def settled_s(self) -> float:
        """When the part reaches its goal (and stays there)."""
        return self.time(_LOWER)


@dataclass(frozen=True)
class MotionPlan:
    """Every step's motion; :meth:`at` gives the poses of all moved parts and of the hand at time t."""

    steps: tuple[StepMotion, ...]
    rest: Placement
    open_extra: float = 0.02

    def timings(self) -> tuple[StepTiming, ...]:
        """Ground truth for the sidecar: when each step starts and when its part is settled."""
        return tuple(
            StepTiming(step=m.step, start_s=round(m.t0, 3), settled_s=round(m.settled_s, 3)) for m in self.steps
        )

    def at(self, t: float) -> tuple[dict[str, Placement], HandPose]:
        """Poses at time ``t``: each moved part (parts not yet touched are absent) and the hand."""
        parts: dict[str, Placement] = {}
        hand = HandPose(self.rest, 0.05)
        for m in self.steps:
            if t < m.t0:
                break
            if t >= m.t1:
                parts[m.part] = m.goal
                continue
            part, hand = self._during(m, (t - m.t0) / (m.t1 - m.t0))
            parts[m.part] = part
        return parts, hand

    def _during(self, m: StepMotion, f: float) -> tuple[Placement, HandPose]:
        grip, opened = m.grip, m.grip.spread + self.open_extra
        above_start = _lift(m.start, CARRY_Z)
        above_goal = _lift(m.goal, CARRY_Z)
        grasp_hand = _hand_over(m.start, grip)
        if f < _REACH:  # rest → hover over the part
            s = _ease(f / _REACH)
            palm = _interp(self.rest, _raise(grasp_hand, HOVER), s)
            return m.start, HandPose(palm, opened)
        if f < _DESCEND:
            palm = _interp(_raise(grasp_hand, HOVER), grasp_hand, _ease((f - _REACH) / (_DESCEND - _REACH)))
            return m.start, HandPose(palm, opened)
        if f < _CLOSE:
            s = _ease((f - _DESCEND) / (_CLOSE - _DESCEND))
            return m.start, HandPose(grasp_hand, opened + s * (grip.spread - opened))
        if f < _LIFT:
            part = _interp(m.start, above_start, _ease((f - _CLOSE) / (_LIFT - _CLOSE)))
        elif f < _CARRY:
            part = _interp(above_start, above_goal, _ease((f - _LIFT) / (_CARRY - _LIFT)))
        elif f < _LOWER:
            part = _interp(above_goal, m.goal, _ease((f - _CARRY) / (_LOWER - _CARRY)))
        else:
            part = m.goal
        goal_hand = _hand_over(m.goal, grip)
        if f < _LOWER:
            return part, HandPose(_hand_over(part, grip), grip.spread)
        if f < _OPEN:
            s = _ease((f - _LOWER) / (_OPEN - _LOWER))
            return part, HandPose(goal_hand, grip.spread + s * (opened - grip.spread))
        s = (f - _OPEN) / (1.0 - _OPEN)  # back off upwards, then return to rest
        up = _raise(goal_hand, HOVER)
        palm = _interp(goal_hand, up, _ease(3 * s)) if s < 1 / 3 else _interp(up, self.rest, _ease(1.5 * s - 0.5))
        return part, HandPose(palm, opened)


def step_windows(
    steps: Sequence[Subtask], sentences: Sequence[Sentence], duration_s: float
) -> tuple[tuple[float, float], ...]:
    """[t0, t1] per step: from the onset of its first sentence to just after its last one, never overlapping.

    A step no sentence describes gets the still time after the previous step (or the start).
    """
    n = len(steps)
    spoken: list[tuple[float, float] | None] = [None] * n
    for s in sentences:
        if s.step is None:
            continue
        prev = spoken[s.step]
        spoken[s.step] = (s.start_s, s.end_s) if prev is None else (min(prev[0], s.start_s), max(prev[1], s.end_s))
    onsets: list[float] = []
    for i in range(n):
        w = spoken[i]
        if w is not None:
            onsets.append(w[0])
            continue
        lo = onsets[-1] if onsets else 0.0
        hi = next((v[0] for v in spoken[i + 1 :] if v is not None), duration_s)
        onsets.append(lo + (hi - lo) / 2 if onsets else lo + (hi - lo) / 4)
    windows = []
    for i in range(n):
        t0 = onsets[i]
        w = spoken[i]
        natural = (w[1] if w is not None else t0 + 2.0) + AFTER_SPEECH_S
        limit = (onsets[i + 1] if i + 1 < n else duration_s) - STILL_GAP_S
        t1 = max(min(natural, limit), t0 + 0.5)
        windows.append((t0, t1))
    return tuple(windows)


def plan_motion(
    steps: Sequence[Subtask],
    sentences: Sequence[Sentence],
    duration_s: float,
    *,
    starts: Mapping[str, Placement],
    goals: Sequence[Placement],
    grips: Mapping[str, Grip],
    rest: Placement,
) -> MotionPlan:
    """Plan the hand's motion for ``steps`` (goal ``goals[i]`` for step i) timed to ``sentences``."""
    windows = step_windows(steps, sentences, duration_s)
    motions = tuple(
        StepMotion(step=i, part=st.part, t0=w[0], t1=w[1], start=starts[st.part], goal=goals[i], grip=grips[st.part])
        for i, (st, w) in enumerate(zip(steps, windows, strict=True))
    )
    return MotionPlan(steps=motions, rest=rest)


def yaw_quat(yaw: float) -> Quat:
    """The quaternion of a rotation by ``yaw`` about +z."""
    return (float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2)))


def _ease(s: float) -> float:
    """Minimum-jerk profile on [0, 1]: zero velocity and acceleration at both ends."""
    s = min(1.0, max(0.0, s))
    return s * s * s * (10 - 15 * s + 6 * s * s)


def _lift(p: Placement, z: float) -> Placement:
    return Placement((p.pos[0], p.pos[1], max(z, p.pos[2])), p.quat)


def _raise(p: Placement, dz: float) -> Placement:
    return Placement((p.pos[0], p.pos[1], p.pos[2] + dz), p.quat)


def quat_yaw(q: Quat) -> float:
    """The yaw (rotation about +z) of a quaternion (w, x, y, z)."""
    w, x, y, z = q
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def _hand_over(part: Placement, grip: Grip) -> Placement:
    """The palm above a part's origin, turned with the part's yaw plus the grip's."""
    return Placement((part.pos[0], part.pos[1], part.pos[2] + grip.height), yaw_quat(quat_yaw(part.quat) + grip.yaw))


def _interp(a: Placement, b: Placement, s: float) -> Placement:
    pa, pb = np.asarray(a.pos), np.asarray(b.pos)
    pos = pa + s * (pb - pa)
    return Placement((float(pos[0]), float(pos[1]), float(pos[2])), _slerp(a.quat, b.quat, s))


def _slerp(qa: Quat, qb: Quat, s: float) -> Quat:
    a, b = np.asarray(qa, float), np.asarray(qb, float)
    dot = float(a @ b)
    if dot < 0:
        b, dot = -b, -dot
    if dot > 0.9995:
        q = a + s * (b - a)
    else:
        theta = np.arccos(dot)
        q = (np.sin((1 - s) * theta) * a + np.sin(s * theta) * b) / np.sin(theta)
    q = q / np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
