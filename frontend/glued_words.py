"""Undo a recogniser habit: a short function word glued onto a scene word ("aufwelle" → "auf Welle").

Whisper base writes German prepositions and articles together with the noun that follows when the two
are spoken without a break. Only closed-class words (prepositions, articles, conjunctions) are split
off, and only when the rest is one of the scene's own words, so ordinary compounds stay intact.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from schemas.base import Language

FUNCTION_WORDS: dict[Language, tuple[str, ...]] = {
    "de": ("auf", "an", "am", "in", "im", "zum", "zur", "mit", "und", "die", "der", "das", "den", "dem", "des"),
    "en": ("the", "onto", "on", "to"),
    "zh": (),
}
"""Closed-class words, longest match first is not needed: each is tried in turn."""

_TOKEN = re.compile(r"\w+", re.UNICODE)


def scene_words(phrases: Iterable[str]) -> dict[str, str]:
    """Lower-case → spelled form of every word (≥ 4 letters) in the scene's names."""
    words: dict[str, str] = {}
    for phrase in phrases:
        for word in _TOKEN.findall(phrase):
            if len(word) >= 4 and not word.isdigit():
                words.setdefault(word.lower(), word)
    return words


def split_glued(text: str, words: dict[str, str], language: Language) -> str:
    """``text`` with every "<function word><scene word>" token split into the two words."""
    prefixes = FUNCTION_WORDS[language]
    if not prefixes or not words:
        return text

    def fix(match: re.Match[str]) -> str:
        token = match.group()
        lower = token.lower()
        if lower in words:
            return token
        for prefix in prefixes:
            rest = lower[len(prefix) :]
            if lower.startswith(prefix) and rest in words:
                return f"{token[: len(prefix)]} {words[rest]}"
        return token

    return _TOKEN.sub(fix, text)
