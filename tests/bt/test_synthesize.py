"""Backchaining synthesis: 1/3/5-step plans, parameter binding, determinism, extend, errors."""

from __future__ import annotations

import pytest

from bt import BTError, check_plan, extend, goal_of, synthesize_plan, synthesize_subtree, to_ascii
from schemas import Action, BTNode, BTPlan, Condition, Domain, Fact, Scene, Selector, Sequence, Subtask, WorldState


def _actions(node: BTNode) -> list[str]:
    if isinstance(node, Action):
        return [f"{node.action}({', '.join(node.args)})"]
    if isinstance(node, Condition):
        return []
    return [a for child in node.children for a in _actions(child)]


@pytest.mark.parametrize(("name", "steps"), [("gearset_1", 1), ("gearset_3", 3), ("gearset_5", 5)])
def test_assemblies_synthesize_and_check_clean(
    plans: dict[str, BTPlan], domain: Domain, scene: Scene, name: str, steps: int
) -> None:
    plan = plans[name]
    assert len(plan.subtrees) == steps and len(plan.states) == steps + 1
    result = check_plan(plan, domain, scene)
    assert result.svr_rate == 1.0 and result.lcr_rate == 1.0 and result.ok, result.diagnostics
    final = plan.states[-1]
    assert all(final.holds(goal_of(t, domain)) for t in plan.task.subtasks)


def test_five_step_actions_bind_tools_from_state_and_constraints(plan5: BTPlan) -> None:
    assert [_actions(b) for b in plan5.subtrees] == [
        ["change_tool(panda, parallel_gripper, wide_gripper)", "retrieve_pose(gear1)",
         "pick_up(panda, wide_gripper, gear1)", "insert(wide_gripper, gear1, shaft1)"],
        ["change_tool(panda, wide_gripper, parallel_gripper)", "retrieve_pose(compound_gear)",
         "pick_up(panda, parallel_gripper, compound_gear)", "insert(parallel_gripper, compound_gear, shaft2)"],
        ["retrieve_pose(gear2)", "pick_up(panda, parallel_gripper, gear2)",
         "engage(parallel_gripper, gear2, compound_gear, shaft2)"],
        ["retrieve_pose(gear3)", "pick_up(panda, parallel_gripper, gear3)", "insert(parallel_gripper, gear3, shaft3)"],
        ["change_tool(panda, parallel_gripper, wide_gripper)", "retrieve_pose(cover_plate)",
         "pick_up(panda, wide_gripper, cover_plate)", "place(wide_gripper, cover_plate, base_plate)"],
    ]  # fmt: skip


def test_root_is_the_action_unit_of_the_skill_relation(plan5: BTPlan, domain: Domain) -> None:
    for subtask, tree in zip(plan5.task.subtasks, plan5.subtrees, strict=True):
        assert isinstance(tree, Selector) and len(tree.children) == 2
        assert tree.children[0] == Condition(
            predicate=goal_of(subtask, domain).predicate, args=(subtask.part, subtask.target)
        )
        body = tree.children[1]
        assert isinstance(body, Sequence) and isinstance(body.children[-1], Action)
        assert body.children[-1].action == domain.skill(subtask.skill).action
    # met and static preconditions stay plain conditions: engage's shaft relation holds in ω_2
    engage_body = plan5.subtrees[2].children[1]
    assert isinstance(engage_body, Sequence)
    assert Condition(predicate="is_inserted_to", args=("compound_gear", "shaft2")) in engage_body.children
    assert Condition(predicate="can_engage_with", args=("gear2", "compound_gear")) in engage_body.children


def test_synthesis_is_deterministic(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    again = synthesize_plan(plan5.task, domain, scene)
    assert again.model_dump_json() == plan5.model_dump_json()


def test_full_gripper_is_emptied_by_put_down_before_a_tool_change(domain: Domain, scene: Scene) -> None:
    facts = [f for f in scene.initial_state.facts if f != Fact.parse("is_empty(parallel_gripper)")]
    state = WorldState(facts=(*facts, Fact.parse("hold(parallel_gripper, gear3)"), Fact.parse("pose_is_known(gear3)")))
    tree = synthesize_subtree(Subtask(skill="insert", part="gear1", target="shaft1"), state, domain, scene)
    assert _actions(tree)[:2] == [
        "put_down(parallel_gripper, gear3)",
        "change_tool(panda, parallel_gripper, wide_gripper)",
    ]
    assert "put_down_unit" in to_ascii(tree)
    plan = synthesize_plan([Subtask(skill="insert", part="gear1", target="shaft1")], domain, scene, initial_state=state)
    assert plan.states[-1].holds(Fact.parse("is_empty(parallel_gripper)"))


def test_engage_backchains_into_inserting_its_target_when_needed(domain: Domain, scene: Scene) -> None:
    tree = synthesize_subtree(
        Subtask(skill="engage", part="gear2", target="compound_gear"), scene.initial_state, domain, scene
    )
    acts = _actions(tree)
    assert "insert(parallel_gripper, compound_gear, shaft2)" in acts
    assert acts[-1] == "engage(parallel_gripper, gear2, compound_gear, shaft2)"


def test_extend_guards_stage_i_with_earlier_goals(plan5: BTPlan, domain: Domain) -> None:
    tree = extend(plan5, 2, domain)
    assert isinstance(tree, Sequence)
    assert tree.children[:2] == (
        Condition(predicate="is_inserted_to", args=("gear1", "shaft1")),
        Condition(predicate="is_inserted_to", args=("compound_gear", "shaft2")),
    )
    assert tree.children[2] == plan5.subtrees[2]
    assert extend(plan5, 2) == tree  # without the domain r_j come from the roots' targets
    assert extend(plan5, 0, domain).children == (plan5.subtrees[0],)
    with pytest.raises(BTError, match="out of range"):
        extend(plan5, 5)


def test_impossible_subtasks_raise_readable_errors(domain: Domain, scene: Scene) -> None:
    with pytest.raises(BTError, match="unknown skill 'weld'"):
        synthesize_subtree(Subtask(skill="weld", part="gear1", target="shaft1"), scene.initial_state, domain, scene)
    with pytest.raises(BTError, match="can_insert_to"):
        synthesize_subtree(Subtask(skill="insert", part="gear1", target="shaft3"), scene.initial_state, domain, scene)
    with pytest.raises(BTError, match="unknown object 'gear9'"):
        synthesize_subtree(Subtask(skill="insert", part="gear9", target="shaft1"), scene.initial_state, domain, scene)
