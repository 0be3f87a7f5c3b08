"""What the review form shows is made for it: small pictures, captioned key frames, wrapped text trees, a
link to the review's own page — and the markdown that carries them stays small."""

from __future__ import annotations

import base64
import io
import os
import re
from unittest.mock import patch

import pytest
from PIL import Image

from bt import synthesize_plan, to_ascii
from flows.summaries import (
    ASCII_COLUMNS,
    CAPTION_PX,
    THUMB_WIDTH,
    bt_plan_markdown,
    full_page_link,
    keyframe_caption,
    review_artifact_key,
    task_plan_markdown,
)
from schemas import BTPlan, KeyFrame, Segment, Subtask, TaskPlan, Transcript
from specs import load_assembly, load_domain, load_scene

SENTENCES = (
    (0.5, 3.4, "First, insert the large gear onto the left shaft."),
    (4.8, 7.5, "Next, insert the double gear onto the middle shaft."),
)
TRANSCRIPT = Transcript(language="en", segments=tuple(Segment(start=a, end=b, text=t) for a, b, t in SENTENCES))


@pytest.fixture(scope="module")
def plan5() -> BTPlan:
    return synthesize_plan(load_assembly("gearset_5").steps, load_domain(), load_scene())


def _frame(time_s: float) -> KeyFrame:
    buf = io.BytesIO()
    Image.new("RGB", (640, 480), (90, 80, 70)).save(buf, format="PNG")
    return KeyFrame(index=int(time_s * 25), time_s=time_s, source="narration", png=buf.getvalue())


def _images(markdown: str) -> list[tuple[str, Image.Image, int]]:
    """(alt text, decoded image, bytes of its data URI) of every inline picture."""
    found = re.findall(r"!\[([^\]]*)\]\((data:image/(?:png|jpeg);base64,([A-Za-z0-9+/=]+))\)", markdown)
    return [(alt, Image.open(io.BytesIO(base64.b64decode(b64))), len(uri)) for alt, uri, b64 in found]


def _code_lines(markdown: str) -> list[str]:
    return [line for block in re.findall(r"```\n(.*?)```", markdown, flags=re.S) for line in block.splitlines()]


def test_the_tree_review_fits_the_form(plan5: BTPlan) -> None:
    page = bt_plan_markdown(plan5, {"SVR": 1.0, "LCR": 1.0, "ok": True, "diagnostics": []})
    pictures = _images(page)
    assert len(pictures) == len(plan5.subtrees)  # one picture per subtree
    assert all(image.width <= 440 for _alt, image, _n in pictures)
    lines = _code_lines(page)
    assert len(lines) >= sum(len(to_ascii(t).splitlines()) for t in plan5.subtrees)
    assert max(len(line) for line in lines) <= ASCII_COLUMNS
    # five subtrees used to make ~407 KB (2,700 px pictures); a description this size loads at once
    assert len(page.encode()) < 100_000, len(page.encode())


def _words(text: str) -> list[str]:
    return re.sub(r"[|`\-\s]+", " ", text).split()  # without the bars and branches


def test_wrapped_text_trees_keep_every_word_in_order(plan5: BTPlan) -> None:
    for tree in plan5.subtrees:
        whole = to_ascii(tree)
        assert _words(to_ascii(tree, ASCII_COLUMNS)) == _words(whole)  # the form's width: breaks between words
        narrow = to_ascii(tree, 40)  # so narrow that some words are cut: still every character, in order
        assert max(len(line) for line in narrow.splitlines()) <= 40
        assert "".join(_words(narrow)) == "".join(_words(whole))
    assert to_ascii(plan5) == to_ascii(plan5, None)  # no width: the outline as before


def test_key_frames_are_captioned_with_their_time_and_the_sentence_spoken() -> None:
    frames = (_frame(1.0), _frame(4.2), _frame(6.0))
    assert keyframe_caption(frames[0], TRANSCRIPT) == "1.0 s: First, insert the large gear onto the left shaft."
    assert keyframe_caption(frames[1], TRANSCRIPT).startswith("4.2 s: Next, insert")  # nearest sentence
    assert keyframe_caption(frames[2], None) == "6.0 s"
    plan = TaskPlan(subtasks=(Subtask(skill="insert", part="gear1", target="shaft1"),))
    page = task_plan_markdown(plan, TRANSCRIPT, frames)
    thumbs = _images(page)
    assert [alt for alt, _i, _n in thumbs] == [keyframe_caption(f, TRANSCRIPT) for f in frames]
    for _alt, image, size in thumbs:
        assert image.format == "JPEG" and image.width == THUMB_WIDTH <= 220  # two side by side in the form
        assert image.height > THUMB_WIDTH * 3 / 4 + 2 * CAPTION_PX  # the caption is drawn under the frame
        assert size < 16_000
    rows = [line for line in page.splitlines() if line.startswith("| ![")]
    assert len(rows) == 2 and rows[0].count("![") == 2  # a table: two thumbnails to a row


def test_captions_are_drawn_large_enough() -> None:
    plan = TaskPlan(subtasks=(Subtask(skill="insert", part="gear1", target="shaft1"),))
    (_alt, image, _n), *_ = _images(task_plan_markdown(plan, TRANSCRIPT, (_frame(1.0),)))
    gray = image.convert("L")
    below = gray.crop((0, round(THUMB_WIDTH * 3 / 4), image.width, image.height))
    ink_rows = [y for y in range(below.height) if min(below.crop((0, y, below.width, y + 1)).getdata()) < 80]
    assert CAPTION_PX >= 11 and ink_rows and ink_rows[-1] - ink_rows[0] >= 2 * CAPTION_PX  # time + sentence lines


def test_reviews_link_to_their_own_page_when_a_ui_serves_them(plan5: BTPlan, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("PREFECT__FLOW_RUN_ID", raising=False)
    from prefect.settings import PREFECT_API_URL, PREFECT_UI_URL, temporary_settings

    with temporary_settings(updates={PREFECT_UI_URL: "http://127.0.0.1:4299"}):
        link = "http://127.0.0.1:4299/v2/artifacts/key/review-synthesize"  # outside a flow run: the key's page
        assert f"]({link})" in bt_plan_markdown(plan5)
        assert "/artifacts/key/review-interpret)" in task_plan_markdown(plan5.task)
        with patch.dict(os.environ, {"PREFECT__RUNTIME__FLOW_RUN__ID": "abc"}):  # inside one: its Artifacts tab
            assert "](http://127.0.0.1:4299/v2/runs/flow-run/abc?tab=Artifacts)" in full_page_link("interpret")[0]
    with temporary_settings(restore_defaults={PREFECT_UI_URL, PREFECT_API_URL}):
        assert full_page_link("interpret") == []  # no server, no UI: no dead link
    assert review_artifact_key("refine_interpret") == "review-refine-interpret"
