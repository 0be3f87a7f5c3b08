"""The error root of model calls."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class LLMError(Video2BTError):
    """A model could not be asked: the provider refused (bad key, unknown model …), or transient errors
    (rate limits, timeouts, lost connections) outlasted the retries. The message never holds a key."""

    exit_code = ExitCode.MODEL_CALL
