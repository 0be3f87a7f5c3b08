"""Visual evidence from the key frames: which part moved, and where it came to rest, at what time.

The evidence stage (or a person) produces it; the planner may use it and never requires it.
"""

from __future__ import annotations

from pydantic import Field

from schemas.base import Frozen


class Movement(Frozen):
    """One observed manipulation: ``part`` moved between ``start_s`` and ``end_s`` and came to rest at
    ``target`` (None when it could not be told)."""

    start_s: float = Field(ge=0)
    end_s: float = Field(ge=0)
    part: str
    target: str | None = None
    confidence: float = Field(default=1.0, ge=0, le=1)


class VisualEvidence(Frozen):
    """All movements seen in a demonstration, in time order."""

    movements: tuple[Movement, ...] = ()
    source: str = ""

    def moved_parts(self) -> frozenset[str]:
        """Every part seen moving at least once."""
        return frozenset(m.part for m in self.movements)

    def near(self, start_s: float, end_s: float, slack_s: float = 2.0) -> tuple[Movement, ...]:
        """Movements that overlap ``[start_s - slack, end_s + slack]``, closest first."""
        lo, hi = start_s - slack_s, end_s + slack_s
        hits = [m for m in self.movements if m.end_s >= lo and m.start_s <= hi]
        centre = (start_s + end_s) / 2
        return tuple(sorted(hits, key=lambda m: abs((m.start_s + m.end_s) / 2 - centre)))
