"""Calls to a model through litellm: prompts from ``specs/prompts``, one plain :func:`complete`, a pure
cache key, images as base64 ``image_url`` parts, retries with backoff, a fallback from a JSON-schema
response format to ``json_object`` for servers that refuse schemas, and answer validation.

API keys come from the environment as litellm reads them (``OPENAI_API_KEY`` …); nothing here takes,
logs or stores them, and every message (errors and log lines) is scrubbed of the values of the
environment's key variables and of anything that looks like a key.

Recorded answers (:class:`Recorded`) go through litellm's own ``mock_response``, so a test runs the
same code as a live call — the messages, the response format, the retries.
"""

from __future__ import annotations

import base64
import hashlib
import json
import logging
import os
import re
import time
from collections.abc import Callable, Mapping, Sequence
from functools import lru_cache
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from llm.errors import ImagesRefused, LLMError
from schemas.errors import Video2BTError

Message = dict[str, Any]
M = TypeVar("M", bound=BaseModel)

RETRYABLE = ("RateLimitError", "Timeout", "APIConnectionError", "ServiceUnavailableError")
"""litellm exception names (substrings) that are worth another try after a pause."""
_HINTS = {
    "AuthenticationError": " (check the provider's key variable, e.g. OPENAI_API_KEY)",
    "PermissionDeniedError": " (the key may not use this model)",
    "NotFoundError": " (check the model name and api_base)",
}
_SCHEMA_REFUSAL = re.compile(r"json_schema|response_format|json_object|schema", re.IGNORECASE)
_NO_IMAGES = re.compile(
    r"image input is not supported|does not support (image|vision|multimodal)|mmproj|"
    r"(image|vision|multimodal)[^.]{0,40}not (supported|enabled)",
    re.IGNORECASE,
)
"""How servers say a model cannot see images (llama.cpp without a projector, vLLM/Ollama text models)."""
_KEYLIKE = re.compile(r"\b(sk|pk|key|api|AIza)[-_A-Za-z0-9]{16,}\b")
_SECRET_VARIABLE = re.compile(r"(KEY|TOKEN|SECRET|PASSWORD)$", re.IGNORECASE)
_FENCE = re.compile(r"```(?:json)?\s*(.*?)```", re.DOTALL)
_CHATTY_LOGGERS = ("LiteLLM", "LiteLLM Router", "LiteLLM Proxy", "openai", "openai._base_client", "httpx")
"""The loggers litellm and its HTTP clients write on: their records pass :class:`_Redact` first."""

log = logging.getLogger(__name__)


class _Redact(logging.Filter):
    """Scrubs keys out of every record of the logger it sits on (message, arguments, traceback text)."""

    def filter(self, record: logging.LogRecord) -> bool:
        record.msg, record.args = _redact(record.getMessage()), None
        if record.exc_info and not record.exc_text:
            record.exc_text = _redact(logging.Formatter().formatException(record.exc_info))
        elif record.exc_text:
            record.exc_text = _redact(record.exc_text)
        return True


_REDACT = _Redact()


def litellm_module() -> Any:
    """litellm, imported on first use with the local price map (the default fetches one over the network);
    the loggers it writes on get a filter that scrubs keys out of their records."""
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm

    litellm.suppress_debug_info = True  # else every provider error prints a "Give Feedback" banner on stdout
    for name in _CHATTY_LOGGERS:
        logger = logging.getLogger(name)
        if _REDACT not in logger.filters:
            logger.addFilter(_REDACT)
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
    """A prompt rendered from ``specs/prompts/<template>`` (a missing variable is an error)."""
    import jinja2

    from specs.loader import SPECS_ROOT, SpecError

    try:
        return str(_environment(str(SPECS_ROOT / "prompts")).get_template(template).render(**context)).strip()
    except jinja2.TemplateNotFound:
        names = sorted(p.name for p in (SPECS_ROOT / "prompts").glob("*.j2"))
        raise SpecError(SPECS_ROOT / "prompts" / template, f"no such prompt template; shipped: {names}") from None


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


def _redact(text: str) -> str:
    for name, value in os.environ.items():
        if len(value) >= 8 and _SECRET_VARIABLE.search(name) and value in text:
            text = text.replace(value, "[redacted]")
    return _KEYLIKE.sub("[redacted]", text)


def scrub(text: str) -> str:
    """``text`` on one line, without the value of any key variable of the environment
    (``*_KEY``, ``*_TOKEN``, ``*_SECRET``, ``*_PASSWORD``) and without anything that looks like a key."""
    return " ".join(_redact(text).split())


class Recorded:
    """A ``completion`` that answers each call with the next recorded answer through litellm's own
    ``mock_response``: a string is the answer's text, an exception instance (``litellm.RateLimitError``
    …) is raised by litellm as a provider's error would be. ``calls`` keeps the arguments of each call."""

    def __init__(self, answers: Sequence[str | BaseException]) -> None:
        self.answers = list(answers)
        self.calls: list[dict[str, Any]] = []

    def __call__(self, **kwargs: Any) -> Any:
        if len(self.calls) >= len(self.answers):
            raise LLMError(
                f"{kwargs.get('model')}: no recorded answer for call {len(self.calls) + 1}; "
                f"{len(self.answers)} recorded"
            )
        self.calls.append(kwargs)
        return litellm_module().completion(**kwargs, mock_response=self.answers[len(self.calls) - 1])


def _transient(exc: Exception, litellm: Any) -> bool:
    name = type(exc).__name__
    return any(r in name for r in RETRYABLE) or isinstance(exc, litellm.RateLimitError | litellm.Timeout)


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
    exponential backoff (``retries`` times, ``backoff_s``, 2×, 4× … apart); a server that refuses the
    JSON-schema response format is asked again once with ``{"type": "json_object"}``. Any other
    failure, or the last transient one, raises :class:`LLMError` with a one-line, scrubbed message.

    ``completion`` defaults to ``litellm.completion`` (:class:`Recorded` replays recorded answers
    through it); ``kwargs`` go to it (``max_tokens`` …).
    """
    litellm = litellm_module()
    call = completion or litellm.completion
    if api_base and model.startswith("openai/") and not os.environ.get("OPENAI_API_KEY"):
        kwargs.setdefault("api_key", "no-key")  # a local server wants none; the OpenAI client insists on one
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
                max_retries=0,  # the retries are ours (counted, logged, backed off); the SDK's would multiply them
                **kwargs,
            )
        except Video2BTError:
            raise  # already a message for the user (e.g. no recorded answer left)
        except Exception as exc:  # litellm maps every provider error onto its own classes
            name = type(exc).__name__
            text = scrub(str(exc))[:300]
            transient = _transient(exc, litellm)
            if fmt is not None and not fell_back and not transient and _SCHEMA_REFUSAL.search(text):
                log.info("%s refused the JSON-schema response format (%s); asking for json_object", model, name)
                fmt, fell_back = _json_object(response_format), True
                continue
            if not transient and _has_images(messages) and _NO_IMAGES.search(text):
                raise ImagesRefused(f"{model} does not accept images: {text[:200]}") from None
            if not transient:
                raise LLMError(f"{model}: {name}: {text}{_HINTS.get(name, '')}") from None
            if attempt >= retries:
                raise LLMError(f"{model}: {name} after {attempt + 1} attempts: {text}") from None
            wait = backoff_s * (2**attempt)
            log.warning("%s: %s on attempt %d, retrying in %.1f s: %s", model, name, attempt + 1, wait, text)
            sleep(wait)
            attempt += 1
            continue
        content = response.choices[0].message.content
        if not isinstance(content, str) or not content.strip():
            raise LLMError(f"{model}: empty answer")
        return content


def _has_images(messages: Sequence[Mapping[str, Any]]) -> bool:
    return any(
        isinstance(part, Mapping) and part.get("type") == "image_url"
        for m in messages
        if isinstance(m.get("content"), list)
        for part in m["content"]
    )


def _json_object(response_format: Any) -> dict[str, Any]:
    """The ``json_object`` form of a response format, keeping its schema (llama-cpp-python's server, for one,
    takes ``{"type": "json_object", "schema": …}`` where it refuses ``json_schema``)."""
    fmt: dict[str, Any] = {"type": "json_object"}
    if isinstance(response_format, type) and issubclass(response_format, BaseModel):
        fmt["schema"] = response_format.model_json_schema()
    elif isinstance(response_format, Mapping) and isinstance(response_format.get("json_schema"), Mapping):
        fmt["schema"] = response_format["json_schema"].get("schema", {})
    return fmt


def parse_json(text: str) -> Any:
    """JSON from a model answer, tolerating a fenced code block (```json … ```) around it or within it."""
    stripped = text.strip()
    fenced = _FENCE.search(stripped)
    if fenced:
        stripped = fenced.group(1).strip()
    return json.loads(stripped)


def parse_model(text: str, schema: type[M]) -> M:
    """A model answer validated against ``schema``; :class:`ValueError` with a one-line reason when it is
    not JSON or not of that form (the caller sends the reason back to the model, or refuses the answer)."""
    try:
        data = parse_json(text)
    except ValueError as exc:
        raise ValueError(f"not valid JSON: {exc}") from None
    try:
        return schema.model_validate(data)
    except ValidationError as exc:
        where = "; ".join(f"{'.'.join(map(str, e['loc'])) or 'answer'}: {e['msg']}" for e in exc.errors()[:5])
        raise ValueError(f"not valid JSON of the requested form: {where}") from None
