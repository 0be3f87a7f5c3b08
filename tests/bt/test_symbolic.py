"""The symbolic world: durations, STRIPS effects, failing preconditions, halting, static constraints."""

from __future__ import annotations

from bt import ActionStatus, Outcome, SymbolicWorld, World
from schemas import Action, Domain, Fact, Scene

PICK = Action(action="pick_up", args=("panda", "parallel_gripper", "gear2"))


def test_implements_the_world_protocol(domain: Domain, scene: Scene) -> None:
    assert isinstance(SymbolicWorld(domain, scene), World)


def test_action_succeeds_after_its_duration_and_applies_effects(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=3)
    world.add("pose_is_known(gear2)")
    world.start(PICK)
    assert world.step(PICK) == ActionStatus.RUNNING
    assert world.step(PICK) == ActionStatus.RUNNING
    assert world.running == (PICK,)
    assert world.step(PICK) == ActionStatus.SUCCESS
    state = world.state
    assert state.holds(Fact.parse("hold(parallel_gripper, gear2)"))
    assert not state.holds(Fact.parse("is_empty(parallel_gripper)"))
    assert world.running == ()


def test_unmet_precondition_fails_at_start_with_a_reason(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene)
    assert world.unmet(PICK) == (Fact.parse("pose_is_known(gear2)"),)
    world.start(PICK)
    result = world.step(PICK)
    assert result.outcome is Outcome.FAILURE
    assert "pose_is_known(gear2)" in result.reason
    assert not world.state.holds(Fact.parse("hold(parallel_gripper, gear2)"))


def test_precondition_lost_while_running_fails_the_action(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=5)
    world.add("pose_is_known(gear2)")
    world.start(PICK)
    assert world.step(PICK).outcome is Outcome.RUNNING
    world.remove("pose_is_known(gear2)")
    assert world.step(PICK).outcome is Outcome.FAILURE


def test_halt_discards_the_action_without_effects(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=2)
    world.add("pose_is_known(gear2)")
    before = world.state
    world.start(PICK)
    world.step(PICK)
    world.halt(PICK)
    assert world.running == ()
    assert world.state == before
    assert world.step(PICK).outcome is Outcome.FAILURE  # stepping a halted action is an error


def test_static_constraints_come_from_the_scene(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene)
    assert world.evaluate(Fact.parse("can_manipulate(wide_gripper, gear1)"))
    assert not world.evaluate(Fact.parse("can_manipulate(parallel_gripper, gear1)"))
    world.add("can_manipulate(parallel_gripper, gear1)")  # ω cannot change a constraint
    assert not world.evaluate(Fact.parse("can_manipulate(parallel_gripper, gear1)"))


def test_unknown_action_and_wrong_arity_fail_instead_of_raising(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, durations={"retrieve_pose": 2})
    for action in (Action(action="fly", args=("gear1",)), Action(action="retrieve_pose", args=())):
        world.start(action)
        result = world.step(action)
        assert result.outcome is Outcome.FAILURE and result.reason
    pose = Action(action="retrieve_pose", args=("gear1",))
    world.start(pose)
    assert world.step(pose).outcome is Outcome.RUNNING  # per-action duration override
    assert world.step(pose).outcome is Outcome.SUCCESS
