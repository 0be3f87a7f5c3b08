"""Rule 2 leaves the relations of parts the robot acts on alone: it neither adds nor *removes* them.

Kills the mutant that drops ``part in involved`` from the contradiction check of ``relation_evidence``
(a part being inserted, seen beside its shaft mid-motion, would lose its relation).
"""

from __future__ import annotations

import numpy as np

from perception.masks import InstanceFrame
from perception.pose import PoseEstimate
from perception.tracker import MaskObservation
from perception.update_state import RuleMemory, UpdateRules, relation_validity, update_memory, update_state
from schemas.bt import Action
from schemas.scene import Pose, Scene
from schemas.world import Fact, WorldState
from sim.parts import height
from specs import load_scene

RULES = UpdateRules(confirm_frames=1)
INSERTED = Fact.parse("is_inserted_to(gear1, shaft1)")
SCENE: Scene = load_scene()


def _beside_shaft1() -> PoseEstimate:
    """gear1 resting on the base plate 2 cm beside shaft1: perception contradicts the insertion."""
    base = SCENE.object("base_plate")
    x, y, _ = SCENE.object("shaft1").pose.position
    p = (x + 0.02, y, base.pose.position[2] + height(base))
    return PoseEstimate(
        name="gear1", pose=Pose(position=p, yaw=0.0), t=1.0, points=200, completeness=1.0,
        top_z=p[2], fit="circle", arc=0.9, round=True,
    )  # fmt: skip


def test_an_involved_part_keeps_a_contradicted_relation() -> None:
    state = WorldState(facts=(INSERTED,))
    seen = {"gear1": _beside_shaft1()}
    assert not relation_validity(state, seen, RuleMemory(), SCENE, RULES).holds(INSERTED)  # idle: removed
    kept = relation_validity(state, seen, RuleMemory(), SCENE, RULES, involved={"gear1"})
    assert kept == state


def test_update_state_keeps_the_relation_of_the_current_actions_part() -> None:
    state = WorldState(facts=(INSERTED,))
    seen = {"gear1": _beside_shaft1()}
    m1 = MaskObservation(t=1.0, frame=InstanceFrame(t=1.0, masks=(), depth=np.zeros((4, 4), np.float32)), tracks={})
    acting = Action(action="pick_up", args=("panda", "wide_gripper", "gear1"))
    out = update_state(state, acting, m1, seen, scene=SCENE, memory=RuleMemory(), rules=RULES)
    assert out.holds(INSERTED)
    idle = update_state(state, None, m1, seen, scene=SCENE, memory=RuleMemory(), rules=RULES)
    assert not idle.holds(INSERTED)


def test_no_contradiction_strikes_for_an_involved_part() -> None:
    state = WorldState(facts=(INSERTED,))
    seen = {"gear1": _beside_shaft1()}
    acting = Action(action="pick_up", args=("panda", "wide_gripper", "gear1"))
    memory = update_memory(RuleMemory(), state, state, acting, seen, SCENE, UpdateRules())
    assert not [k for k in memory.strikes if k.startswith("contradicted:")]
    idle = update_memory(RuleMemory(), state, state, None, seen, SCENE, UpdateRules())
    assert f"contradicted:{INSERTED}" in idle.strikes
