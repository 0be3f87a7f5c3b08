"""Calls to a model through litellm: prompts from ``specs/prompts``, one plain ``complete`` function,
a pure cache key, images as base64 ``image_url`` parts, retries with backoff, and a fallback from a
JSON-schema response format to ``json_object`` for servers that refuse schemas.

API keys come from the environment as litellm reads them (``OPENAI_API_KEY`` …); nothing here
takes, logs or stores them, and error messages are scrubbed of anything that looks like a key.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import re
import time
from collections.abc import Callable, Mapping, Sequence
from functools import lru_cache
from typing import Any

from pydantic import BaseModel

from planning.errors import PlanningError

Message = dict[str, Any]
RETRYABLE = ("RateLimitError", "Timeout", "APIConnectionError", "ServiceUnavailableError")
_SCHEMA_REFUSAL = re.compile(r"json_schema|response_format|json_object|schema", re.IGNORECASE)
_KEYLIKE = re.compile(r"\b(sk|pk|key|api|AIza)[-_A-Za-z0-9]{16,}\b")


def litellm_module() -> Any:
    """litellm, imported on first use with the local price map (the default fetches one over the network)."""
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm

    return litellm


@lru_cache(maxsize=4)
def _environment(folder: str) -> Any:
    import jinja2

    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(folder),
        undefined=jinja2.StrictUndefined,
        autoescape=False,
        keep_trailing_newline=False,
        trim_blocks=False,
    )


def render(template: str, **context: Any) -> str:
    """A prompt rendered from ``specs/prompts/<template>`` (missing variables are an error)."""
    import jinja2

    from specs import SPECS_ROOT

    try:
        return str(_environment(str(SPECS_ROOT / "prompts")).get_template(template).render(**context)).strip()
    except jinja2.TemplateNotFound:
        names = sorted(p.name for p in (SPECS_ROOT / "prompts").glob("*.j2"))
        raise PlanningError(f"no prompt template {template!r}; shipped: {names}") from None


def image_part(png: bytes) -> Message:
    """A PNG as an OpenAI-style ``image_url`` content part (base64 data URL)."""
    return {"type": "image_url", "image_url": {"url": "data:image/png;base64," + base64.b64encode(png).decode()}}


def user_message(text: str, images: Sequence[bytes] = ()) -> Message:
    """A user turn: plain text, or text followed by image parts."""
    if not images:
        return {"role": "user", "content": text}
    return {"role": "user", "content": [{"type": "text", "text": text}, *(image_part(p) for p in images)]}


def call_key(model: str, messages: Sequence[Mapping[str, Any]]) -> str:
    """A stable hash of a call: the model, the prompt text and the sha256 of each image (not its bytes)."""

    def strip(value: Any) -> Any:
        if isinstance(value, Mapping):
            if value.get("type") == "image_url":
                url = str(value.get("image_url", {}).get("url", ""))
                return {"image_sha256": hashlib.sha256(url.encode()).hexdigest()}
            return {k: strip(v) for k, v in sorted(value.items())}
        if isinstance(value, list | tuple):
            return [strip(v) for v in value]
        return value

    blob = json.dumps({"model": model, "messages": strip(list(messages))}, sort_keys=True, ensure_ascii=False)
    return hashlib.sha256(blob.encode()).hexdigest()


def scrub(text: str) -> str:
    """An error message without anything that looks like an API key."""
    return _KEYLIKE.sub("[redacted]", text)


def complete(
    model: str,
    messages: Sequence[Message],
    response_format: type[BaseModel] | Mapping[str, Any] | None = None,
    *,
    api_base: str | None = None,
    timeout_s: float = 60.0,
    retries: int = 4,
    backoff_s: float = 1.0,
    sleep: Callable[[float], None] = time.sleep,
    completion: Callable[..., Any] | None = None,
    **kwargs: Any,
) -> str:
    """The text of one model answer. Rate limits, timeouts and connection errors are retried with
    exponential backoff (``retries`` times); a server that refuses the JSON-schema response format is
    asked again once with ``{"type": "json_object"}``. Other failures raise :class:`PlanningError`.

    ``completion`` defaults to ``litellm.completion``; ``kwargs`` go to it (``mock_response`` …).
    """
    litellm = litellm_module()
    call = completion or litellm.completion
    fmt: Any = response_format
    fell_back = False
    attempt = 0
    while True:
        try:
            response = call(
                model=model,
                messages=list(messages),
                response_format=fmt,
                api_base=api_base,
                timeout=timeout_s,
                temperature=0,
                **kwargs,
            )
        except Exception as exc:  # litellm maps every provider error onto its own classes
            name = type(exc).__name__
            text = scrub(str(exc))
            if fmt is not None and not fell_back and _SCHEMA_REFUSAL.search(text) and "RateLimit" not in name:
                fmt, fell_back = _json_object(response_format), True
                continue
            if any(r in name for r in RETRYABLE) or isinstance(exc, litellm.RateLimitError | litellm.Timeout):
                if attempt >= retries:
                    raise PlanningError(f"{model}: {name} after {attempt + 1} attempts: {text[:300]}") from None
                sleep(backoff_s * (2**attempt))
                attempt += 1
                continue
            raise PlanningError(f"{model}: {name}: {text[:300]}") from None
        content = response.choices[0].message.content
        if not isinstance(content, str) or not content.strip():
            raise PlanningError(f"{model}: empty answer")
        return content


def _json_object(response_format: Any) -> dict[str, Any]:
    fmt: dict[str, Any] = {"type": "json_object"}
    if isinstance(response_format, type) and issubclass(response_format, BaseModel):
        fmt["schema"] = response_format.model_json_schema()
    return fmt


def parse_json(text: str) -> Any:
    """JSON from a model answer, tolerating a fenced code block around it."""
    stripped = text.strip()
    fenced = re.match(r"^```(?:json)?\s*(.*?)\s*```$", stripped, re.DOTALL)
    if fenced:
        stripped = fenced.group(1)
    return json.loads(stripped)
