"""A mention: one noun phrase of the narration as the lexicon reads it (shared by events and grounding)."""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class Relation:
    """Where a mention lies relative to another thing: ``kind`` is ``next`` (beside), ``far`` (the
    farthest from it), ``l`` / ``r`` (the nearest one to that side) or ``between``; ``landmark`` is the
    phrase it is measured from (None for "between the other two")."""

    kind: str
    landmark: Mention | None = None
    pronoun: bool = False
    """The landmark was a pronoun ("next to it", "它旁边"): the parser puts in the part it stands for."""


@dataclass(frozen=True)
class Mention:
    """A noun phrase of the narration: its head category, modifiers (each a set of alternatives),
    the words no entry knew, and a spatial relation to another phrase ("the shaft next to the big gear")."""

    head: str | None = None
    feats: tuple[frozenset[str], ...] = ()
    words: tuple[str, ...] = ()
    text: str = ""
    side: bool = False
    fuzzy: bool = False
    rel: Relation | None = None
    one: bool = False
    """The phrase's noun was "one" / "那根" (a thing of a kind said before, or about to be said)."""

    @property
    def empty(self) -> bool:
        return self.head is None and not self.feats and not self.words and self.rel is None

    def with_head(self, head: str | None) -> Mention:
        return replace(self, head=head)

    def merged(self, other: Mention) -> Mention:
        """This mention with another one's modifiers added ("the shaft" + "on the left side")."""
        return Mention(
            self.head or other.head,
            self.feats + other.feats,
            self.words + other.words,
            f"{self.text} {other.text}".strip(),
            self.side,
            self.fuzzy or other.fuzzy,
            self.rel or other.rel,
            self.one and other.one,
        )
