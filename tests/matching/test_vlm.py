"""The VLM matcher through the shared litellm client (:mod:`llm`) with recorded answers
(``mock_response``): the same code path as a real model — messages with base64 images, validation,
retries with diagnostics, retries of transient errors with backoff, scrubbed one-line failures."""

from __future__ import annotations

import json
import logging

import pytest

from llm import LLMError, litellm_module
from matching.detect import Detection, detect
from matching.errors import MatchError
from matching.layouts import TrialWorld, truth
from matching.vlm import VlmMatcher, parse_answer
from schemas.errors import ExitCode
from schemas.scene import Scene
from specs import load_scene

MODEL = "openai/gpt-4o"
FAKE_KEY = "Zq9xFAKEvideo2btTESTkey0042"
"""A fake API key that matches no key-like pattern: only the environment-value scrub can hide it."""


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
        ('{"matches": [{"mask": "one"}]}', "not JSON of the form"),
        ('{"masks": {"1": "gear1"}}', "matches: Field required"),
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


def test_cluttered_view_leaves_distractors_unnamed_and_asks_for_a_missing_part(vlm: VlmMatcher, scene: Scene) -> None:
    from matching.clutter import ClutterConfig

    tw = TrialWorld(scene, clutter=ClutterConfig())
    try:
        cap = tw.capture(3)
    finally:
        tw.close()
    det = detect(cap.rgb, cap.depth, cap.camera, scene)
    gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
    parts = {m: str(n) for m, n in gt.items() if n is not None}
    distractors = [m for m, n in gt.items() if n is None]
    assert distractors and len(parts) == 5  # a view with more masks than parts
    short = dict(list(parts.items())[:4])
    vlm.mock_responses = [_answer(short), _answer(parts)]
    r = vlm.match(det, scene, {})
    assert r.as_dict() == parts  # the distractor masks stay unnamed
    missing = next(n for n in parts.values() if n not in short.values())
    assert any(f"parts [{missing!r}] have no mask" in p for p in vlm.attempts[0]["problems"])
    assert "leave such masks out" in vlm.last_messages[0]["content"][0]["text"]


def test_parse_answer_lists_every_problem() -> None:
    text = _answer({1: "gear1", 2: "gear1", 7: "gear2"})
    with pytest.raises(MatchError) as err:
        parse_answer(text, (1, 2, 3), ("gear1", "gear2", "gear3"), {})
    msg = str(err.value)
    assert "mask 7 does not exist" in msg and "two masks" in msg and "[3]" in msg


# -- faults on the matching path: VlmMatcher → llm.complete → litellm.completion(mock_response=…) --


def test_transient_errors_are_retried_with_backoff_then_the_answer_is_used(
    view: tuple[Detection, dict[int, str]], scene: Scene
) -> None:
    det, gt = view
    litellm = litellm_module()
    limit = litellm.RateLimitError(message="slow down", llm_provider="openai", model=MODEL)
    timeout = litellm.Timeout(message="took too long", model=MODEL, llm_provider="openai")
    waits: list[float] = []
    vlm = VlmMatcher(MODEL, mock_responses=[limit, timeout, _answer(gt)], backoff_s=0.25, sleep=waits.append)
    assert vlm.match(det, scene, {}).as_dict() == gt
    assert waits == [0.25, 0.5] and len(vlm.attempts) == 1  # one validated answer, after two waits


def test_a_server_refusing_json_schema_gets_json_object(view: tuple[Detection, dict[int, str]], scene: Scene) -> None:
    det, gt = view
    litellm = litellm_module()
    refusal = litellm.BadRequestError(message="response_format json_schema is not supported", model=MODEL,
                                      llm_provider="openai")  # fmt: skip
    vlm = VlmMatcher(MODEL, mock_responses=[refusal, _answer(gt)], sleep=lambda s: None)
    assert vlm.match(det, scene, {}).as_dict() == gt


def test_permanent_failure_is_one_clear_line_without_the_key(
    view: tuple[Detection, dict[int, str]],
    scene: Scene,
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
) -> None:
    det, gt = view
    monkeypatch.setenv("OPENAI_API_KEY", FAKE_KEY)
    caplog.set_level(logging.DEBUG)
    litellm = litellm_module()
    refused = litellm.AuthenticationError(
        message=f"Incorrect API key provided: {FAKE_KEY}.\nSee your account.", llm_provider="openai", model=MODEL
    )
    vlm = VlmMatcher(MODEL, mock_responses=[refused, _answer(gt)], sleep=lambda s: None)
    with pytest.raises(LLMError) as info:
        vlm.match(det, scene, {})
    message = str(info.value)
    assert message.startswith(f"{MODEL}: AuthenticationError") and "OPENAI_API_KEY" in message
    assert "\n" not in message and FAKE_KEY not in message and "[redacted]" in message
    assert info.value.exit_code == ExitCode.MODEL_CALL and vlm.attempts == []  # not retried, nothing validated
    assert FAKE_KEY not in caplog.text


def test_retries_that_run_out_raise_without_the_key(
    view: tuple[Detection, dict[int, str]],
    scene: Scene,
    monkeypatch: pytest.MonkeyPatch,
    caplog: pytest.LogCaptureFixture,
) -> None:
    det, _ = view
    monkeypatch.setenv("OPENAI_API_KEY", FAKE_KEY)
    caplog.set_level(logging.DEBUG)
    litellm = litellm_module()
    lost = litellm.APIConnectionError(message=f"reset while sending {FAKE_KEY}", llm_provider="openai", model=MODEL)
    vlm = VlmMatcher(MODEL, mock_responses=[lost] * 3, call_retries=2, sleep=lambda s: None)
    with pytest.raises(LLMError, match="APIConnectionError after 3 attempts") as info:
        vlm.match(det, scene, {})
    assert "retrying" in caplog.text
    assert FAKE_KEY not in caplog.text and FAKE_KEY not in str(info.value)
