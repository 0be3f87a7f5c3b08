"""Execution reports: TS, CR, DRR and the event trace."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from schemas.base import Frozen
from schemas.match import MatchResult

EventKind = Literal["tick", "status", "disturbance", "recovery", "replan", "rollback", "stage", "failure", "info"]


class ExecutionEvent(Frozen):
    """One thing that happened during a run, at a simulated time."""

    t: float = Field(ge=0, description="simulated seconds")
    tick: int = Field(ge=0)
    kind: EventKind
    detail: str = ""
    stage: int | None = None


class ExecutionReport(Frozen):
    """The outcome of running a BT plan on the simulated robot."""

    success: bool
    subtasks: int = Field(ge=0)
    completed: int = Field(ge=0)
    disturbances: int = Field(ge=0)
    recovered: int = Field(ge=0)
    reason: str = ""
    sim_time_s: float = Field(ge=0)
    wall_time_s: float = Field(ge=0)
    ticks: int = Field(ge=0)
    seed: int = 0
    disturbance: str = "none"
    recovery: bool = True
    events: tuple[ExecutionEvent, ...] = ()
    video: str | None = None
    match: MatchResult | None = Field(
        default=None, description="the approved match perception was seeded from (None: the scene spec's poses)"
    )

    @property
    def ts(self) -> float:
        """Task success as 0/1."""
        return 1.0 if self.success else 0.0

    @property
    def cr(self) -> float:
        """Completion rate: completed subtasks / subtasks."""
        return self.completed / self.subtasks if self.subtasks else 0.0

    @property
    def drr(self) -> float | None:
        """Disturbance recovery rate, None without disturbances."""
        return self.recovered / self.disturbances if self.disturbances else None
