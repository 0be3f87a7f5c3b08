"""ascii and Graphviz dot renderings."""

from __future__ import annotations

import re

from bt import to_ascii, to_dot
from schemas import BTNode, BTPlan, Condition, Sequence


def _count(node: BTNode) -> int:
    return 1 if isinstance(node, Condition) or node.kind == "action" else 1 + sum(_count(c) for c in node.children)  # type: ignore[union-attr]


def test_ascii_outlines_every_node(plan5: BTPlan) -> None:
    tree = plan5.subtrees[2]
    text = to_ascii(tree)
    lines = text.splitlines()
    assert len(lines) == _count(tree)
    assert lines[0] == "[?] engage_unit"
    assert lines[1] == "|-- (c) is_engaged_with(gear2, compound_gear)"
    assert lines[-1] == "    `-- <a> engage(parallel_gripper, gear2, compound_gear, shaft2)"
    whole = to_ascii(plan5)
    assert whole.count("# b") == 5 and "# b4_place_cover_plate_base_plate" in whole


def test_dot_has_one_node_per_tree_node_and_a_tree_of_edges(plan5: BTPlan) -> None:
    tree = plan5.subtrees[0]
    text = to_dot(tree)
    assert text.startswith("digraph bt {") and text.rstrip().endswith("}")
    nodes = re.findall(r"^\s*(n\d+) \[", text, flags=re.M)
    edges = re.findall(r"^\s*(n\d+) -> (n\d+);", text, flags=re.M)
    assert len(nodes) == _count(tree) == len(set(nodes))
    assert len(edges) == len(nodes) - 1 and {b for _, b in edges} == set(nodes) - {"n0"}
    assert 'label="insert(wide_gripper, gear1, shaft1)"' in text
    whole = to_dot(plan5)
    assert whole.count("subgraph cluster_") == 5
    assert to_dot(Sequence(name='say "hi"', children=(Condition(predicate="p"),))).count('\\"hi\\"') == 1
