"""Chinese script normalisation: Whisper often writes Traditional characters and ASCII punctuation."""

from __future__ import annotations

import functools
import re
from typing import Any

_FULL_WIDTH = {",": "，", "?": "？", "!": "！", ":": "：", ";": "；"}
_ASCII_PUNCT = re.compile(r"\s*([,?!:;])\s*")


@functools.cache
def _converter() -> Any:
    import opencc

    return opencc.OpenCC("t2s")


def to_simplified(text: str) -> str:
    """``text`` with Traditional Chinese characters converted to Simplified (other scripts unchanged)."""
    return str(_converter().convert(text)) if text else text


def normalize_chinese(text: str) -> str:
    """Simplified characters and full-width punctuation (``，`` not ``,``), without stray spaces around it."""
    return _ASCII_PUNCT.sub(lambda m: _FULL_WIDTH[m.group(1)], to_simplified(text)).strip()
