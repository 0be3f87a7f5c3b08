"""Word and character error rates with a light, language-aware text normalisation.

English and German are scored by words (WER), Chinese by characters (CER). Normalisation folds case,
drops punctuation, joins hyphenated words and spells small numbers the way a narrator says them, so
"Shaft 1." and "shaft one" count as the same words.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence

from schemas.base import Language

_NUMBERS: dict[str, tuple[str, ...]] = {
    "en": ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"),
    "de": ("null", "eins", "zwei", "drei", "vier", "fünf", "sechs", "sieben", "acht", "neun"),
    "zh": ("零", "一", "二", "三", "四", "五", "六", "七", "八", "九"),
}
_DIGIT = re.compile(r"\d")
_HYPHENATED = re.compile(r"(?<=\w)-(?=\w)")


def normalize(text: str, language: Language) -> list[str]:
    """Tokens to compare: words for en/de, characters for zh."""
    text = unicodedata.normalize("NFKC", text)
    if language == "zh":
        from frontend.chinese import to_simplified

        text = _DIGIT.sub(lambda m: _NUMBERS["zh"][int(m.group())], to_simplified(text))
        return [ch for ch in text if unicodedata.category(ch)[0] in "LN"]
    text = _HYPHENATED.sub("", text)  # "Doppel-Zahnrad" = "Doppelzahnrad", "two-layer" = "twolayer" on both sides
    text = _DIGIT.sub(lambda m: f" {_NUMBERS[language][int(m.group())]} ", text.lower())
    text = "".join(ch if unicodedata.category(ch)[0] in "LN" or ch == "'" else " " for ch in text)
    return [w.strip("'") for w in text.split() if w.strip("'")]


def edit_distance(ref: Sequence[str], hyp: Sequence[str]) -> int:
    """Levenshtein distance between two token sequences (substitutions, insertions, deletions)."""
    previous = list(range(len(hyp) + 1))
    for i, r in enumerate(ref, start=1):
        current = [i]
        for j, h in enumerate(hyp, start=1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (r != h)))
        previous = current
    return previous[-1]


def error_rate(reference: str, hypothesis: str, language: Language) -> float:
    """WER (en, de) or CER (zh) of ``hypothesis`` against ``reference``, after :func:`normalize`."""
    ref = normalize(reference, language)
    hyp = normalize(hypothesis, language)
    if not ref:
        return 0.0 if not hyp else 1.0
    return edit_distance(ref, hyp) / len(ref)
