"""Readable renderings of a tree or a plan: indented ascii and Graphviz dot."""

from __future__ import annotations

import re

from bt.btcpp import tree_id
from bt.model import label
from schemas import Action, BTNode, BTPlan, Condition, Sequence

_SEQ, _SEL = "[->]", "[?]"


def to_ascii(item: BTNode | BTPlan, width: int | None = None) -> str:
    """An indented outline: ``[->]`` sequence, ``[?]`` selector, ``(c)`` condition, ``<a>`` action.

    ``width``: wrap a node's text that would make its line longer (after a comma, a "(" or a space; a word
    longer than the room left is cut), continuing under the text with the tree's bars kept, so a narrow
    view (the review form cuts long lines off) shows all of it.
    """
    if isinstance(item, BTPlan):
        blocks = []
        for i, tree in enumerate(item.subtrees):
            subtask = item.task.subtasks[i] if i < len(item.task.subtasks) else None
            blocks.append(f"# {tree_id(i, subtask)}\n{to_ascii(tree, width)}")
        return "\n".join(blocks)
    lines: list[str] = []
    _ascii(item, "", True, True, lines, width)
    return "\n".join(lines) + "\n"


def _text(node: BTNode) -> str:
    if isinstance(node, Condition):
        return f"(c) {label(node.fact)}"
    if isinstance(node, Action):
        return f"<a> {label(node)}"
    mark = _SEQ if isinstance(node, Sequence) else _SEL
    return f"{mark} {node.name}".rstrip()


def _ascii(node: BTNode, prefix: str, last: bool, top: bool, lines: list[str], width: int | None) -> None:
    head = "" if top else f"{prefix}{'`-- ' if last else '|-- '}"
    inner = "" if top else prefix + ("    " if last else "|   ")
    kids = () if isinstance(node, Condition | Action) else node.children
    # continuation lines keep this node's bar to its children and start under the text after its mark
    more = inner + ("|   " if kids else "    ") + "    "
    text = _text(node)
    if width is None:
        lines.append(head + text)
    else:
        first, *rest = _wrap(text, width - len(head), width - len(more))
        lines += [head + first, *(more + r for r in rest)]
    for i, child in enumerate(kids):
        _ascii(child, inner, i == len(kids) - 1, False, lines, width)


def wrap_tokens(text: str) -> list[str]:
    """``text`` cut where a line may break: after ", ", after "(" and at spaces (spaces stay with the piece)."""
    return [t for t in re.split(r"(?<=\()|(?<=, )|(?<= )(?=\S)", text) if t]


def _wrap(text: str, first: int, rest: int) -> list[str]:
    """``text`` in pieces of at most ``first`` characters, then ``rest``; a word longer than that is cut
    (never below 8 characters a piece, for trees so deep that their bars fill the line)."""
    mark, _, body = text.partition(" ")  # the node's mark ("(c)", "<a>", "[->]") stays with its first word
    tokens = wrap_tokens(body) or [""]
    tokens[0] = f"{mark} {tokens[0]}".rstrip() + (" " if tokens[0].endswith(" ") else "")
    out: list[str] = []
    for token in tokens:
        if out and len((out[-1] + token).rstrip()) <= (first if len(out) == 1 else rest):
            out[-1] += token
            continue
        room = max(8, first if not out else rest)
        while len(token.rstrip()) > room:
            out.append(token[:room])
            token, room = token[room:], max(8, rest)
        out.append(token)
    return [piece.rstrip() for piece in out]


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
