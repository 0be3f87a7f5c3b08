"""Object recognition results: numbered masks matched to object names."""

from __future__ import annotations

from typing import Literal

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


EditKind = Literal["add", "merge", "split"]


class DetectionEdit(Frozen):
    """A reviewer's fix of the detection itself: add a missed part at a pixel, merge masks, split one."""

    kind: EditKind
    masks: tuple[int, ...] = Field(default=(), description="the masks merged (≥ 2) or split (1); none for add")
    point: tuple[int, int] | None = Field(default=None, description="(x, y) pixel of the annotated image, for add")
    name: str | None = Field(default=None, description="the part the new or merged mask shows, when named")

    @model_validator(mode="after")
    def _shape(self) -> DetectionEdit:
        if self.kind == "add" and (self.point is None or self.masks):
            raise ValueError("an add edit names a point (x, y) and no mask")
        if self.kind == "merge" and (len(set(self.masks)) < 2 or self.point is not None):
            raise ValueError(f"a merge edit names two or more different masks, got {list(self.masks)}")
        if self.kind == "split" and (len(self.masks) != 1 or self.point is not None):
            raise ValueError(f"a split edit names exactly one mask, got {list(self.masks)}")
        return self

    def __str__(self) -> str:
        name = f"={self.name}" if self.name else ""
        if self.kind == "add":
            assert self.point is not None
            return f"{self.name or 'part'} @ {self.point[0]},{self.point[1]}"
        if self.kind == "merge":
            return "+".join(str(m) for m in self.masks) + name
        return f"split {self.masks[0]}"
