"""Visual evidence from the key frames: which part moved, and where it ended, at what time.

The offline interpreter uses it to fill what the narration leaves vague ("put this one there"):
a movement that overlaps a step's sentences in time adds weight to its part and target. The
perception stage (or a person) produces it; the interpreter never requires it.
"""

from __future__ import annotations

from pydantic import Field

from schemas import Frozen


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


PART_WEIGHT = 2.5
NOT_SEEN = 6.0
"""Penalty for a part the video shows never moving: a bare fragment plus a verb ("…wheel, now it's in")
should not become a step for a part that stayed where it was; a clearly named step still outweighs it."""
TARGET_WEIGHT = 1.5
