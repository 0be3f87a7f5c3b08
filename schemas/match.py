"""Object recognition results: numbered masks matched to object names."""

from __future__ import annotations

from pydantic import Field, model_validator

from schemas.base import Frozen


class MaskMatch(Frozen):
    """One pair: the numbered mask and the object name it shows."""

    mask: int = Field(ge=0)
    name: str
    score: float | None = Field(default=None, ge=0, le=1, description="matcher confidence in [0, 1], when it has one")
    position: tuple[float, float, float] | None = Field(
        default=None, description="world position (m) of the mask's points, when depth gave one"
    )


class MatchResult(Frozen):
    """A complete assignment of masks to object names."""

    pairs: tuple[MaskMatch, ...]
    matcher: str
    round: int = Field(default=0, ge=0)

    @model_validator(mode="after")
    def _one_to_one(self) -> MatchResult:
        masks = [p.mask for p in self.pairs]
        names = [p.name for p in self.pairs]
        if len(set(masks)) != len(masks):
            raise ValueError(f"a mask is matched twice: {sorted(masks)}")
        if len(set(names)) != len(names):
            raise ValueError(f"a name is matched to two masks: {sorted(names)}")
        return self

    def as_dict(self) -> dict[int, str]:
        return {p.mask: p.name for p in self.pairs}


class MatchOutcome(Frozen):
    """What the match stage hands on: the assignment, and what a reviewer is shown."""

    result: MatchResult
    annotated_png: bytes
    summary_markdown: str
