"""Measured endpoints: the speed comes from a real HTTP answer, and the timeouts follow it."""

from __future__ import annotations

import json

import pytest

from llm.endpoints import TIMEOUT_BOUNDS_S, TIMEOUT_MARGIN, Endpoint, measure
from llm.errors import LLMError
from llm.session import serving


def test_timeouts_scale_with_the_measured_speed_within_bounds() -> None:
    fast = Endpoint(model="openai/m", api_base="http://x/v1", tokens_per_s=100.0, prompt_tokens_per_s=1000.0)
    slow = fast.model_copy(update={"tokens_per_s": 5.0, "prompt_tokens_per_s": 50.0})
    assert fast.timeout_s(3500, 1000) == pytest.approx(TIMEOUT_MARGIN * (1.0 + 10.0))
    assert slow.timeout_s(3500, 1000) == pytest.approx(TIMEOUT_MARGIN * (20.0 + 200.0))
    assert fast.timeout_s(10, 10) == TIMEOUT_BOUNDS_S[0]  # never sooner than the floor
    assert slow.timeout_s(350_000, 100_000) == TIMEOUT_BOUNDS_S[1]  # a stuck server is reported in the end
    assert Endpoint(model="openai/gpt-4o").timeout_s(3500, 1000, default_s=60.0) == 60.0  # not measured


def test_measure_reads_llama_cpp_timings(stub: type) -> None:
    timed = json.dumps({"ok": True})
    server = stub(answer=timed)
    original = server.handle

    def with_timings(body: dict) -> tuple[int, dict]:
        status, payload = original(body)
        payload["timings"] = {"predicted_per_second": 42.0, "prompt_per_second": 420.0}
        return status, payload

    server.handle = with_timings
    endpoint = measure("openai/tiny", server.api_base)
    assert (endpoint.tokens_per_s, endpoint.prompt_tokens_per_s) == (42.0, 420.0)
    (probe,) = server.requests
    assert probe["max_tokens"] > 0 and probe["model"] == "tiny"  # the provider prefix is litellm's, not the server's


def test_measure_without_timings_uses_the_wall_time(stub: type) -> None:
    server = stub(slow_after=0, slow_s=0.5)
    endpoint = measure("openai/stub", server.api_base)
    assert endpoint.tokens_per_s is not None and endpoint.tokens_per_s < 8 / 0.5 + 1  # 8 tokens in ≥ 0.5 s
    assert endpoint.prompt_tokens_per_s is None


def test_a_server_that_does_not_answer_is_one_clear_error() -> None:
    from llm.local import free_port

    url = f"http://127.0.0.1:{free_port()}/v1"
    with pytest.raises(LLMError, match="did not answer a test question"):
        measure("openai/none", url, timeout_s=5)


def test_serving_measures_an_api_base_and_leaves_cloud_and_offline_alone(stub: type) -> None:
    server = stub()
    said: list[str] = []
    with serving(["offline", "openai/stub", None], server.api_base, announce=said.append) as endpoints:
        assert list(endpoints) == ["openai/stub"]
        assert endpoints["openai/stub"].api_base == server.api_base
    with serving(["openai/gpt-4o"], None, announce=said.append) as endpoints:
        assert dict(endpoints) == {}  # a cloud model keeps the fixed timeouts; nothing is probed
    assert len(server.requests) == 1 and len(said) == 1 and "tokens/s" in said[0]
