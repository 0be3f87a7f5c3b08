"""A reviewer's feedback as the offline refiner reads it: its own language, and what it did not understand.

A reviewer may answer in English, German or Chinese whatever the video's language, so the language is read
from the feedback itself: each language's lexicon tokenises it, and the language whose lexicon knows most of
its letters exactly (no fuzzy matches, digits count for none) wins; a tie keeps the video's language. Mixed or
terse feedback is tried in the other languages too when the best one finds no edit in it.

Feedback nothing can be applied from raises :class:`FeedbackNotUnderstood` (a :class:`PlanningError`): its
message names the words no lexicon knew and gives examples in the reviewer's language, for the next round.
"""

from __future__ import annotations

from collections.abc import Sequence

from planning.errors import PlanningError
from planning.text import tokenize
from schemas import LANGUAGES, Language

EXAMPLES: dict[Language, tuple[str, ...]] = {
    "en": (
        "swap steps 1 and 2",
        "the second step is the small gear onto the right shaft",
        "drop the last step",
        "after step 1, add: insert the double gear onto the middle shaft",
        "looks good",
    ),
    "de": (
        "tausche Schritt 1 und 2",
        "Schritt 2: kleines Zahnrad auf die rechte Welle",
        "lösche den letzten Schritt",
        "am Ende fehlt: die Abdeckplatte auf die Grundplatte",
        "passt",
    ),
    "zh": ("交换第一步和第二步", "第二步是小齿轮装到右轴上", "删除最后一步", "在最后加上盖板放到底板上", "可以"),
}
"""Feedback the offline refiner understands, per language (shown when a review comes back)."""

LANGUAGE_NAMES: dict[Language, str] = {"en": "English", "de": "German", "zh": "Chinese"}


class FeedbackNotUnderstood(PlanningError):
    """A reviewer's feedback asks for nothing the refiner can apply; the message says what was not understood."""

    def __init__(self, message: str, *, language: Language, unknown: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.language = language
        self.unknown = tuple(unknown)


def known_share(text: str, language: Language) -> float:
    """The share of ``text``'s letters that ``language``'s lexicon knows exactly (0 … 1)."""
    tokens = [t for t in tokenize(text, language) if not t.punct]
    letters = sum(len(t.text) for t in tokens if not t.text.isdigit())
    if not letters:
        return 0.0
    known = sum(len(t.text) for t in tokens if t.tags and not t.fuzzy and not t.text.isdigit())
    return known / letters


def languages_by_fit(text: str, default: Language = "en") -> tuple[Language, ...]:
    """Every language, the one ``text`` is most likely written in first (ties: ``default`` first)."""
    order = (default, *(lang for lang in LANGUAGES if lang != default))
    shares = {lang: known_share(text, lang) for lang in order}
    return tuple(sorted(order, key=lambda lang: -shares[lang]))  # stable: ties keep ``order``


def detect_language(text: str, default: Language = "en") -> Language:
    """The language ``text`` is written in, as far as the lexicons tell (``default`` when none knows it)."""
    return languages_by_fit(text, default)[0]


def unknown_words(text: str, language: Language) -> list[str]:
    """The words of ``text`` that ``language``'s lexicon does not know (not even fuzzily), in order, once each."""
    out: list[str] = []
    for tok in tokenize(text, language):
        if not tok.punct and not tok.tags and not tok.text.isdigit() and tok.text not in out:
            out.append(tok.text)
    return out


def not_understood(feedback: str, language: Language, *, unparsed: Sequence[str] = ()) -> FeedbackNotUnderstood:
    """The error for feedback nothing could be applied from: what was not understood, and examples."""
    unknown = unknown_words(feedback, language)
    said = f"words not understood: {', '.join(unknown[:12])}; " if unknown else ""
    parts = f"sentences with no edit: {' | '.join(repr(s) for s in unparsed[:5])}; " if unparsed else ""
    shown = list(EXAMPLES[language])
    if known_share(feedback, language) == 0:  # no lexicon knew a word: the reviewer's language is a guess
        shown += [EXAMPLES[other][0] for other in LANGUAGES if other != language]
    examples = "; ".join(f'"{e}"' for e in shown)
    return FeedbackNotUnderstood(
        f"cannot apply the feedback {feedback!r} (read as {LANGUAGE_NAMES[language]}): {said}{parts}"
        f"name a step and what it should be, or say drop/swap/add a step, e.g. {examples}",
        language=language,
        unknown=unknown,
    )


__all__ = [
    "EXAMPLES",
    "FeedbackNotUnderstood",
    "detect_language",
    "known_share",
    "languages_by_fit",
    "not_understood",
    "unknown_words",
]
