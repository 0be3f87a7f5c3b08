"""The VLM matcher through litellm with recorded answers (``mock_response``): the same code path as a
real model — messages with base64 images, validation, retries with diagnostics."""

from __future__ import annotations

import json

import pytest

from matching.detect import Detection, detect
from matching.errors import MatchError
from matching.layouts import TrialWorld, truth
from matching.vlm import VlmMatcher, parse_answer
from schemas.scene import Scene
from specs import load_scene


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def view(scene: Scene) -> tuple[Detection, dict[int, str]]:
    tw = TrialWorld(scene)
    try:
        cap = tw.capture(1)
    finally:
        tw.close()
    det = detect(cap.rgb, cap.depth, cap.camera, scene)
    gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
    assert all(gt.values())
    return det, {m: str(n) for m, n in gt.items()}


def _answer(mapping: dict[int, str]) -> str:
    return json.dumps({"matches": [{"mask": m, "name": n} for m, n in mapping.items()]})


@pytest.fixture(scope="module")
def vlm() -> VlmMatcher:
    return VlmMatcher("openai/gpt-4o", retries=2, views=2)


def test_valid_answer(vlm: VlmMatcher, view: tuple[Detection, dict[int, str]], scene: Scene) -> None:
    det, gt = view
    vlm.mock_responses = [_answer(gt)]
    r = vlm.match(det, scene, {})
    assert r.as_dict() == gt and r.matcher == "vlm"
    assert len(vlm.attempts) == 1 and vlm.attempts[0]["problems"] == []
    content = vlm.last_messages[0]["content"]
    images = [c for c in content if c["type"] == "image_url"]
    assert len(images) == 1 + 5 * 2
    assert all(c["image_url"]["url"].startswith("data:image/png;base64,iVBOR") for c in images)
    prompt = content[0]["text"]
    assert all(n in prompt for n in scene.ids("part")) and "1, 2, 3, 4, 5" in prompt


def test_fenced_answer_is_accepted(vlm: VlmMatcher, view: tuple[Detection, dict[int, str]], scene: Scene) -> None:
    det, gt = view
    vlm.mock_responses = ["Here you go:\n```json\n" + _answer(gt) + "\n```"]
    assert vlm.match(det, scene, {}).as_dict() == gt


@pytest.mark.parametrize(
    ("bad", "problem"),
    [
        ("the masks are gears, mostly", "not JSON"),
        ("unknown_name", "not a part of the scene"),
        ("duplicate", "given to two masks"),
    ],
)
def test_invalid_answer_is_retried_with_diagnostics(
    vlm: VlmMatcher, view: tuple[Detection, dict[int, str]], scene: Scene, bad: str, problem: str
) -> None:
    det, gt = view
    if bad == "unknown_name":
        bad = _answer({**gt, 1: "hammer"})
    elif bad == "duplicate":
        bad = _answer({**gt, 2: gt[1]})
    vlm.mock_responses = [bad, _answer(gt)]
    r = vlm.match(det, scene, {})
    assert r.as_dict() == gt
    assert len(vlm.attempts) == 2 and any(problem in p for p in vlm.attempts[0]["problems"])
    retry = vlm.last_messages[-1]
    assert retry["role"] == "user" and problem in retry["content"]
    assert vlm.last_messages[-2] == {"role": "assistant", "content": bad}


def test_reviewer_constraints_bind_the_vlm(
    vlm: VlmMatcher, view: tuple[Detection, dict[int, str]], scene: Scene
) -> None:
    det, gt = view
    swapped = {**gt, 1: gt[2], 2: gt[1]}
    vlm.mock_responses = [_answer(swapped), _answer(gt)]
    r = vlm.match(det, scene, {1: gt[1]})
    assert r.as_dict() == gt
    assert "fixed by the reviewer" in vlm.attempts[0]["problems"][0]
    assert f"mask 1 is `{gt[1]}`" in vlm.last_messages[0]["content"][0]["text"]


def test_gives_up_after_the_retries(vlm: VlmMatcher, view: tuple[Detection, dict[int, str]], scene: Scene) -> None:
    det, _ = view
    vlm.mock_responses = ["{}", "[]", '{"matches": []}']
    with pytest.raises(MatchError, match="no valid match in 3 attempts"):
        vlm.match(det, scene, {})
    assert len(vlm.attempts) == 3


def test_parse_answer_lists_every_problem() -> None:
    text = _answer({1: "gear1", 2: "gear1", 7: "gear2"})
    with pytest.raises(MatchError) as err:
        parse_answer(text, (1, 2, 3), ("gear1", "gear2", "gear3"), {})
    msg = str(err.value)
    assert "mask 7 does not exist" in msg and "two masks" in msg and "[3]" in msg
