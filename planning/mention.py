"""A mention: one noun phrase of the narration as the lexicon reads it (shared by events and grounding)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mention:
    """A noun phrase of the narration: its head category, modifiers (each a set of alternatives)
    and the words no entry knew."""

    head: str | None = None
    feats: tuple[frozenset[str], ...] = ()
    words: tuple[str, ...] = ()
    text: str = ""
    side: bool = False
    fuzzy: bool = False

    @property
    def empty(self) -> bool:
        return self.head is None and not self.feats and not self.words

    def with_head(self, head: str | None) -> Mention:
        return Mention(head, self.feats, self.words, self.text, self.side, self.fuzzy)

    def merged(self, other: Mention) -> Mention:
        """This mention with another one's modifiers added ("the shaft" + "on the left side")."""
        return Mention(
            self.head or other.head,
            self.feats + other.feats,
            self.words + other.words,
            f"{self.text} {other.text}".strip(),
            self.side,
            self.fuzzy or other.fuzzy,
        )
