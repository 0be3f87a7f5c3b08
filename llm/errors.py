"""The error root of model calls."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class LLMError(Video2BTError):
    """A model could not be asked: the provider refused (bad key, unknown model …), or transient errors
    (rate limits, timeouts, lost connections) outlasted the retries. The message never holds a key."""

    exit_code = ExitCode.MODEL_CALL


class ImagesRefused(LLMError):
    """The model (or its server) does not take images: a text-only model asked with key frames or renders.
    Callers that can do without the images ask again without them; others say which model to use instead."""
