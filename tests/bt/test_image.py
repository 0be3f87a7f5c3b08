"""The tree pictures are legible in the review form: at most 440 px wide, so shown unscaled, labels ≥ 11 px."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from bt.image import LABEL_PX, MAX_WIDTH, bt_png
from schemas import Action, BTNode, BTPlan, Condition, Sequence

FORM_PX = 440  # how wide the Prefect UI's review form shows a picture at most


def _nodes(node: BTNode) -> int:
    return 1 if isinstance(node, Condition | Action) else 1 + sum(_nodes(c) for c in node.children)


def _text_bands(png: bytes) -> list[int]:
    """Heights (px) of the horizontal bands that hold label text (black ink; boxes and lines are grey).

    A gap of up to 3 blank rows stays inside a band (an underscore sits apart below its word).
    """
    ink = np.flatnonzero((np.asarray(Image.open(io.BytesIO(png)).convert("L")) < 60).any(axis=1))
    if not len(ink):
        return []
    breaks = np.flatnonzero(np.diff(ink) > 4)
    starts = [ink[0], *ink[breaks + 1]]
    ends = [*ink[breaks], ink[-1]]
    return [int(e - s + 1) for s, e in zip(starts, ends, strict=True)]


def _shown_px(png: bytes) -> float:
    """How tall a label is on screen when the form shows the picture at most FORM_PX wide."""
    width = Image.open(io.BytesIO(png)).width
    glyphs = sorted(_text_bands(png))
    return glyphs[len(glyphs) // 2] * min(1.0, FORM_PX / width)  # the median label's ink height


def test_every_subtree_fits_the_form_with_labels_of_at_least_11_px(plans: dict[str, BTPlan]) -> None:
    assert MAX_WIDTH <= FORM_PX and LABEL_PX >= 11
    for plan in plans.values():
        for i, tree in enumerate(plan.subtrees):
            png = bt_png(tree)
            image = Image.open(io.BytesIO(png))
            assert image.format == "PNG" and image.width <= FORM_PX, (i, image.size)
            assert len(_text_bands(png)) == _nodes(tree)  # one label line per node: nothing left out or wrapped
            assert _shown_px(png) >= 11, (i, _shown_px(png))
            assert len(png) < 20_000  # it travels inside the review's markdown as a data URI


def test_a_narrow_picture_wraps_long_labels_instead_of_shrinking(plan5: BTPlan) -> None:
    tree = plan5.subtrees[1]  # its longest label: change_tool(panda, wide_gripper, parallel_gripper)!
    png = bt_png(tree, "b_1: insert compound_gear shaft2, a title long enough to need a second line", max_width=280)
    image = Image.open(io.BytesIO(png))
    assert image.width <= 280
    bands = _text_bands(png)  # the lines of one box touch: a wrapped label is one band, two lines tall
    assert len(bands) == _nodes(tree) + 1 and sum(b > 2 * LABEL_PX for b in bands) >= 2  # the title and a label
    assert _shown_px(png) >= 11


@pytest.mark.parametrize("depth", [1, 8])
def test_small_and_deep_trees_draw(depth: int) -> None:
    tree: BTNode = Action(action="retrieve_pose", args=("gear1",))
    for k in range(depth - 1):
        tree = Sequence(name=f"level_{k}", children=(Condition(predicate="pose_is_known", args=("gear1",)), tree))
    png = bt_png(tree)
    assert Image.open(io.BytesIO(png)).width <= FORM_PX and len(_text_bands(png)) == _nodes(tree)
