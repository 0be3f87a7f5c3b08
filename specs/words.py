"""Checks of the words specs give the offline planner: the scene's nouns and each skill's verbs.

A word under two nouns, or a verb under two skills, would make the planner guess which one a narrator
meant; the spec must say it once.
"""

from __future__ import annotations

from schemas import Domain, Scene

Problem = tuple[tuple[str | int, ...], str]


def _norm(word: str) -> str:
    return " ".join(word.casefold().replace("-", " ").split())


Entry = tuple[tuple[str | int, ...], str, str, str]
"""(where in the spec, language, word, what it names)."""


def _listed_twice(entries: list[Entry], say: str) -> list[Problem]:
    """A problem for each entry whose word (per language) an earlier entry gave to something else; ``say``
    is formatted with word, language, first and second."""
    seen: dict[tuple[str, str], str] = {}
    out: list[Problem] = []
    for loc, language, word, owner in entries:
        first = seen.setdefault((language, _norm(word)), owner)
        if first != owner:
            out.append((loc, say.format(word=word, language=language, first=first, second=owner)))
    return out


def check_words(scene: Scene) -> list[Problem]:
    """No word (per language) names two kinds of thing of the scene."""
    entries: list[Entry] = [
        (("words", "nouns", kind, language, wi), language, word, kind)
        for kind, by_language in scene.words.nouns.items()
        for language, words in by_language.items()
        for wi, word in enumerate(words)
    ]
    return _listed_twice(entries, "{word!r} ({language}) names two kinds, {first!r} and {second!r}: list it under one")


def check_verbs(domain: Domain) -> list[Problem]:
    """No verb (per language) asks for two skills of the domain."""
    entries: list[Entry] = [
        (("skills", si, "verbs", language, vi), language, verb, skill.name)
        for si, skill in enumerate(domain.skills)
        for language, verbs in skill.verbs.items()
        for vi, verb in enumerate(verbs)
    ]
    return _listed_twice(
        entries, "verb {word!r} ({language}) asks for two skills, {first!r} and {second!r}: list it under one"
    )
