"""What bt says and how it stops, checked exactly: schema diagnostics located by child index and field, arity
messages naming the parameters, diagnostics JSON kept in the narration's script, trace lines, and halting."""

from __future__ import annotations

import json

import pytest
from py_trees.common import Status

from bt import SymbolicWorld, build, extend, halt_tree
from bt.diagnostics import Diagnostic, diagnostics_json
from bt.errors import BTError
from bt.svr import check_svr, parse_tree
from bt.virtual_tick import TraceEvent
from schemas import Action, BTPlan, Condition, Domain, Scene, Selector, Sequence

PICK = Action(action="pick_up", args=("panda", "parallel_gripper", "gear2"))
POSE = Action(action="retrieve_pose", args=("gear2",))


def test_schema_diagnostics_name_the_child_path_and_the_field() -> None:
    tree = {
        "kind": "sequence",
        "children": [
            {"kind": "condition", "predicate": "hold", "args": [5]},
            {"kind": "selector", "children": [{"kind": "action", "action": 5, "args": []}]},
        ],
    }
    found = parse_tree(tree, root="b_2")
    assert isinstance(found, tuple)
    assert {d.rule for d in found} == {"schema"}
    assert [(d.path, d.message) for d in found][:2] == [
        ("b_2/0", "args.0: Input should be a valid string"),  # an index in args is no child
        ("b_2/1/0", "action.action: Input should be a valid string"),
    ]
    assert [d.path for d in found][2:] == ["b_2/1", "b_2"]  # the composites left without a valid child


def test_a_schema_error_with_no_location_is_the_bare_message() -> None:
    found = parse_tree("[1")
    assert isinstance(found, tuple) and len(found) == 1
    assert found[0].path == "root" and found[0].message == "Invalid JSON: EOF while parsing a list at line 1 column 2"


def test_an_arity_diagnostic_names_the_parameters(domain: Domain, scene: Scene) -> None:
    params = next(a for a in domain.actions if a.name == "pick_up").params
    short = Action(action="pick_up", args=("panda", "parallel_gripper"))
    found = [d for d in check_svr(Sequence(children=(short,)), domain, scene) if d.rule == "arity"]
    names = ", ".join(p.name for p in params)
    assert [d.message for d in found] == [
        f"pick_up(panda, parallel_gripper): pick_up takes {len(params)} arguments ({names})"
    ]


def test_diagnostics_json_keeps_the_narrations_script() -> None:
    text = diagnostics_json([Diagnostic(path="root/0", rule="schema", message="把齿轮放上去")])
    assert "把齿轮放上去" in text
    assert json.loads(text) == [{"path": "root/0", "rule": "schema", "message": "把齿轮放上去"}]


def test_a_trace_line_names_tick_event_action_path_and_reason() -> None:
    failed = TraceEvent(tick=3, event="failure", path="root/1", action=PICK, reason="slipped")
    assert str(failed) == "[3] failure pick_up(panda, parallel_gripper, gear2) @ root/1 (slipped)"
    started = TraceEvent(tick=0, event="start", path="root/1", action=PICK)
    assert str(started) == "[0] start pick_up(panda, parallel_gripper, gear2) @ root/1"


def test_halting_a_tree_resets_every_node_and_halts_its_running_action(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene, ticks_per_action=5)
    target = Condition(predicate="pose_is_known", args=("gear2",))
    tree = build(Selector(children=(target, Sequence(children=(POSE,)))), world)
    tree.tick_once()
    assert tree.status == Status.RUNNING and world.running == (POSE,)
    halt_tree(tree)
    assert all(node.status == Status.INVALID for node in tree.iterate())
    assert world.running == ()


def test_halting_an_action_that_never_started_is_harmless(domain: Domain, scene: Scene) -> None:
    world = SymbolicWorld(domain, scene)
    world.halt(POSE)
    assert world.running == ()


def test_a_stage_out_of_range_names_the_stages_there_are(plan5: BTPlan, domain: Domain) -> None:
    last = len(plan5.subtrees) - 1
    with pytest.raises(BTError, match=rf"^stage {last + 1} out of range; the plan has stages 0\.\.{last}$"):
        extend(plan5, last + 1, domain)
