"""The words narrators use for a scene's kinds of things, per language (read by the offline planner).

Objects are named by their aliases; these words say what the words *in* the aliases mean, so a
narrator may use a synonym no alias lists ("the cog" for ``large gear``): a *noun* names a kind of
object (``gear``: gear, cog, Zahnrad, 齿轮), a *modifier* tells objects of one kind apart (``cover``:
cover, lid, Deckel, 盖), and *other* nouns name things that are neither a part nor a place to put one
(teeth, hole). A word listed under a noun and a modifier means both ("lid": a plate, the cover one).
"""

from __future__ import annotations

from pydantic import Field, field_validator

from schemas.base import Frozen, Language

WordsByLanguage = dict[Language, tuple[str, ...]]


def _check_lists(value: dict[str, WordsByLanguage]) -> dict[str, WordsByLanguage]:
    for name, by_language in value.items():
        if not name or not name.replace("_", "").isalnum() or not name[0].isalpha() or name != name.lower():
            raise ValueError(f"word class {name!r}: use a lower-case name of letters, digits and '_' (e.g. gear)")
        for language, words in by_language.items():
            empty = [w for w in words if not w.strip()]
            if empty or not words:
                raise ValueError(f"word class {name!r}, language {language!r}: give at least one non-empty word")
    return value


class SceneWords(Frozen):
    """Nouns, modifiers and other nouns of one scene, each a list of words or phrases per language."""

    nouns: dict[str, WordsByLanguage] = Field(
        default_factory=dict, description="kind of object → words naming it, per language"
    )
    modifiers: dict[str, WordsByLanguage] = Field(
        default_factory=dict, description="modifier → words saying it (cover: cover, lid), per language"
    )
    other: WordsByLanguage = Field(
        default_factory=dict, description="nouns that name no object of the scene (teeth, hole), per language"
    )

    _nouns = field_validator("nouns")(_check_lists)
    _modifiers = field_validator("modifiers")(_check_lists)
