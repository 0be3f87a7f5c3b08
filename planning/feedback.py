"""A reviewer's feedback as the offline refiner reads it: its own language, and what it did not understand.

A reviewer may answer in English, German or Chinese whatever the video's language, so the language is read
from the feedback itself: each language's lexicon tokenises it, and the language whose lexicon knows most of
its letters exactly (no fuzzy matches, digits count for none) wins; a tie keeps the video's language. Mixed or
terse feedback is tried in the other languages too when the best one finds no edit in it.

Feedback nothing can be applied from raises :class:`FeedbackNotUnderstood` (a :class:`PlanningError`): its
message names the words no lexicon knew and gives examples in the reviewer's language, for the next round.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from planning.errors import PlanningError
from planning.text import tokenize
from planning.vocabulary import Vocabulary
from planning.wording import describe
from schemas import LANGUAGES, Domain, Language, Scene, Subtask

_EXAMPLES: dict[Language, tuple[str, ...]] = {
    "en": (
        "swap steps 1 and 2",
        "step 2 should be: {a}",
        "drop the last step",
        "after step 1, add: {b}",
        "move step 2 before step 1",
        "looks good",
    ),
    "de": (
        "tausche Schritt 1 und 2",
        "Schritt 2 sollte sein: {a}",
        "lösche den letzten Schritt",
        "am Ende fehlt: {b}",
        "Schritt 2 vor Schritt 1",
        "passt",
    ),
    "zh": (
        "交换第一步和第二步",
        "第二步应该是：{a}",
        "删除最后一步",
        "在最后加上：{b}",
        "把第二步移到第一步前面",
        "可以",
    ),
}


def examples(scene: Scene, domain: Domain) -> dict[Language, tuple[str, ...]]:
    """Feedback the offline refiner understands, per language, about this scene's own parts (shown when a
    review comes back): the first two subtasks its constraints allow, in the domain's and scene's words."""
    from planning.grounding import build  # the scene's feasible (skill, part, target) triples, computed once there

    skills = [sk.name for sk in domain.skills]
    ids = [o.id for o in scene.objects]
    triples = sorted(
        build(scene, domain).feasible, key=lambda t: (skills.index(t[0]), ids.index(t[1]), ids.index(t[2]))
    )
    allowed = [Subtask(skill=sk, part=part, target=target) for sk, part, target in triples]
    if not allowed:
        return {lang: tuple(e for e in rows if "{" not in e) for lang, rows in _EXAMPLES.items()}
    a, b = allowed[0], allowed[1] if len(allowed) > 1 else allowed[0]
    return {
        lang: tuple(e.format(a=describe(a, lang, scene, domain), b=describe(b, lang, scene, domain)) for e in rows)
        for lang, rows in _EXAMPLES.items()
    }


LANGUAGE_NAMES: dict[Language, str] = {"en": "English", "de": "German", "zh": "Chinese"}


class FeedbackNotUnderstood(PlanningError):
    """A reviewer's feedback asks for nothing the refiner can apply; the message says what was not understood."""

    def __init__(self, message: str, *, language: Language, unknown: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.language = language
        self.unknown = tuple(unknown)


def known_share(text: str, language: Language, vocab: Vocabulary) -> float:
    """The share of ``text``'s letters that ``language``'s lexicon knows exactly (0 … 1)."""
    tokens = [t for t in tokenize(text, language, vocab) if not t.punct]
    letters = sum(len(t.text) for t in tokens if not t.text.isdigit())
    if not letters:
        return 0.0
    known = sum(len(t.text) for t in tokens if t.tags and not t.fuzzy and not t.text.isdigit())
    return known / letters


def languages_by_fit(text: str, vocab: Vocabulary, default: Language = "en") -> tuple[Language, ...]:
    """Every language, the one ``text`` is most likely written in first (ties: ``default`` first)."""
    order = (default, *(lang for lang in LANGUAGES if lang != default))
    shares = {lang: known_share(text, lang, vocab) for lang in order}
    return tuple(sorted(order, key=lambda lang: -shares[lang]))  # stable: ties keep ``order``


def detect_language(text: str, vocab: Vocabulary, default: Language = "en") -> Language:
    """The language ``text`` is written in, as far as the lexicons tell (``default`` when none knows it)."""
    return languages_by_fit(text, vocab, default)[0]


def unknown_words(text: str, language: Language, vocab: Vocabulary) -> list[str]:
    """The words of ``text`` that ``language``'s lexicon does not know (not even fuzzily), in order, once each."""
    out: list[str] = []
    for tok in tokenize(text, language, vocab):
        if not tok.punct and not tok.tags and not tok.text.isdigit() and tok.text not in out:
            out.append(tok.text)
    return out


def not_understood(
    feedback: str,
    language: Language,
    vocab: Vocabulary,
    shown_by_language: Mapping[Language, Sequence[str]],
    *,
    unparsed: Sequence[str] = (),
) -> FeedbackNotUnderstood:
    """The error for feedback nothing could be applied from: what was not understood, and examples."""
    unknown = unknown_words(feedback, language, vocab)
    said = f"words not understood: {', '.join(unknown[:12])}; " if unknown else ""
    parts = f"sentences with no edit: {' | '.join(repr(s) for s in unparsed[:5])}; " if unparsed else ""
    shown = list(shown_by_language[language])
    if known_share(feedback, language, vocab) == 0:  # no lexicon knew a word: the reviewer's language is a guess
        shown += [shown_by_language[other][0] for other in LANGUAGES if other != language]
    examples = "; ".join(f'"{e}"' for e in shown)
    return FeedbackNotUnderstood(
        f"cannot apply the feedback {feedback!r} (read as {LANGUAGE_NAMES[language]}): {said}{parts}"
        f"name a step and what it should be, or say drop/swap/add a step, e.g. {examples}",
        language=language,
        unknown=unknown,
    )


__all__ = [
    "FeedbackNotUnderstood",
    "detect_language",
    "examples",
    "known_share",
    "languages_by_fit",
    "not_understood",
    "unknown_words",
]
