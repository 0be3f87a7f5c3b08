"""Readable renderings of a tree or a plan: indented ascii and Graphviz dot."""

from __future__ import annotations

from bt.btcpp import tree_id
from bt.model import label
from schemas import Action, BTNode, BTPlan, Condition, Sequence

_SEQ, _SEL = "[->]", "[?]"


def to_ascii(item: BTNode | BTPlan) -> str:
    """An indented outline: ``[->]`` sequence, ``[?]`` selector, ``(c)`` condition, ``<a>`` action."""
    if isinstance(item, BTPlan):
        blocks = []
        for i, tree in enumerate(item.subtrees):
            subtask = item.task.subtasks[i] if i < len(item.task.subtasks) else None
            blocks.append(f"# {tree_id(i, subtask)}\n{to_ascii(tree)}")
        return "\n".join(blocks)
    lines: list[str] = []
    _ascii(item, "", True, True, lines)
    return "\n".join(lines) + "\n"


def _text(node: BTNode) -> str:
    if isinstance(node, Condition):
        return f"(c) {label(node.fact)}"
    if isinstance(node, Action):
        return f"<a> {label(node)}"
    mark = _SEQ if isinstance(node, Sequence) else _SEL
    return f"{mark} {node.name}".rstrip()


def _ascii(node: BTNode, prefix: str, last: bool, top: bool, lines: list[str]) -> None:
    lines.append(_text(node) if top else f"{prefix}{'`-- ' if last else '|-- '}{_text(node)}")
    if isinstance(node, Condition | Action):
        return
    inner = "" if top else prefix + ("    " if last else "|   ")
    for i, child in enumerate(node.children):
        _ascii(child, inner, i == len(node.children) - 1, False, lines)


def to_dot(item: BTNode | BTPlan) -> str:
    """A Graphviz digraph (one cluster per subtree for a plan); node ids are stable (n0, n1 …)."""
    lines = ["digraph bt {", "  rankdir=TB;", '  node [fontname="Helvetica", fontsize=10];']
    counter = [0]
    if isinstance(item, BTPlan):
        for i, tree in enumerate(item.subtrees):
            subtask = item.task.subtasks[i] if i < len(item.task.subtasks) else None
            lines.append(f"  subgraph cluster_{i} {{")
            lines.append(f'    label="{_escape(tree_id(i, subtask))}";')
            _dot(tree, counter, lines, "    ")
            lines.append("  }")
    else:
        _dot(item, counter, lines, "  ")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _dot(node: BTNode, counter: list[int], lines: list[str], indent: str) -> str:
    name = f"n{counter[0]}"
    counter[0] += 1
    if isinstance(node, Condition):
        lines.append(f'{indent}{name} [shape=ellipse, label="{_escape(label(node.fact))}"];')
        return name
    if isinstance(node, Action):
        lines.append(
            f'{indent}{name} [shape=box, style="rounded,filled", fillcolor="#dde8f5", label="{_escape(label(node))}"];'
        )
        return name
    mark = "→" if isinstance(node, Sequence) else "?"
    text = f"{mark}\\n{_escape(node.name)}" if node.name else mark
    lines.append(f'{indent}{name} [shape=box, label="{text}"];')
    for child in node.children:
        lines.append(f"{indent}{name} -> {_dot(child, counter, lines, indent)};")
    return name


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')
