"""bt.failure.failed_node on small trees ticked in the symbolic world: which leaf a FAILURE came from, the stage
of a goal condition r_j in an extended tree, and the reason (the action's, or the condition that does not hold)."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from bt import SymbolicWorld, build, failed_node
from schemas import Action, Condition, Domain, Fact, Scene, Selector, Sequence


def _cond(text: str) -> Condition:
    fact = Fact.parse(text)
    return Condition(predicate=fact.predicate, args=fact.args)


def _leaf(tree: py_trees.behaviour.Behaviour, path: str) -> py_trees.behaviour.Behaviour:
    return next(b for b in tree.iterate() if getattr(b, "path", None) == path)


FALSE = ("hold(parallel_gripper, gear1)", "hold(parallel_gripper, gear2)", "hold(parallel_gripper, gear3)")


def test_a_selector_fails_at_its_last_child(domain: Domain, scene: Scene) -> None:
    tree = build(Selector(children=tuple(_cond(t) for t in FALSE)), SymbolicWorld(domain, scene))
    tree.tick_once()
    found = failed_node(tree)
    assert found is not None and found.path == "root/2" and found.stage is None
    assert found.node == _cond(FALSE[2]) and found.reason == f"{_leaf(tree, 'root/2').name} does not hold"


def test_a_failing_goal_condition_names_its_stage(domain: Domain, scene: Scene) -> None:
    holds = str(scene.initial_state.facts[0])
    stage = Sequence(children=(Action(action="retrieve_pose", args=("gear2",)),))
    tree = build(Sequence(children=(_cond(holds), _cond(FALSE[1]), stage)), SymbolicWorld(domain, scene))
    tree.tick_once()
    found = failed_node(tree)  # r_0, r_1 and b_2: the first two children are goals
    assert found is not None and found.path == "root/1" and found.stage == 1
    assert failed_node(tree, goals=1) == found.model_copy(update={"stage": None})  # r_1 is no goal when told so


def test_a_failing_action_gives_the_worlds_reason(domain: Domain, scene: Scene) -> None:
    pick = Action(action="pick_up", args=("panda", "parallel_gripper", "gear2"))  # its pose is not known yet
    tree = build(Sequence(children=(pick,)), SymbolicWorld(domain, scene))
    tree.tick_once()
    assert tree.status == Status.FAILURE
    found = failed_node(tree, goals=0)
    assert found is not None and found.path == "root/0" and found.node == pick and found.stage is None
    assert found.reason and found.reason == _leaf(tree, "root/0").feedback_message


def test_a_tree_that_did_not_fail_has_no_failed_node(domain: Domain, scene: Scene) -> None:
    holds = str(scene.initial_state.facts[0])
    tree = build(Sequence(children=(_cond(holds),)), SymbolicWorld(domain, scene))
    tree.tick_once()
    assert tree.status == Status.SUCCESS and failed_node(tree) is None
