"""The behaviour tree as a picture (PNG) for reviewers and reports: boxes per node, top-down layout."""

from __future__ import annotations

import io

from schemas import Action, BTNode, Condition

_STYLE = {  # kind: (label prefix, face colour)
    "sequence": ("→", "#dbe7fb"),
    "selector": ("?", "#fbe8d0"),
    "condition": ("", "#dcf1dc"),
    "action": ("", "#f1dcf1"),
}


def _label(node: BTNode) -> str:
    if node.kind == "condition":
        return f"{node.predicate}({', '.join(node.args)})?"
    if node.kind == "action":
        return f"{node.action}({', '.join(node.args)})!"
    return _STYLE[node.kind][0] + (f" {node.name}" if node.name else "")


def _layout(node: BTNode, depth: int, left: float, out: list[tuple[BTNode, float, int, float | None, int]]) -> float:
    """Place ``node`` and its subtree; returns the width used, in leaves.

    Entries of ``out``: (node, x, depth, parent x, parent depth).
    """
    if isinstance(node, Condition | Action):
        out.append((node, left + 0.5, depth, None, depth - 1))
        return 1.0
    start, width, kids = len(out), 0.0, []
    out.append((node, 0.0, depth, None, depth - 1))
    for child in node.children:
        kids.append(len(out))
        width += _layout(child, depth + 1, left + width, out)
    x = left + width / 2
    out[start] = (node, x, depth, None, depth - 1)
    for k in kids:
        child, cx, cd, _px, _pd = out[k]
        out[k] = (child, cx, cd, x, depth)
    return width


def bt_png(tree: BTNode, title: str = "") -> bytes:
    """A PNG drawing of ``tree``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    placed: list[tuple[BTNode, float, int, float | None, int]] = []
    width = _layout(tree, 0, 0.0, placed)
    depth = max(d for _n, _x, d, _p, _pd in placed) + 1
    fig, ax = plt.subplots(figsize=(max(6.0, 2.6 * width), 0.9 * depth + 0.6))
    for _node, x, d, px, pd in placed:
        if px is not None:
            ax.plot([px, x], [-pd, -d], color="#888", lw=0.8, zorder=1)
    for node, x, d, _px, _pd in placed:
        ax.text(x, -d, _label(node), ha="center", va="center", fontsize=7, zorder=2,
                bbox={"boxstyle": "round,pad=0.3", "fc": _STYLE[node.kind][1], "ec": "#555", "lw": 0.6})  # fmt: skip
    ax.set_xlim(-0.2, width + 0.2)
    ax.set_ylim(-depth + 0.4, 0.6)
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    return buf.getvalue()
