"""A narration's language is refused at detection when it is not en/de/zh, or when Whisper is unsure of it
(below faster-whisper's own acceptance bound, 0.5), naming the supported languages and ``--language``."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from frontend.errors import UnsupportedLanguageError
from frontend.transcribe import MIN_LANGUAGE_PROBABILITY, detect_language


class _Detector:
    """Answers ``detect_language`` as Whisper would, with a fixed guess."""

    def __init__(self, code: str, probability: float) -> None:
        self.code, self.probability = code, probability

    def detect_language(self, audio: Any) -> tuple[str, float, list[tuple[str, float]]]:
        return self.code, self.probability, [(self.code, self.probability)]


AUDIO = np.zeros(16000, np.float32)


def test_the_bound_is_faster_whispers_own() -> None:
    import inspect

    from faster_whisper import WhisperModel

    default = inspect.signature(WhisperModel.detect_language).parameters["language_detection_threshold"].default
    assert default == MIN_LANGUAGE_PROBABILITY


@pytest.mark.parametrize(("code", "p"), [("en", 0.99), ("de", 0.6), ("zh", 0.5)])
def test_a_sure_supported_language_is_taken(code: str, p: float) -> None:
    assert detect_language(_Detector(code, p), AUDIO) == code


@pytest.mark.parametrize(("code", "p", "says"), [
    ("en", 0.14, "cannot tell the narration's language: it sounds most like 'en', but only with p=0.14"),
    ("zh", 0.49, "only with p=0.49"),
    ("ja", 0.23, "sounds like 'ja' (p=0.23), which is not supported"),
    ("fr", 0.95, "sounds like 'fr' (p=0.95), which is not supported"),
])  # fmt: skip
def test_an_unsupported_or_unsure_language_fails_at_detection(code: str, p: float, says: str) -> None:
    with pytest.raises(UnsupportedLanguageError) as caught:
        detect_language(_Detector(code, p), AUDIO)
    assert says in str(caught.value)
    assert "supported languages: en, de, zh" in str(caught.value) and "--language" in str(caught.value)
    assert caught.value.exit_code == 46
