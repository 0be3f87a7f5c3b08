"""The offline planner's vocabulary for one scene: the language's structure, the scene's words, the domain's verbs.

:mod:`planning.lexicon` holds what every assembly shares (sizes, places, order words, the verbs put,
take, check, turn …); the scene spec's ``words`` name its kinds of things and their modifiers
(``gear``: cog, Zahnrad, 齿轮; ``cover``: lid, Deckel), and each domain skill lists its own verbs.
:func:`vocabulary` joins the three into one frozen value per scene and domain; the tokenizer reads
only it, so a second assembly is understood from its specs alone.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TypeVar, cast

from planning.lexicon import LEXICON, Tag
from schemas import LANGUAGES, Domain, Language, Scene

Row = tuple[str, Tag]
Key = tuple[str, ...] | str
"""A table key: a word sequence (English, German) or a character string (Chinese)."""
T = TypeVar("T")


def fold(text: str) -> str:
    """Lower case, umlauts and accents folded (ä → a, ß → ss), apostrophes and hyphens to spaces."""
    text = text.casefold().replace("ß", "ss")
    text = re.sub(r"…+|\.{3,}", ",", text)  # an ellipsis is a pause ("the middle … I mean the right"), no sentence end
    text = re.sub(r"\s[-–]\s|--|–|—", " — ", text)
    text = text.replace("’", " ").replace("'", " ").replace("-", " ").replace("_", " ")
    decomposed = unicodedata.normalize("NFKD", text)
    return "".join(c for c in decomposed if not unicodedata.combining(c))


@dataclass(frozen=True, eq=False)
class Vocabulary:
    """Phrase tables per language. Built once per scene and domain (:func:`vocabulary`); compare by identity."""

    rows: tuple[tuple[Language, tuple[Row, ...]], ...] = field(repr=False)
    _tables: dict[Language, dict[Key, tuple[Tag, ...]]] = field(default_factory=dict, repr=False)
    _memo: dict[tuple[str, str], object] = field(default_factory=dict, repr=False)

    def memo(self, key: tuple[str, str], build: Callable[[], T]) -> T:
        """What ``build`` returns, built once per vocabulary (indexes the tokenizer derives from the tables)."""
        if key not in self._memo:
            self._memo[key] = build()
        return cast(T, self._memo[key])

    def table(self, language: Language) -> dict[Key, tuple[Tag, ...]]:
        """Every phrase of ``language`` with its tags (structure rows first, then the specs')."""
        if language not in self._tables:
            table: dict[Key, tuple[Tag, ...]] = {}
            for phrases, tag in dict(self.rows)[language]:
                for phrase in phrases.split("|"):
                    key: Key = phrase if language == "zh" else tuple(fold(phrase).split())
                    if key and tag not in table.get(key, ()):
                        table[key] = (*table.get(key, ()), tag)
            self._tables[language] = table
        return self._tables[language]

    def heads(self, language: Language) -> frozenset[str]:
        """The single words (Chinese: characters) that name a kind of thing of the scene."""
        return frozenset(
            k if isinstance(k, str) else k[0]
            for k, tags in self.table(language).items()
            if (isinstance(k, str) or len(k) == 1) and any(t.kind == "head" and t.value != "one" for t in tags)
        )


def vocabulary(scene: Scene, domain: Domain) -> Vocabulary:
    """The vocabulary of one scene and domain (cached on their words: equal specs share one)."""
    return _compiled(tuple((lang, (*LEXICON[lang], *spec_rows(scene, domain, lang))) for lang in LANGUAGES))


@lru_cache(maxsize=16)
def _compiled(rows: tuple[tuple[Language, tuple[Row, ...]], ...]) -> Vocabulary:
    return Vocabulary(rows)


def spec_rows(scene: Scene, domain: Domain, language: Language) -> tuple[Row, ...]:
    """The rows the specs add in ``language``: nouns (with the modifiers a noun also says), bare modifiers,
    other nouns, and each skill's verbs."""
    words = scene.words
    modifiers_of: dict[str, set[str]] = {}
    for name, by_language in words.modifiers.items():
        for word in by_language.get(language, ()):
            modifiers_of.setdefault(_key(word, language), set()).add(f"mod:{name}")
    rows: list[Row] = []
    nouns: set[str] = set()
    for kind, by_language in words.nouns.items():
        for word in by_language.get(language, ()):
            key = _key(word, language)
            nouns.add(key)
            rows.append((key, Tag("head", kind, frozenset(modifiers_of.get(key, ())))))
    for key, feats in modifiers_of.items():
        if key not in nouns:
            rows.append((key, Tag("feat", "", frozenset(feats))))
    rows += [(_key(w, language), Tag("noise")) for w in words.other.get(language, ())]
    for skill in domain.skills:
        rows += [(_key(w, language), Tag("verb", skill.name)) for w in skill.verbs.get(language, ())]
    return tuple(rows)


def _key(word: str, language: Language) -> str:
    """A spec word as a table phrase: folded, words joined by single spaces (Chinese as written)."""
    return word.strip() if language == "zh" else " ".join(fold(word).split())
