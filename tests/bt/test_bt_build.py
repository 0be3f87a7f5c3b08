"""Schema → py_trees: memory-less composites, leaves over the World, pre-emption in the same tick."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from bt import ActionLeaf, SymbolicWorld, build
from schemas import Action, BTNode, Condition, Domain, Fact, Scene, Selector, Sequence


def _cond(text: str) -> Condition:
    fact = Fact.parse(text)
    return Condition(predicate=fact.predicate, args=fact.args)


def _unit(target: str, *pre: BTNode, action: Action) -> Selector:
    return Selector(children=(_cond(target), Sequence(children=(*pre, action))))


PICK = Action(action="pick_up", args=("panda", "parallel_gripper", "gear2"))
POSE = Action(action="retrieve_pose", args=("gear2",))


def _pick_unit() -> Selector:
    return _unit(
        "hold(parallel_gripper, gear2)",
        _cond("can_manipulate(parallel_gripper, gear2)"),
        _cond("hold(panda, parallel_gripper)"),
        _cond("is_empty(parallel_gripper)"),
        _unit("pose_is_known(gear2)", action=POSE),
        action=PICK,
    )


def _leaf(tree: py_trees.behaviour.Behaviour, path: str) -> py_trees.behaviour.Behaviour:
    return next(b for b in tree.iterate() if getattr(b, "path", None) == path)


def test_composites_are_memoryless_and_carry_paths(domain: Domain, scene: Scene) -> None:
    tree = build(_pick_unit(), SymbolicWorld(domain, scene))
    composites = [b for b in tree.iterate() if isinstance(b, py_trees.composites.Composite)]
    assert len(composites) == 4
    assert all(c.memory is False for c in composites)  # type: ignore[attr-defined]
    paths = {b.path for b in tree.iterate()}  # type: ignore[attr-defined]
    assert {"root", "root/0", "root/1", "root/1/3/1/0", "root/1/4"} <= paths
    assert _leaf(tree, "root/1/4").name == "pick_up(panda, parallel_gripper, gear2)"


def test_leaves_start_step_and_never_block(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=3)
    tree = build(_pick_unit(), world)
    statuses = []
    for _ in range(8):
        tree.tick_once()
        statuses.append(tree.status)
        if tree.status == Status.SUCCESS:
            break
    # retrieve_pose takes 3 steps; pick_up starts in the tick retrieve_pose succeeds (the sequence
    # moves on at once) and takes 3 steps: success on the 5th tick, RUNNING before
    assert statuses == [Status.RUNNING] * 4 + [Status.SUCCESS]
    assert world.state.holds(Fact.parse("hold(parallel_gripper, gear2)"))


def test_precondition_turning_false_halts_the_running_action_in_the_same_tick(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=10)
    world.add("pose_is_known(gear2)")
    events: list[tuple[str, str]] = []
    tree = build(_pick_unit(), world, listener=lambda e, p, a, r: events.append((e, p)))
    tree.tick_once()
    tree.tick_once()
    pick = _leaf(tree, "root/1/4")
    assert pick.status == Status.RUNNING and world.running == (PICK,)
    world.remove("is_empty(parallel_gripper)")  # a plain precondition becomes false
    tree.tick_once()
    assert events == [("start", "root/1/4"), ("halt", "root/1/4")]
    assert pick.status == Status.INVALID
    assert world.running == ()
    assert tree.status == Status.FAILURE


def test_lost_pose_preempts_the_action_for_the_recovery_unit_in_the_same_tick(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=10)
    world.add("pose_is_known(gear2)")
    events: list[tuple[str, str]] = []
    tree = build(_pick_unit(), world, listener=lambda e, p, a, r: events.append((e, p)))
    tree.tick_once()
    world.remove("pose_is_known(gear2)")
    tree.tick_once()
    assert events == [("start", "root/1/4"), ("start", "root/1/3/1/0"), ("halt", "root/1/4")]
    assert world.running == (POSE,)
    assert tree.status == Status.RUNNING


def test_target_becoming_true_preempts_the_running_action(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=10)
    world.add("pose_is_known(gear2)")
    tree = build(_pick_unit(), world)
    tree.tick_once()
    world.add("hold(parallel_gripper, gear2)")  # someone else achieved the unit's target
    tree.tick_once()
    assert tree.status == Status.SUCCESS
    assert world.running == ()
    assert isinstance(_leaf(tree, "root/1/4"), ActionLeaf)
    assert _leaf(tree, "root/1/4").status == Status.INVALID


def test_action_failure_message_reaches_the_leaf(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene)
    tree = build(Sequence(children=(PICK,)), world)  # pose unknown: the bare action fails
    tree.tick_once()
    assert tree.status == Status.FAILURE
    assert "pose_is_known(gear2)" in _leaf(tree, "root/0").feedback_message
