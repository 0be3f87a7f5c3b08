"""Chinese script normalisation: Whisper often writes Traditional characters; video2bt uses Simplified."""

from __future__ import annotations

import functools
from typing import Any


@functools.cache
def _converter() -> Any:
    import opencc

    return opencc.OpenCC("t2s")


def to_simplified(text: str) -> str:
    """``text`` with Traditional Chinese characters converted to Simplified (other scripts unchanged)."""
    return str(_converter().convert(text)) if text else text
