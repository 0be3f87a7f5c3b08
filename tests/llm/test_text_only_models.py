"""Models that cannot see images, behind a real HTTP server that refuses image parts as llama.cpp does
without a projector: interpretation goes on from the text, matching says what to do or falls back as the
pipeline spec says."""

from __future__ import annotations

import json

import pytest

from llm import ImagesRefused, complete
from matching.errors import MatchError
from planning.interpret import transcript_of
from planning.model import ModelBackend
from schemas import KeyFrame
from specs import load_domain, load_scene
from tasks.match import match_stage

PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 32
ANSWER = json.dumps({"subtasks": [{"skill": "insert", "part": "gear1", "target": "shaft1"}]})


def test_an_image_refusal_is_its_own_error(stub: type) -> None:
    server = stub(refuse_images=True)
    message = {"role": "user", "content": [{"type": "text", "text": "hi"}, {"type": "image_url",
               "image_url": {"url": "data:image/png;base64,AAAA"}}]}  # fmt: skip
    with pytest.raises(ImagesRefused, match="does not accept images"):
        complete("openai/text-only", [message], api_base=server.api_base, retries=0)
    assert server.refused == ["images"] and len(server.requests) == 1  # not retried as if transient


def test_interpretation_asks_a_text_only_model_again_without_the_key_frames(stub: type) -> None:
    server = stub(refuse_images=True, answer=ANSWER)
    backend = ModelBackend("openai/text-only", api_base=server.api_base, retries=0)
    frames = [KeyFrame(index=0, time_s=1.0, source="auto", png=PNG)]
    plan = backend.interpret(
        transcript_of(["Put the large gear on the left shaft."], "en"), load_scene(), load_domain(), frames
    )
    assert [str(s) for s in plan.subtasks] == ["insert gear1 shaft1"]
    assert server.refused == ["images"]
    retry = server.requests[1]["messages"][1]["content"]
    assert isinstance(retry, str) and "image" not in retry.lower().split("key frame")[0]  # text only now


@pytest.mark.slow
def test_matching_with_a_text_only_model_is_a_clear_error_or_the_learned_matcher(stub: type) -> None:
    server = stub(refuse_images=True)
    with pytest.raises(MatchError, match=r"needs a model that takes images.*fallback: learned"):
        match_stage.fn("gearset", "openai/text-only", (), 0, None, (), None, server.api_base)
    outcome = match_stage.fn("gearset", "openai/text-only", (), 0, None, (), "learned", server.api_base)
    assert outcome.result.matcher.startswith("learned (fallback: openai/text-only does not accept images")
    assert len(outcome.result.pairs) == len(load_scene().ids("part"))
