"""Ground facts and the world state ω = (P, R)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from pydantic import Field, field_validator, model_validator

from schemas.base import Frozen


class Fact(Frozen):
    """A ground atom such as ``is_inserted_to(gear1, shaft1)``."""

    predicate: str = Field(min_length=1)
    args: tuple[str, ...] = ()

    @model_validator(mode="before")
    @classmethod
    def _from_text(cls, value: Any) -> Any:
        # Specs write facts as "name(a, b)"; accept that form everywhere.
        if isinstance(value, str):
            return _split(value)
        return value

    def __str__(self) -> str:
        return f"{self.predicate}({', '.join(self.args)})"

    @classmethod
    def parse(cls, text: str) -> Fact:
        """Parse ``name(a, b)`` (or a bare ``name``) into a fact."""
        return cls.model_validate(text)


def _split(text: str) -> dict[str, Any]:
    text = text.strip()
    if "(" not in text:
        return {"predicate": text}
    if not text.endswith(")"):
        raise ValueError(f"fact {text!r} must look like name(arg, ...)")
    name, _, rest = text.partition("(")
    args = tuple(a.strip() for a in rest[:-1].split(",") if a.strip())
    return {"predicate": name.strip(), "args": args}


class WorldState(Frozen):
    """ω: the unary predicates and relations that hold now, as a sorted set of ground facts.

    Static constraints (``can_insert_to`` …) live in the scene, not here.
    """

    facts: tuple[Fact, ...] = ()

    @field_validator("facts")
    @classmethod
    def _sorted_unique(cls, facts: tuple[Fact, ...]) -> tuple[Fact, ...]:
        return tuple(sorted(set(facts), key=lambda f: (f.predicate, f.args)))

    def holds(self, fact: Fact) -> bool:
        """True when ``fact`` is in ω."""
        return fact in self._set()

    def _set(self) -> frozenset[Fact]:
        return frozenset(self.facts)

    def apply(self, add: Iterable[Fact] = (), delete: Iterable[Fact] = ()) -> WorldState:
        """A new state with ``delete`` removed, then ``add`` added (STRIPS order)."""
        kept = self._set() - frozenset(delete)
        return WorldState(facts=tuple(kept | frozenset(add)))

    def with_predicate(self, predicate: str) -> tuple[Fact, ...]:
        """All facts of one predicate, in sorted order."""
        return tuple(f for f in self.facts if f.predicate == predicate)
