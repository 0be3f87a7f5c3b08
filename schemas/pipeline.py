"""Pipeline specs: which stages run, which backend each uses, where a person reviews."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from schemas.base import Frozen
from schemas.execution import RobotSpec

ReviewPolicy = Literal["auto", "ui", "none"]
StageName = Literal["decode", "transcribe", "keyframes", "interpret", "synthesize", "match", "execute"]


MATCH_FALLBACKS = ("learned", "descriptor")
"""Matchers that need no model: what a match stage may fall back to when its VLM cannot see images."""


class StageSpec(Frozen):
    """One stage of a pipeline."""

    name: StageName
    backend: str = Field(
        default="offline", description="offline, or a litellm model name (or local:PATH.gguf) for model stages"
    )
    api_base: str | None = Field(default=None, description="where an OpenAI-compatible server answers the backend")
    attempts: int = Field(
        default=3, ge=1, le=10, description="answers a model gets per call (the first plus retries with the problems)"
    )
    review: ReviewPolicy = "none"
    options: dict[str, str | int | float | bool] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _match_options(self) -> StageSpec:
        self.fallback()
        return self

    def fallback(self) -> str | None:
        """The matcher a match stage falls back to when its VLM cannot see images (option ``fallback``:
        one of :data:`MATCH_FALLBACKS`); None: that is an error."""
        value = self.options.get("fallback")
        if self.name != "match" or value is None:
            return None
        if value not in MATCH_FALLBACKS:
            raise ValueError(f"match option fallback: {value!r} is no offline matcher; valid: {list(MATCH_FALLBACKS)}")
        return str(value)

    @model_validator(mode="after")
    def _robot_options(self) -> StageSpec:
        if self.name == "execute":
            from pydantic import ValidationError

            try:
                self.robot()
            except ValidationError as exc:
                problems = "; ".join(f"{e['loc'][0]}: {e['msg']}" for e in exc.errors())
                raise ValueError(
                    f"execute options robot/host/simulated/control_port: {problems} (robot: mujoco or franka)"
                ) from None
        return self

    def robot(self) -> RobotSpec:
        """The robot an execute stage names (options ``robot``: mujoco or franka, ``host``, ``simulated``,
        ``control_port``); the simulated Panda when it names none."""
        fields = {"robot": "kind", "host": "host", "simulated": "simulated", "control_port": "control_port"}
        return RobotSpec.model_validate({f: self.options[k] for k, f in fields.items() if k in self.options})


class PipelineSpec(Frozen):
    """A pipeline: stages in order plus the scene/domain they work on."""

    name: str
    domain: str = "gearset"
    scene: str = "gearset"
    stages: tuple[StageSpec, ...] = Field(min_length=1)
    review_timeout_s: float = Field(default=3600, gt=0)
    review_rounds: int = Field(
        default=3,
        ge=1,
        le=20,
        description="how many times one review point may be shown: the first draft, then each correction "
        "(or a request to rephrase feedback that could not be applied)",
    )

    def stage(self, name: str) -> StageSpec:
        """The stage called ``name``; KeyError lists the stages of this pipeline."""
        for s in self.stages:
            if s.name == name:
                return s
        raise KeyError(f"pipeline {self.name!r} has no stage {name!r}; it has {[s.name for s in self.stages]}")


class DisturbanceSpec(Frozen):
    """A disturbance the external disturber applies (``specs/disturbances/*.yaml``).

    I: move the part of the current action while the robot approaches it;
    II: move a part not yet used; III: pull a previously inserted part off its shaft.
    """

    name: str
    type: Literal["I", "II", "III"]
    trigger: Literal["approach", "stage_start", "after_insert"] = "approach"
    stage: int | None = Field(default=None, description="stage index that triggers it; None = chosen by seed")
    displacement_m: tuple[float, float] = Field(default=(0.05, 0.12), description="range of the push distance")
    description: str = ""
