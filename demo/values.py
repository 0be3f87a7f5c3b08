"""Values of the demonstration-video renderer: narrations, the ground-truth sidecar, its error root."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from schemas.base import Frozen, Language
from schemas.errors import ExitCode, Video2BTError
from schemas.task import Subtask

DEMO_SKILLS: tuple[str, ...] = ("insert", "engage", "place")
"""Skills a demonstration shows (the narrations' ``steps[].skill``)."""


class DemoError(Video2BTError):
    """A demonstration cannot be rendered: bad narration, missing audio, unknown step or part."""

    exit_code = ExitCode.DEMO


class Sentence(Frozen):
    """One narration sentence with its speech onset/offset (s) and the 0-based step it describes."""

    text: str
    start_s: float = Field(ge=0)
    end_s: float = Field(ge=0)
    step: int | None = Field(default=None, ge=0)

    @model_validator(mode="after")
    def _ordered(self) -> Sentence:
        if self.end_s < self.start_s:
            raise ValueError(f"sentence ends ({self.end_s}) before it starts ({self.start_s}): {self.text!r}")
        return self


class Narration(Frozen):
    """Spoken narration with exact ground truth; ``audio`` is mono float32 in [-1, 1] at ``sample_rate``."""

    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)

    id: str
    language: Language
    steps: tuple[Subtask, ...] = Field(min_length=1)
    sentences: tuple[Sentence, ...] = Field(min_length=1)
    sample_rate: int = Field(gt=0)
    audio: np.ndarray = Field(repr=False)
    style: str = ""
    tts_engine: str = ""

    @property
    def duration_s(self) -> float:
        """Length of the audio in seconds."""
        return float(len(self.audio)) / self.sample_rate

    @model_validator(mode="after")
    def _consistent(self) -> Narration:
        if self.audio.ndim != 1 or self.audio.dtype != np.float32:
            raise ValueError(f"audio must be mono float32, got shape {self.audio.shape} dtype {self.audio.dtype}")
        for s in self.sentences:
            if s.step is not None and s.step >= len(self.steps):
                raise ValueError(f"sentence {s.text!r} names step {s.step}; valid: 0..{len(self.steps) - 1} or null")
        return self


class StepTiming(Frozen):
    """When a step happens in the video: the hand reaches out at ``start_s``; the part is still from ``settled_s``."""

    step: int = Field(ge=0)
    start_s: float = Field(ge=0)
    settled_s: float = Field(ge=0)


class DemoTruth(Frozen):
    """The ground-truth sidecar written next to a demonstration MP4 (``<stem>.json``).

    It is what the video shows; the planning stage must work from the video alone and uses this
    only to score itself.
    """

    format: Literal["video2bt-demo/1"] = "video2bt-demo/1"
    id: str
    language: Language
    video: str = Field(description="MP4 file name, relative to the sidecar")
    duration_s: float = Field(gt=0)
    fps: int = Field(gt=0)
    width: int = Field(gt=0)
    height: int = Field(gt=0)
    camera: str
    source: str = Field(description="narration YAML path, or 'piper' for synthesized speech")
    tts_engine: str = ""
    steps: tuple[Subtask, ...]
    sentences: tuple[Sentence, ...]
    step_timings: tuple[StepTiming, ...]
