"""Executor settings: tick rate, recovery on/off, and the bounds that make every run end."""

from __future__ import annotations

from pydantic import Field

from schemas.base import Frozen


class ExecutorConfig(Frozen):
    """How the executor runs a plan. Every bound turns a stuck run into a failed report with a reason."""

    tick_hz: float = Field(default=10.0, gt=0, le=1000, description="BT tick rate f")
    recovery: bool = Field(default=True, description="rollback/replan on FAILURE (off: the ablation)")
    max_replans: int = Field(default=8, ge=0, description="replans + rollbacks per run")
    max_attempts_per_stage: int = Field(
        default=5, ge=1,
        description="failed attempts of one stage before the run gives up (a re-entry after a rollback whose goal "
        "still holds is not one)",
    )  # fmt: skip
    max_resumes_per_attempt: int = Field(
        default=5, ge=1, description="in-tree recoveries (a halted action resumed) per stage attempt before it fails"
    )
    max_stage_time_s: float = Field(default=120.0, gt=0, description="simulated seconds one stage attempt may take")
    max_sim_time_s: float = Field(default=900.0, gt=0, description="simulated seconds per run")
    max_ticks: int = Field(default=20_000, ge=1, description="ticks per run")
    settle_s: float = Field(default=0.5, ge=0, description="simulated seconds to wait before scoring")
    sample_every: int = Field(default=10, ge=1, description="record every n-th tick in the trace")
