"""SVR/LCR checks: each mutation of a good plan is caught by a diagnostic that names the node."""

from __future__ import annotations

import json

import pydantic
import pytest

from bt import Diagnostic, check_lcr, check_plan, check_svr, diagnostics_json
from schemas import Action, BTNode, BTPlan, Condition, Domain, Fact, Scene, Selector, Sequence
from schemas.domain import ActionDef, Parameter


def _at(node: BTNode, path: str) -> BTNode:
    for i in (int(p) for p in path.split("/")[1:]):
        assert isinstance(node, Sequence | Selector)
        node = node.children[i]
    return node


def _edit(node: BTNode, path: list[int], new: BTNode | None) -> BTNode:
    """``node`` with the node at ``path`` replaced by ``new`` (removed when None)."""
    if not path:
        assert new is not None
        return new
    assert isinstance(node, Sequence | Selector)
    i, rest = path[0], path[1:]
    children = list(node.children)
    if not rest and new is None:
        del children[i]
    else:
        children[i] = _edit(children[i], rest, new)
    return node.model_copy(update={"children": tuple(children)})


def _mutate(plan: BTPlan, path: str, new: BTNode | None) -> BTPlan:
    stage, *indices = path.split("/")
    i = int(stage[1:])
    trees = list(plan.subtrees)
    trees[i] = _edit(trees[i], [int(x) for x in indices], new)
    return plan.model_copy(update={"subtrees": tuple(trees)})


def _rules(plan: BTPlan, domain: Domain, scene: Scene) -> set[tuple[str, str]]:
    return {(d.path, d.rule) for d in check_plan(plan, domain, scene).diagnostics}


PICK0 = "b0/1/1/1/4"  # pick_up(panda, wide_gripper, gear1) in b_0
INSERT0 = "b0/1/2"  # insert(wide_gripper, gear1, shaft1)


def test_paths_point_where_the_tests_think(plan5: BTPlan) -> None:
    assert _at(plan5.subtrees[0], "b0/1/1/1/4".replace("b0", "root")) == Action(
        action="pick_up", args=("panda", "wide_gripper", "gear1")
    )
    assert _at(plan5.subtrees[0], "root/1/2") == Action(action="insert", args=("wide_gripper", "gear1", "shaft1"))
    assert _at(plan5.subtrees[0], "root/1/1/1/2") == Condition(predicate="is_empty", args=("wide_gripper",))


def test_removing_a_precondition_is_caught_at_the_action(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, "b0/1/1/1/2", None)  # drop is_empty(wide_gripper) from pick_up's sequence
    result = check_plan(mutated, domain, scene)
    found = [d for d in result.diagnostics if d.rule == "missing_precondition"]
    assert [(d.path, "is_empty(wide_gripper)" in d.message) for d in found] == [("b0/1/1/1/3", True)]
    assert result.svr_rate == pytest.approx(0.8) and not result.ok


def test_removing_a_recovery_unit_is_caught_by_both_checks(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, "b0/1/1/1/3", None)  # drop the retrieve_pose(gear1) unit
    rules = _rules(mutated, domain, scene)
    assert ("b0/1/1/1/3", "missing_precondition") in rules
    assert ("b0/1/1/1/3", "precondition_unmet") in rules  # pick_up starts without a pose
    assert ("b0/1/1/1/3", "goal_not_reached") in rules


def test_swapping_two_subtrees_is_caught_by_lcr(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    trees = plan5.subtrees
    swapped = plan5.model_copy(update={"subtrees": (trees[0], trees[2], trees[1], *trees[3:])})
    result = check_plan(swapped, domain, scene)
    assert result.svr_rate == 1.0
    assert ("b1/1/1", "goal_not_reached") in {(d.path, d.rule) for d in result.stages[1].lcr}
    assert "is_inserted_to(compound_gear, shaft2)" in result.stages[1].lcr[0].message
    assert not result.stages[1].lcr_ok and not result.stages[2].lcr_ok


def test_swapping_an_action_with_a_unit_is_caught_by_svr(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    body = plan5.subtrees[0].children[1]  # type: ignore[union-attr]
    assert isinstance(body, Sequence)
    c = body.children
    mutated = _mutate(plan5, "b0/1", body.model_copy(update={"children": (c[0], c[2], c[1])}))
    rules = _rules(mutated, domain, scene)
    assert ("b0/1/1", "action_unit") in rules  # insert is no longer last in its sequence


def test_unknown_action_is_named(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, "b0/1/1/1/3/1/0", Action(action="locate", args=("gear1",)))
    result = check_plan(mutated, domain, scene)
    d = next(d for d in result.diagnostics if d.rule == "unknown_action")
    assert d.path == "b0/1/1/1/3/1/0" and "'locate'" in d.message and "retrieve_pose" in d.message
    assert not result.stages[0].lcr_ok  # the world cannot run it either


def test_wrong_arity_predicate_is_named(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, "b0/1/1/1/2", Condition(predicate="is_empty", args=("wide_gripper", "gear1")))
    assert ("b0/1/1/1/2", "arity") in _rules(mutated, domain, scene)


def test_part_of_the_wrong_kind_is_named(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, INSERT0, Action(action="insert", args=("wide_gripper", "gear1", "compound_gear")))
    result = check_plan(mutated, domain, scene)
    d = next(d for d in result.diagnostics if d.rule == "object_kind")
    assert d.path == INSERT0 and "'compound_gear' is a part" in d.message and "shaft1" in d.message
    assert (INSERT0, "unit_target") in {(x.path, x.rule) for x in result.diagnostics}


def test_unknown_object_is_named(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, "b0/0", Condition(predicate="is_inserted_to", args=("gear1", "shaft9")))
    assert ("b0/0", "unknown_object") in _rules(mutated, domain, scene)


def test_action_outside_an_action_unit_is_named(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    wrapped = Sequence(children=(Action(action="retrieve_pose", args=("gear1",)), plan5.subtrees[0]))
    mutated = plan5.model_copy(update={"subtrees": (wrapped, *plan5.subtrees[1:])})
    rules = _rules(mutated, domain, scene)
    assert ("b0/0", "action_unit") in rules
    assert check_plan(plan5, domain, scene).ok  # the untouched plan stays clean


def test_unmet_precondition_at_start_and_tick_bound(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    bare = Sequence(children=(Action(action="pick_up", args=("panda", "wide_gripper", "gear1")),))
    result = check_lcr(bare, scene.initial_state, domain, scene, plan5.task.subtasks[0])
    rules = {(d.path, d.rule) for d in result.diagnostics}
    assert ("root/0", "precondition_unmet") in rules and ("root/0", "goal_not_reached") in rules
    assert "hold(panda, wide_gripper)" in result.diagnostics[0].message
    args = (plan5.subtrees[0], plan5.states[0], domain, scene, plan5.task.subtasks[0])
    assert check_lcr(*args, max_ticks=1).ok  # one step per action: the whole subtree runs in one tick
    slow = check_lcr(*args, max_ticks=5, ticks_per_action=3)
    assert [(d.path, d.rule) for d in slow.diagnostics] == [("root", "tick_bound")]
    assert check_lcr(*args, ticks_per_action=3).ok


def test_destroying_an_earlier_relation_is_caught(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    pull = ActionDef(
        name="pull_out",
        params=(Parameter(name="part", kinds=("part",)), Parameter(name="target", kinds=("fixed",))),
        delete=(Fact.parse("is_inserted_to(part, target)"),),
    )
    rough = domain.model_copy(update={"actions": (*domain.actions, pull)})
    tree = Sequence(children=(Action(action="pull_out", args=("gear1", "shaft1")), plan5.subtrees[1]))
    earlier = [Fact.parse("is_inserted_to(gear1, shaft1)")]
    result = check_lcr(tree, plan5.states[1], rough, scene, plan5.task.subtasks[1], earlier)
    assert [(d.path, d.rule) for d in result.diagnostics] == [("root/0", "relation_destroyed")]
    assert "is_inserted_to(gear1, shaft1)" in result.diagnostics[0].message
    missing = check_lcr(plan5.subtrees[1], scene.initial_state, domain, scene, plan5.task.subtasks[1], earlier)
    assert "relation_missing" in {d.rule for d in missing.diagnostics}


def test_schema_errors_become_diagnostics(domain: Domain, scene: Scene, plan5: BTPlan) -> None:
    bad = {
        "kind": "selector",
        "children": [{"kind": "condition", "predicate": "is_empty"}, {"kind": "sequence", "children": []}],
    }
    diags = check_svr(bad, domain, scene)
    assert [(d.path, d.rule) for d in diags] == [("root/1", "schema")]
    assert check_svr(json.dumps({"kind": "nope"}), domain, scene)[0].rule == "schema"
    data = plan5.model_dump(mode="json")
    data["subtrees"][0]["children"][0]["kind"] = "gadget"
    broken = check_plan(data, domain, scene)
    assert not broken.ok and broken.stages == () and broken.plan[0].rule == "schema"
    short = check_plan(plan5.model_copy(update={"subtrees": plan5.subtrees[:4]}), domain, scene)
    assert not short.ok and short.plan and short.plan[0].path == "plan"


def test_diagnostics_are_frozen_json_values(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    mutated = _mutate(plan5, "b0/1/1/1/2", None)
    result = check_plan(mutated, domain, scene)
    payload = json.loads(diagnostics_json(result.diagnostics))
    assert payload[0] == {"path": "b0/1/1/1/3", "rule": "missing_precondition", "message": payload[0]["message"]}
    assert Diagnostic.model_validate(payload[0]) == result.diagnostics[0]
    with pytest.raises(pydantic.ValidationError):
        result.diagnostics[0].path = "elsewhere"  # type: ignore[misc]
    summary = json.loads(result.model_dump_json())
    assert summary["svr_rate"] == pytest.approx(0.8) and summary["ok"] is False
    assert summary["stages"][0]["svr_ok"] is False


def test_recorded_states_must_match_the_virtual_tick(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    states = list(plan5.states)
    states[2] = states[2].apply(delete=[Fact.parse("pose_is_known(gear1)")])
    result = check_plan(plan5.model_copy(update={"states": tuple(states)}), domain, scene)
    assert [(d.path, d.rule) for d in result.diagnostics] == [("b1", "state_mismatch")]
    assert "pose_is_known(gear1)" in result.diagnostics[0].message
