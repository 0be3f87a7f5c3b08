"""The one litellm client: every model call of video2bt (planning's LLM, matching's VLM) goes through
:func:`llm.client.complete` — retries with backoff, a JSON-schema → ``json_object`` fallback, key
scrubbing, one-line :class:`LLMError` messages — and answers are validated with
:func:`llm.client.parse_model` before anything uses them.

litellm itself is imported on first use (it costs seconds, and needs ``LITELLM_LOCAL_MODEL_COST_MAP``).
"""

from llm.client import (
    Message,
    Recorded,
    call_key,
    complete,
    image_part,
    litellm_module,
    parse_json,
    parse_model,
    render,
    scrub,
    user_message,
)
from llm.errors import ImagesRefused, LLMError

__all__ = [
    "ImagesRefused",
    "LLMError",
    "Message",
    "Recorded",
    "call_key",
    "complete",
    "image_part",
    "litellm_module",
    "parse_json",
    "parse_model",
    "render",
    "scrub",
    "user_message",
]
