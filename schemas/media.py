"""Transcripts and key frames."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from schemas.base import Frozen, Language


class Segment(Frozen):
    """A stretch of speech with its times in seconds."""

    start: float = Field(ge=0)
    end: float = Field(ge=0)
    text: str


class Transcript(Frozen):
    """What was said, in which language, with segment times."""

    language: Language
    segments: tuple[Segment, ...]
    model: str = ""

    @property
    def text(self) -> str:
        return " ".join(s.text.strip() for s in self.segments if s.text.strip())


class KeyFrame(Frozen):
    """A frame chosen to stand for a step; ``png`` holds the image when it travels."""

    index: int = Field(ge=0)
    time_s: float = Field(ge=0)
    source: Literal["auto", "narration", "manual"]
    score: float = 0.0
    png: bytes | None = None
