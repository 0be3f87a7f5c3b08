"""A model server's address and measured speed, and the per-call timeouts that follow from that speed.

A fixed timeout is wrong both ways for local servers: a 135 M model on two idle cores writes ~100 tokens/s,
the same model on a busy machine 2–5 tokens/s, a 7 B model on a laptop ~10. So when video2bt talks to a
server it can measure (one it started, or an ``--api-base`` it was given) it asks one tiny question first,
and every later call waits for as long as its prompt and its ``max_tokens`` take at that speed, times a
margin, within :data:`TIMEOUT_BOUNDS_S`. Cloud providers keep the fixed default.
"""

from __future__ import annotations

import json
import time
import urllib.error
import urllib.request
from typing import Any

from pydantic import BaseModel, ConfigDict

from llm.client import scrub
from llm.errors import LLMError

TIMEOUT_MARGIN = 3.0
"""How many times the expected answer time a call may take before it counts as timed out (the machine's load
changes between the measurement and the call)."""
TIMEOUT_BOUNDS_S = (10.0, 900.0)
"""No call times out sooner than the first bound (connection set-up, a first slow token) or later than the
second (a stuck server is reported within 15 minutes)."""
CHARS_PER_TOKEN = 3.5
"""A conservative average for the prompts' mix of English text and JSON (so prompts are not under-counted)."""
PROBE_PROMPT = "Reply with the single word: ready. " * 8
PROBE_TOKENS = 8


class Endpoint(BaseModel):
    """Where a litellm model answers and how fast it was measured to be.

    ``model`` is the litellm name to call (``openai/<name>`` for an OpenAI-compatible server);
    ``prompt_tokens_per_s`` / ``tokens_per_s``: prompt processing and generation speed, None when not measured.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    model: str
    api_base: str | None = None
    tokens_per_s: float | None = None
    prompt_tokens_per_s: float | None = None
    vision: bool | None = None
    """Whether the model takes images: False for a GGUF served without a projector, None when unknown
    (then a refusal is noticed on the first call)."""

    def timeout_s(self, prompt_chars: int, max_tokens: int, default_s: float = 60.0) -> float:
        """How long one call with a prompt of ``prompt_chars`` characters answering up to ``max_tokens`` may
        take: the measured time for that much work × :data:`TIMEOUT_MARGIN`, within :data:`TIMEOUT_BOUNDS_S`;
        ``default_s`` when the speed was not measured."""
        if not self.tokens_per_s:
            return default_s
        prompt_speed = self.prompt_tokens_per_s or self.tokens_per_s * 10  # prompts are read ~10× faster
        expected = prompt_chars / CHARS_PER_TOKEN / prompt_speed + max_tokens / self.tokens_per_s
        low, high = TIMEOUT_BOUNDS_S
        return min(high, max(low, expected * TIMEOUT_MARGIN))

    def describe(self) -> str:
        """One line for the user: where it answers and how fast."""
        speed = (
            f"{self.tokens_per_s:.1f} tokens/s generation, {self.prompt_tokens_per_s or 0:.0f} tokens/s prompt"
            if self.tokens_per_s
            else "speed not measured"
        )
        return f"{self.model} at {self.api_base or 'its provider'} ({speed})"


def measure(model: str, api_base: str, *, timeout_s: float = 300.0) -> Endpoint:
    """Ask the OpenAI-compatible server at ``api_base`` one tiny question and time it.

    llama.cpp's server reports its own ``timings`` (prompt and generation speed); for any other server the
    generation speed is the tokens written over the wall time (prompt time included, so on the safe side).
    :class:`LLMError` when the server does not answer."""
    body = {
        "model": model.split("/", 1)[-1],
        "messages": [{"role": "user", "content": PROBE_PROMPT}],
        "max_tokens": PROBE_TOKENS,
        "temperature": 0,
    }
    request = urllib.request.Request(
        api_base.rstrip("/") + "/chat/completions",
        data=json.dumps(body).encode(),
        headers={"Content-Type": "application/json"},
    )
    start = time.monotonic()
    try:
        with urllib.request.urlopen(request, timeout=timeout_s) as response:
            answer: dict[str, Any] = json.loads(response.read())
    except (OSError, urllib.error.URLError, ValueError) as exc:
        raise LLMError(f"{model}: the server at {api_base} did not answer a test question: {scrub(str(exc))}") from None
    wall = max(time.monotonic() - start, 1e-3)
    timings = answer.get("timings") or {}
    generated = int((answer.get("usage") or {}).get("completion_tokens") or PROBE_TOKENS)
    tokens_per_s = float(timings.get("predicted_per_second") or generated / wall)
    prompt_per_s = timings.get("prompt_per_second")
    return Endpoint(
        model=model,
        api_base=api_base,
        tokens_per_s=tokens_per_s,
        prompt_tokens_per_s=float(prompt_per_s) if prompt_per_s else None,
    )
