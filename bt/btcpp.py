"""BehaviorTree.CPP v4 XML export and import (Groot2 opens the export).

Layout of an exported plan::

    <root BTCPP_format="4" main_tree_to_execute="main">
      <BehaviorTree ID="main">               <!-- Sequence of extended stages -->
        <Sequence name="plan">
          <ReactiveSequence name="stage_2">  <!-- Sequence(r_0, r_1, b_2) -->
            <is_inserted_to part="gear1" target="shaft1"/> … <SubTree ID="b2_engage_gear2_compound_gear"/>
      <BehaviorTree ID="b0_insert_gear1_shaft1" _description="insert gear1 shaft1"> …
      <TreeNodesModel> <Action ID="pick_up"><input_port name="robot" …/> … </TreeNodesModel>

Leaves use compact tags (``<pick_up robot="panda" …/>``: BT.CPP's ``ReactiveSequence`` rejects
explicit ``<Condition ID=…>`` children); port names are the domain's parameter names and every
domain action and predicate is declared in ``<TreeNodesModel>`` with its ports. Composites are
``ReactiveSequence`` / ``ReactiveFallback``. A single node exports as the main tree itself.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

from bt.errors import BTError
from bt.model import label
from bt.synthesize import goal_conditions
from schemas import Action, BTNode, BTPlan, Condition, Domain, Selector, Sequence, Subtask

MAIN = "main"
_COMPOSITES = {"ReactiveSequence": "sequence", "ReactiveFallback": "selector"}


@dataclass(frozen=True)
class Imported:
    """What :func:`from_btcpp_xml` read: the subtrees (in main-tree order), their ids and subtasks."""

    subtrees: tuple[BTNode, ...]
    ids: tuple[str, ...]
    subtasks: tuple[Subtask | None, ...]


def tree_id(i: int, subtask: Subtask | None) -> str:
    """The BehaviorTree ID of subtree b_i, e.g. ``b0_insert_gear1_shaft1``."""
    return f"b{i}" if subtask is None else f"b{i}_{subtask.skill}_{subtask.part}_{subtask.target}"


def to_btcpp_xml(item: BTPlan | BTNode, domain: Domain | None = None) -> str:
    """BT.CPP v4 XML of a plan (main tree + one BehaviorTree per subtree) or of one node.

    Without ``domain`` the ports are named ``arg0``, ``arg1`` … and only used nodes are declared.
    """
    ports = _ports(item, domain)
    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": MAIN})
    main = ET.SubElement(root, "BehaviorTree", {"ID": MAIN})
    if isinstance(item, BTPlan):
        plan = ET.SubElement(main, "Sequence", {"name": "plan"})
        subtasks = item.task.subtasks
        for i in range(len(item.subtrees)):
            subtask = subtasks[i] if i < len(subtasks) else None
            stage = ET.SubElement(plan, "ReactiveSequence", {"name": f"stage_{i}"})
            for guard in goal_conditions(item, i, domain):
                stage.append(_element(guard, ports))
            ET.SubElement(stage, "SubTree", {"ID": tree_id(i, subtask)})
        for i, tree in enumerate(item.subtrees):
            subtask = subtasks[i] if i < len(subtasks) else None
            attrs = {"ID": tree_id(i, subtask)}
            if subtask is not None:
                attrs["_description"] = str(subtask)
            ET.SubElement(root, "BehaviorTree", attrs).append(_element(tree, ports))
    else:
        main.append(_element(item, ports))
    model = ET.SubElement(root, "TreeNodesModel")
    for (kind, node_id), names in sorted(ports.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        entry = ET.SubElement(model, kind, {"ID": node_id})
        for name, doc in names:
            ET.SubElement(entry, "input_port", {"name": name, "type": "std::string"}).text = doc
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


Ports = dict[tuple[str, str], tuple[tuple[str, str], ...]]
"""(``Action``/``Condition``, ID) → ((port name, doc), …) in argument order."""


def _ports(item: BTPlan | BTNode, domain: Domain | None) -> Ports:
    if domain is not None:
        ports: Ports = {}
        for a in domain.actions:
            ports[("Action", a.name)] = tuple((p.name, "|".join(p.kinds)) for p in a.params)
        for p in domain.predicates:
            if ("Action", p.name) in ports:
                raise BTError(f"{p.name!r} is both an action and a predicate; BT.CPP needs one ID per node type")
            ports[("Condition", p.name)] = tuple((q.name, "|".join(q.kinds)) for q in p.params)
        return ports
    used: dict[tuple[str, str], int] = {}
    trees = item.subtrees if isinstance(item, BTPlan) else (item,)
    for tree in trees:
        for leaf in _leaves(tree):
            key = ("Action", leaf.action) if isinstance(leaf, Action) else ("Condition", leaf.predicate)
            if used.setdefault(key, len(leaf.args)) != len(leaf.args):
                raise BTError(f"{key[1]!r} is used with {used[key]} and {len(leaf.args)} arguments; pass the domain")
    names = {k[1] for k in used}
    clash = sorted(n for n in names if ("Action", n) in used and ("Condition", n) in used)
    if clash:
        raise BTError(f"{clash} used both as action and condition; BT.CPP needs one ID per node type")
    return {key: tuple((f"arg{i}", "") for i in range(n)) for key, n in used.items()}


def _leaves(node: BTNode) -> list[Condition | Action]:
    if isinstance(node, Condition | Action):
        return [node]
    return [leaf for child in node.children for leaf in _leaves(child)]


def _element(node: BTNode, ports: Ports) -> ET.Element:
    if isinstance(node, Sequence | Selector):
        tag = "ReactiveSequence" if isinstance(node, Sequence) else "ReactiveFallback"
        element = ET.Element(tag, {"name": node.name} if node.name else {})
        element.extend([_element(child, ports) for child in node.children])  # a generator hid a BTError as TypeError
        return element
    if isinstance(node, Action):
        key, text = ("Action", node.action), label(node)
    else:
        key, text = ("Condition", node.predicate), label(node.fact)
    names = ports.get(key)
    if names is None:
        valid = sorted(name for kind, name in ports if kind == key[0])
        raise BTError(f"{key[0].lower()} {key[1]!r} is not in the domain; cannot export {text}; valid: {valid}")
    if len(names) != len(node.args):
        raise BTError(f"{text}: {key[1]} takes {len(names)} arguments ({', '.join(n for n, _ in names)})")
    attrs = {"name": text} | {name: arg for (name, _), arg in zip(names, node.args, strict=True)}
    return ET.Element(key[1], attrs)


def from_btcpp_xml(text: str) -> Imported:
    """Read XML written by :func:`to_btcpp_xml` (or by hand in the same dialect) back into schema trees."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise BTError(f"not well-formed XML: {exc}") from None
    if root.tag != "root" or root.get("BTCPP_format") != "4":
        raise BTError(f'expected <root BTCPP_format="4">, got <{root.tag} {dict(root.attrib)}>')
    model: dict[str, tuple[str, tuple[str, ...]]] = {}
    for entry in root.iter("TreeNodesModel"):
        for node in entry:
            model[node.get("ID", "")] = (node.tag, tuple(p.get("name", "") for p in node if p.tag.endswith("_port")))
    trees = {t.get("ID", ""): t for t in root.findall("BehaviorTree")}
    main_id = root.get("main_tree_to_execute") or (next(iter(trees)) if len(trees) == 1 else "")
    if main_id not in trees:
        raise BTError(f"main tree {main_id!r} not found; trees: {sorted(trees)}")
    main = trees[main_id]
    refs = [s.get("ID", "") for s in main.iter("SubTree")]
    if not refs:
        return Imported(subtrees=(_node(_only_child(main), model),), ids=(main_id,), subtasks=(None,))
    missing = [r for r in refs if r not in trees]
    if missing:
        raise BTError(f"SubTree {missing} not defined; trees: {sorted(trees)}")
    subtrees = tuple(_node(_only_child(trees[r]), model) for r in refs)
    subtasks = tuple(_subtask(trees[r].get("_description", "")) for r in refs)
    return Imported(subtrees=subtrees, ids=tuple(refs), subtasks=subtasks)


def _only_child(tree: ET.Element) -> ET.Element:
    children = list(tree)
    if len(children) != 1:
        raise BTError(f"BehaviorTree {tree.get('ID')!r} must have exactly one root node, has {len(children)}")
    return children[0]


def _subtask(description: str) -> Subtask | None:
    words = description.split()
    return Subtask(skill=words[0], part=words[1], target=words[2]) if len(words) == 3 else None


def _node(element: ET.Element, model: dict[str, tuple[str, tuple[str, ...]]]) -> BTNode:
    tag = element.tag
    if tag in _COMPOSITES:
        children = tuple(_node(child, model) for child in element)
        if not children:
            raise BTError(f"<{tag} name={element.get('name', '')!r}> has no children")
        name = element.get("name", "")
        return (
            Sequence(name=name, children=children)
            if tag == "ReactiveSequence"
            else Selector(name=name, children=children)
        )
    if tag in ("Action", "Condition") and "ID" in element.attrib:
        tag = element.attrib["ID"]
    if tag not in model:
        valid = sorted({*_COMPOSITES, *model})
        raise BTError(f"unknown node <{tag}>; valid here: {valid} (only reactive composites are supported)")
    kind, ports = model[tag]
    missing = [p for p in ports if p not in element.attrib]
    if missing:
        raise BTError(f"<{tag}> lacks ports {missing}; it declares {list(ports)}")
    args = tuple(element.attrib[p] for p in ports)
    if kind == "Action":
        return Action(action=tag, args=args)
    return Condition(predicate=tag, args=args)
