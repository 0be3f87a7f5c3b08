"""Thread B's update of ω^t from the tracker's observations: the paper's three rules, as the executor applies them.

1. *Position invariance*: a part the robot is not handling keeps its relations as long as the tracker
   sees it where it was (small motion is tracked: the estimate follows the observation).
2. *Pose consistency*: a part seen more than ``LOST_M`` away from its estimate (or whose estimate the
   tracker lost) was moved by someone else: ``pose_is_known`` is dropped and the pose forgotten, so the
   tree re-estimates it before using it.
3. *Relation validity*: relations of a moved part, and of parts resting on it, no longer hold and are
   dropped (a pulled-off gear is no longer ``is_inserted_to`` its shaft); the gripper's own relations
   follow proprioception (a part that slipped out is no longer held; the tool is empty).

This is the executor's stand-in for ``perception.update_state`` until that module lands; it works on
estimates, never on the simulator's object identities or relations.
"""

from __future__ import annotations

import numpy as np

from execution.estimates import BeliefPoses
from execution.hand import HandState
from schemas import Fact, Scene
from sim.robot import Robot

LOST_M = 0.02
"""An unexpected jump larger than this (m) loses the track of a part."""

RELATIONS = ("is_inserted_to", "is_engaged_with", "is_placed_on")


def track(facts: set[Fact], poses: BeliefPoses, robot: Robot) -> set[Fact]:
    """ω^t after one perception update (a new set; ``facts`` is not changed)."""
    out = set(facts)
    lost: list[str] = []
    for part in sorted(poses.estimates):
        if part == robot.held:
            continue
        seen = poses.observer.observe(part, may_miss=True)
        if seen is None:
            continue  # occluded this frame: keep the estimate
        if float(np.linalg.norm(seen[0] - poses.estimates[part][0])) > LOST_M:
            lost.append(part)
        else:
            poses.estimates[part] = seen
    for part in _with_dependents(lost, out):
        poses.forget(part)
        out.discard(Fact(predicate="pose_is_known", args=(part,)))
        out.difference_update({f for f in out if f.predicate in RELATIONS and f.args[0] == part})
    return out


def _with_dependents(lost: list[str], facts: set[Fact]) -> list[str]:
    """The lost parts plus every part engaged with or placed on one of them (they moved together)."""
    out = list(lost)
    grew = True
    while grew:
        grew = False
        for f in facts:
            if f.predicate in ("is_engaged_with", "is_placed_on") and f.args[1] in out and f.args[0] not in out:
                out.append(f.args[0])
                grew = True
    return out


def proprioception(facts: set[Fact], robot: HandState, scene: Scene) -> None:
    """The robot knows what it has mounted and whether its tool holds a part (in place; call it between
    actions only: a running skill changes these facts itself and its action unit would see them flip)."""
    for tool in scene.ids("tool"):
        mounted = Fact(predicate="hold", args=(scene.robot, tool))
        if tool == robot.mounted:
            facts.add(mounted)
        else:
            facts.discard(mounted)
    tool = robot.mounted
    held = {f for f in facts if f.predicate == "hold" and f.args[0] == tool}
    for f in held:
        if f.args[1] != robot.held:
            facts.discard(f)
    if robot.held is None:
        facts.add(Fact(predicate="is_empty", args=(tool,)))
    else:  # the fingers are closed on the part it grasped (a failed lift still has it in the hand)
        facts.discard(Fact(predicate="is_empty", args=(tool,)))
        facts.add(Fact(predicate="hold", args=(tool, robot.held)))
