"""The behaviour tree as a picture (PNG) for reviewers and reports: one row per node, children indented.

The picture is made for the Prefect UI's review form, which shows a review's markdown in a ~460 px modal:
a top-down layout of a 20-node subtree is ~2,700 px wide and its labels shrink to ~1 px there. An outline
(like a file tree, boxes coloured by kind) is at most :data:`MAX_WIDTH` px wide, so it is shown unscaled
and its labels keep their :data:`LABEL_PX` px; a label too long for its row wraps after a comma.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

from schemas import Action, BTNode, Condition

if TYPE_CHECKING:
    from PIL.ImageFont import FreeTypeFont

MAX_WIDTH = 440
"""Widest picture: the review form shows pictures at most this wide (its modal is ~460 px)."""
LABEL_PX = 12
"""Label font size in pixels (the picture is not scaled down in the form, so this is what a reviewer sees)."""

_STYLE = {  # kind: (label prefix, face colour)
    "sequence": ("→", "#dbe7fb"),
    "selector": ("?", "#fbe8d0"),
    "condition": ("", "#dcf1dc"),
    "action": ("", "#f1dcf1"),
}
_INDENT, _PAD, _BOX_PAD, _GAP = 14, 6, 4, 4  # px: per depth, picture margin, inside a box, between rows


@cache
def font(px: int, bold: bool = False) -> FreeTypeFont:
    """DejaVu Sans at ``px`` pixels (the copy matplotlib ships, so no system font is needed)."""
    from pathlib import Path

    import matplotlib
    from PIL import ImageFont

    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    return ImageFont.truetype(str(Path(matplotlib.get_data_path()) / "fonts" / "ttf" / name), px)


def wrap(text: str, fnt: FreeTypeFont, width: float) -> list[str]:
    """``text`` in lines no wider than ``width`` px, broken after ", " or "(" or at spaces, else inside a word."""
    from bt.render import wrap_tokens

    lines: list[str] = []
    for token in wrap_tokens(text):
        if lines and fnt.getlength((lines[-1] + token).rstrip()) <= width:
            lines[-1] += token
            continue
        while fnt.getlength(token.rstrip()) > width and len(token) > 1:  # a word wider than the room: cut it
            cut = max((n for n in range(1, len(token)) if fnt.getlength(token[:n]) <= width), default=1)
            lines.append(token[:cut])
            token = token[cut:]
        lines.append(token)
    return [line.rstrip() for line in lines] or [""]


def _label(node: BTNode) -> str:
    if node.kind == "condition":
        return f"{node.predicate}({', '.join(node.args)})?"
    if node.kind == "action":
        return f"{node.action}({', '.join(node.args)})!"
    return _STYLE[node.kind][0] + (f" {node.name}" if node.name else "")


@dataclass(frozen=True)
class _Row:
    node: BTNode
    depth: int
    parent: int | None  # index of the parent's row
    lines: tuple[str, ...]


def _rows(tree: BTNode, width: int, fnt: FreeTypeFont) -> list[_Row]:
    rows: list[_Row] = []

    def visit(node: BTNode, depth: int, parent: int | None) -> None:
        room = width - 2 * _PAD - depth * _INDENT - 2 * _BOX_PAD
        rows.append(_Row(node, depth, parent, tuple(wrap(_label(node), fnt, room))))
        me = len(rows) - 1
        if not isinstance(node, Condition | Action):
            for child in node.children:
                visit(child, depth + 1, me)

    visit(tree, 0, None)
    return rows


def bt_png(tree: BTNode, title: str = "", *, max_width: int = MAX_WIDTH) -> bytes:
    """A PNG drawing of ``tree`` at most ``max_width`` px wide, labels :data:`LABEL_PX` px high."""
    from PIL import Image, ImageDraw

    fnt, bold = font(LABEL_PX), font(LABEL_PX, bold=True)
    line_h = LABEL_PX + 3
    rows = _rows(tree, max_width, fnt)
    heads = wrap(title, bold, max_width - 2 * _PAD) if title else []
    top = _PAD + len(heads) * (line_h + 1) + (_GAP if heads else 0)
    tops: list[int] = []
    y = top
    for row in rows:
        tops.append(y)
        y += len(row.lines) * line_h + 2 * _BOX_PAD + _GAP
    used = max(
        _PAD + r.depth * _INDENT + 2 * _BOX_PAD + max(fnt.getlength(s) for s in r.lines) for r in rows
    )  # the picture is only as wide as its widest row (and its title)
    width = min(max_width, int(max([used + _PAD + 1, *(bold.getlength(h) + 2 * _PAD for h in heads)])))
    image = Image.new("RGB", (width, y + _PAD - _GAP), "white")
    draw = ImageDraw.Draw(image)
    for i, head in enumerate(heads):
        draw.text((_PAD, _PAD + i * (line_h + 1)), head, font=bold, fill="#111")
    for row, row_top in zip(rows, tops, strict=True):
        left = _PAD + row.depth * _INDENT
        mid = row_top + _BOX_PAD + line_h // 2
        if row.parent is not None:  # an elbow from the parent's left edge to this box
            stem = _PAD + rows[row.parent].depth * _INDENT + _INDENT // 2
            parent_bottom = tops[row.parent] + len(rows[row.parent].lines) * line_h + 2 * _BOX_PAD
            draw.line([(stem, parent_bottom), (stem, mid), (left, mid)], fill="#888", width=1)
        box_w = max(fnt.getlength(s) for s in row.lines) + 2 * _BOX_PAD
        box_h = len(row.lines) * line_h + 2 * _BOX_PAD
        draw.rounded_rectangle(
            [left, row_top, left + box_w, row_top + box_h], radius=4, fill=_STYLE[row.node.kind][1], outline="#555"
        )
        for k, text in enumerate(row.lines):
            draw.text((left + _BOX_PAD, row_top + _BOX_PAD + k * line_h), text, font=fnt, fill="black")
    buf = io.BytesIO()
    # A palette keeps the PNG small (the review form carries it as a data URI); the text stays crisp.
    image.quantize(colors=48, method=Image.Quantize.MEDIANCUT).save(buf, format="PNG", optimize=True)
    return buf.getvalue()
