"""The tree Groot2 sees: our BT.CPP export of the ticking py_trees tree, with ``_uid`` and ``_fullpath``.

UIDs are assigned as BT.CPP assigns them when it builds a tree: u16 from 1 in pre-order, a ``SubTree`` node
first and the nodes of its subtree right after it. The executor ticks ``extend(Π, i)`` =
``Sequence(r_0 … r_{i-1}, b_i)``; it is exported the way :func:`bt.btcpp.to_btcpp_xml` exports stage i of a
plan: the main tree holds ``<ReactiveSequence name="stage_i">`` with the goal conditions and a
``<SubTree ID="b{i}_…">``; b_i is its own ``<BehaviorTree>``. py_trees has no SubTree node, so the SubTree's
uid reports the status of b_i's root.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import py_trees

from bt.btcpp import MAIN, to_btcpp_xml
from bt.groot2.protocol import Groot2Error
from schemas import Domain

BUILTINS = ("ReactiveFallback", "ReactiveSequence")
"""Controls our export uses; BT.CPP lists its built-ins in ``<TreeNodesModel>`` too."""


@dataclass(frozen=True, slots=True)
class Node:
    """One uid of the published tree: the behaviour whose status it reports, and where it sits."""

    uid: int
    behaviour: py_trees.behaviour.Behaviour
    subtree: str
    """the blackboard / ``_fullpath`` name of the subtree instance it belongs to (``main`` for the main tree)"""
    subtree_ref: bool = False
    """True for a ``<SubTree>`` node (it mirrors its subtree's root)"""

    @property
    def key(self) -> tuple[str, str, bool]:
        """What identifies the node across rebuilt trees (a hook follows its node to the next tree)."""
        return (getattr(self.behaviour, "path", ""), self.behaviour.name, self.subtree_ref)


@dataclass(frozen=True, slots=True)
class Published:
    """A tree as Groot2 sees it: the ``T`` XML and its nodes in status-buffer order."""

    xml: str
    nodes: tuple[Node, ...]
    subtrees: tuple[str, ...]
    """blackboard names: ``main`` then ``ID::uid`` per SubTree instance"""


@dataclass(frozen=True, slots=True)
class Numbered:
    """The uids of a tree without its XML (cheap: what the executor's thread needs at every new tree)."""

    nodes: tuple[Node, ...]
    subtrees: tuple[str, ...]


def number(tree: py_trees.behaviour.Behaviour, subtree_id: str | None = None) -> Numbered:
    """The uids :func:`publish` gives ``tree``'s nodes, in status-buffer order, from the tree alone."""
    nodes: list[Node] = []
    names = [MAIN]
    counter = [0]

    def walk(behaviour: py_trees.behaviour.Behaviour, subtree: str, root: bool) -> None:
        counter[0] += 1
        nodes.append(Node(counter[0], behaviour, subtree))
        children = list(behaviour.children)
        for k, child in enumerate(children):
            if root and subtree_id is not None and k == len(children) - 1:
                counter[0] += 1
                fullpath = f"{subtree_id}::{counter[0]}"
                nodes.append(Node(counter[0], child, subtree, subtree_ref=True))
                names.append(fullpath)
                walk(child, fullpath, False)
            else:
                walk(child, subtree, False)

    walk(tree, MAIN, True)
    order = {name: k for k, name in enumerate(names)}
    ordered = sorted(nodes, key=lambda n: (order[n.subtree], n.uid))  # BT.CPP: subtree by subtree
    return Numbered(nodes=tuple(ordered), subtrees=tuple(names))


def publish(tree: py_trees.behaviour.Behaviour, domain: Domain | None, subtree_id: str | None = None) -> Published:
    """The Groot2 view of ``tree`` (built by :func:`bt.build.build`, so every behaviour carries ``.node``).

    ``subtree_id``: the BehaviorTree ID of the last child of the root (b_i of an extended stage tree), which
    then becomes a ``<SubTree>``; None exports the tree as one BehaviorTree.
    """
    node = getattr(tree, "node", None)
    if node is None:
        raise Groot2Error(f"tree {tree.name!r} was not built by bt.build.build (its behaviours need .node)")
    root = ET.fromstring(to_btcpp_xml(node, domain))
    main = root.find(f"BehaviorTree[@ID='{MAIN}']")
    assert main is not None and len(main) == 1
    top = main[0]
    sub_tree: ET.Element | None = None
    if subtree_id is not None:
        if not len(top) or not tree.children:
            raise Groot2Error(f"subtree {subtree_id!r} given, but the root {tree.name!r} has no children")
        body = top[-1]
        top.remove(body)
        ET.SubElement(top, "SubTree", {"ID": subtree_id})
        sub_tree = ET.Element("BehaviorTree", {"ID": subtree_id})
        sub_tree.append(body)
        model = root.find("TreeNodesModel")
        root.insert(list(root).index(model) if model is not None else len(root), sub_tree)
    main.set("_fullpath", "")
    nodes: list[Node] = []
    names = [MAIN]
    counter = [0]

    def walk(behaviour: py_trees.behaviour.Behaviour, element: ET.Element, subtree: str) -> None:
        counter[0] += 1
        uid = counter[0]
        _check(behaviour, element)
        element.set("_uid", str(uid))
        nodes.append(Node(uid, behaviour, subtree))
        children = list(behaviour.children)
        for k, child in enumerate(element):
            if child.tag == "SubTree":
                counter[0] += 1
                ref_uid = counter[0]
                fullpath = f"{child.get('ID')}::{ref_uid}"
                child.set("_fullpath", fullpath)
                child.set("_uid", str(ref_uid))
                nodes.append(Node(ref_uid, children[k], subtree, subtree_ref=True))
                assert sub_tree is not None
                sub_tree.set("_fullpath", fullpath)
                names.append(fullpath)
                walk(children[k], sub_tree[0], fullpath)
            else:
                walk(children[k], child, subtree)

    if len(list(top)) != len(tree.children) and tree.children:
        raise Groot2Error(f"the export of {tree.name!r} has {len(top)} children, the tree {len(tree.children)}")
    walk(tree, top, MAIN)
    model = root.find("TreeNodesModel")
    if model is not None:
        declared = {e.get("ID") for e in model}
        for builtin in BUILTINS:
            if builtin not in declared:
                ET.SubElement(model, "Control", {"ID": builtin})
    ET.indent(root, space="  ")
    order = {name: k for k, name in enumerate(names)}
    ordered = sorted(nodes, key=lambda n: (order[n.subtree], n.uid))  # BT.CPP: subtree by subtree
    return Published(xml=ET.tostring(root, encoding="unicode") + "\n", nodes=tuple(ordered), subtrees=tuple(names))


def _check(behaviour: py_trees.behaviour.Behaviour, element: ET.Element) -> None:
    """The export and the tree must describe the same node, or the uids would lie."""
    composite = isinstance(behaviour, py_trees.composites.Composite)
    if composite != element.tag.startswith("Reactive") or (not composite and element.get("name") != behaviour.name):
        raise Groot2Error(f"the export <{element.tag} name={element.get('name')!r}> is not the node {behaviour.name!r}")
    if composite and len(element) != len(behaviour.children):
        raise Groot2Error(
            f"<{element.tag} name={element.get('name')!r}> has {len(element)} children, "
            f"the tree's {behaviour.name!r} {len(behaviour.children)}"
        )
