"""Checks of the words specs give the offline planner: the scene's nouns and each skill's verbs.

A word under two nouns, or a verb under two skills, would make the planner guess which one a narrator
meant; the spec must say it once.
"""

from __future__ import annotations

from schemas import Domain, Scene

Problem = tuple[tuple[str | int, ...], str]


def _norm(word: str) -> str:
    return " ".join(word.casefold().replace("-", " ").split())


def check_words(scene: Scene) -> list[Problem]:
    """No word (per language) names two kinds of thing of the scene."""
    problems: list[Problem] = []
    seen: dict[tuple[str, str], str] = {}
    for kind, by_language in scene.words.nouns.items():
        for language, words in by_language.items():
            for wi, word in enumerate(words):
                other = seen.setdefault((language, _norm(word)), kind)
                if other != kind:
                    problems.append(
                        (
                            ("words", "nouns", kind, language, wi),
                            f"{word!r} ({language}) names two kinds, {other!r} and {kind!r}: list it under one",
                        )
                    )
    return problems


def check_verbs(domain: Domain) -> list[Problem]:
    """No verb (per language) asks for two skills of the domain."""
    problems: list[Problem] = []
    seen: dict[tuple[str, str], str] = {}
    for si, skill in enumerate(domain.skills):
        for language, verbs in skill.verbs.items():
            for vi, verb in enumerate(verbs):
                other = seen.setdefault((language, _norm(verb)), skill.name)
                if other != skill.name:
                    problems.append(
                        (
                            ("skills", si, "verbs", language, vi),
                            f"verb {verb!r} ({language}) asks for two skills, {other!r} and {skill.name!r}: "
                            "list it under one",
                        )
                    )
    return problems
