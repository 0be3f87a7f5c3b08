"""BT.CPP v4 XML: round trip, the real BT.CPP parser (behaviortreepy) loads and ticks the export."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import behaviortreepy as btcpp
import pytest

from bt import BTError, SymbolicWorld, from_btcpp_xml, goal_of, to_btcpp_xml
from bt.world import Outcome
from schemas import Action, BTPlan, Condition, Domain, Fact, Scene

_STATUS = {
    Outcome.RUNNING: btcpp.NodeStatus.RUNNING,
    Outcome.SUCCESS: btcpp.NodeStatus.SUCCESS,
    Outcome.FAILURE: btcpp.NodeStatus.FAILURE,
}


@pytest.mark.parametrize("name", ["gearset_1", "gearset_3", "gearset_5"])
def test_plans_round_trip(plans: dict[str, BTPlan], domain: Domain, name: str) -> None:
    plan = plans[name]
    back = from_btcpp_xml(to_btcpp_xml(plan, domain))
    assert back.subtrees == plan.subtrees
    assert back.subtasks == plan.task.subtasks
    assert from_btcpp_xml(to_btcpp_xml(plan)).subtrees == plan.subtrees  # generic ports without a domain
    node = plan.subtrees[-1]
    assert from_btcpp_xml(to_btcpp_xml(node, domain)).subtrees == (node,)


def test_document_layout_for_groot(plan5: BTPlan, domain: Domain) -> None:
    root = ET.fromstring(to_btcpp_xml(plan5, domain))
    assert root.attrib == {"BTCPP_format": "4", "main_tree_to_execute": "main"}
    ids = [t.get("ID") for t in root.findall("BehaviorTree")]
    assert ids == [
        "main", "b0_insert_gear1_shaft1", "b1_insert_compound_gear_shaft2", "b2_engage_gear2_compound_gear",
        "b3_insert_gear3_shaft3", "b4_place_cover_plate_base_plate",
    ]  # fmt: skip
    stage4 = root.find("BehaviorTree[@ID='main']/Sequence/ReactiveSequence[@name='stage_4']")
    assert stage4 is not None and [c.tag for c in stage4] == ["is_inserted_to"] * 2 + [
        "is_engaged_with",
        "is_inserted_to",
        "SubTree",
    ]
    model = root.find("TreeNodesModel")
    assert model is not None
    declared = {(e.tag, e.get("ID")) for e in model}
    assert {("Action", a.name) for a in domain.actions} | {("Condition", p.name) for p in domain.predicates} == declared
    tags = {e.tag for tree in root.findall("BehaviorTree") for e in tree.iter()}
    assert not {"Action", "Condition", "Fallback"} & tags  # compact leaf tags, reactive composites only


def _ports(model: ET.Element) -> dict[str, list[str]]:
    return {e.get("ID", ""): [p.get("name", "") for p in e] for e in model}


def test_every_port_matches_the_tree_nodes_model(plan5: BTPlan, domain: Domain) -> None:
    root = ET.fromstring(to_btcpp_xml(plan5, domain))
    model = root.find("TreeNodesModel")
    assert model is not None
    ports = _ports(model)
    leaves = [e for tree in root.findall("BehaviorTree") for e in tree.iter() if e.tag in ports]
    assert len(leaves) > 60
    for leaf in leaves:
        assert sorted(set(leaf.attrib) - {"name"}) == sorted(ports[leaf.tag]), leaf.tag
    assert ports["engage"] == ["tool", "part", "target", "shaft"]


@pytest.mark.parametrize(("name", "actions"), [("gearset_1", 4), ("gearset_3", 11), ("gearset_5", 18)])
def test_real_btcpp_parser_loads_and_ticks_the_export(
    plans: dict[str, BTPlan], domain: Domain, scene: Scene, name: str, actions: int
) -> None:
    """The export runs in BehaviorTree.CPP on the symbolic world and assembles the gearset.

    behaviortreepy's Python nodes cannot declare ports, so port attributes are set aside (they
    are checked against <TreeNodesModel> above); each leaf keeps its ground ``name``.
    """
    plan = plans[name]
    root = ET.fromstring(to_btcpp_xml(plan, domain))
    model = root.find("TreeNodesModel")
    assert model is not None
    kinds = {e.get("ID", ""): e.tag for e in model}
    for element in root.iter():
        if element.tag in kinds:
            for key in [k for k in element.attrib if k != "name"]:
                del element.attrib[key]
    world = SymbolicWorld(domain, scene, plan.states[0], ticks_per_action=2)
    calls: list[str] = []

    def condition(node: btcpp.TreeNode) -> btcpp.NodeStatus:
        return btcpp.NodeStatus.SUCCESS if world.evaluate(Fact.parse(node.name())) else btcpp.NodeStatus.FAILURE

    def action_of(node: btcpp.TreeNode) -> Action:
        fact = Fact.parse(node.name())
        return Action(action=fact.predicate, args=fact.args)

    def on_start(node: btcpp.TreeNode) -> btcpp.NodeStatus:
        calls.append(node.name())
        world.start(action_of(node))
        return _STATUS[world.step(action_of(node)).outcome]

    def on_running(node: btcpp.TreeNode) -> btcpp.NodeStatus:
        return _STATUS[world.step(action_of(node)).outcome]

    def on_halted(node: btcpp.TreeNode) -> None:
        world.halt(action_of(node))

    factory = btcpp.BehaviorTreeFactory()
    for node_id, kind in kinds.items():
        if kind == "Condition":
            factory.register_simple_condition(node_id, condition)
        else:
            factory.register_simple_stateful_action(node_id, on_start, on_running, on_halted)
    tree = factory.create_tree_from_text(ET.tostring(root, encoding="unicode"))
    status = tree.tick_once()
    ticks = 1
    while status == btcpp.NodeStatus.RUNNING and ticks < 200:
        status = tree.tick_once()
        ticks += 1
    assert status == btcpp.NodeStatus.SUCCESS
    assert all(world.state.holds(goal_of(t, domain)) for t in plan.task.subtasks)
    assert calls[:4] == [
        "change_tool(panda, parallel_gripper, wide_gripper)",
        "retrieve_pose(gear1)",
        "pick_up(panda, wide_gripper, gear1)",
        "insert(wide_gripper, gear1, shaft1)",
    ]
    assert len(calls) == actions  # every action of the plan started exactly once (5 steps: 4 + 4 + 3 + 3 + 4)


def test_bad_documents_raise_readable_errors(plan5: BTPlan, domain: Domain) -> None:
    with pytest.raises(BTError, match="not well-formed"):
        from_btcpp_xml("<root")
    with pytest.raises(BTError, match='BTCPP_format="4"'):
        from_btcpp_xml('<root BTCPP_format="3"/>')
    text = to_btcpp_xml(plan5.subtrees[0], domain)
    with pytest.raises(BTError, match="unknown node <Fallback>"):
        from_btcpp_xml(text.replace("ReactiveFallback", "Fallback"))
    with pytest.raises(BTError, match="lacks ports"):
        from_btcpp_xml(text.replace(' target="shaft1"', "", 1))
    with pytest.raises(BTError, match="not in the domain"):
        to_btcpp_xml(Condition(predicate="glows", args=("gear1",)), domain)
    with pytest.raises(BTError, match="takes 3 arguments"):
        to_btcpp_xml(Action(action="insert", args=("gear1",)), domain)
