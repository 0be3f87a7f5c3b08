"""The executor's proprioceptive facts: what the robot knows about its own tool without a camera."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from bt.synthesize import synthesize_subtree
from execution.update_rules import proprioception
from schemas import Fact, Subtask, WorldState
from sim.robot import Robot
from sim.world import SimWorld
from specs import load_domain, load_scene


@pytest.fixture(scope="module")
def robot() -> Iterator[Robot]:
    world = SimWorld()
    yield Robot(world)
    world.close()


def test_a_part_still_in_the_fingers_after_a_failed_lift_is_held(robot: Robot) -> None:
    """A pick-up that fails after the grasp (the lift did not reach) leaves the part in the hand: ω must say
    so, or a replan can neither use the part nor free the gripper (a cyclic sub-goal)."""
    domain, scene = load_domain(), load_scene()
    robot.attach_part("gear2")
    try:
        facts = {f for f in scene.initial_state.facts if f.predicate != "hold" or f.args[0] == scene.robot}
        proprioception(facts, robot, scene)
        tool = robot.mounted
        assert Fact(predicate="hold", args=(tool, "gear2")) in facts
        assert Fact(predicate="is_empty", args=(tool,)) not in facts
        facts.add(Fact(predicate="is_inserted_to", args=("compound_gear", "shaft2")))
        tree = synthesize_subtree(
            Subtask(skill="engage", part="gear2", target="compound_gear"), WorldState(facts=tuple(facts)), domain, scene
        )
        assert "pick_up" not in tree.model_dump_json()  # it engages the gear it holds
        assert "engage" in tree.model_dump_json()
    finally:
        robot.detach_part()
    facts = {Fact(predicate="hold", args=(robot.mounted, "gear2"))}
    proprioception(facts, robot, scene)
    assert Fact(predicate="hold", args=(robot.mounted, "gear2")) not in facts
    assert Fact(predicate="is_empty", args=(robot.mounted,)) in facts
