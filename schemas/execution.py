"""Execution reports: TS, CR, DRR and the event trace."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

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


M1 = Literal["depth", "segmentation"]
"""Where perception's M1 masks come from: the depth image alone, as a camera allows, or the renderer's
segmentation buffer plus seeded errors (ground truth no camera has; the default until depth meets the bars)."""
M1_CHOICES: tuple[M1, ...] = ("depth", "segmentation")
DEFAULT_M1: M1 = "segmentation"
"""The M1 every command, study and plant uses unless told otherwise. Still the segmentation buffer: on the depth
M1 the 5-subtask execution study gave TS 20 % (1/5 undisturbed and under III; issue 30), its masks not telling a
gear stacked on another from it, and a default must meet the study's bars (TS ≥ 90 % / ≥ 80 %). ``--m1 depth``
runs the camera-only path."""

RobotKind = Literal["mujoco", "franka"]
ROBOTS: tuple[RobotKind, ...] = ("mujoco", "franka")


class RobotSpec(Frozen):
    """Which robot the execute stage drives: the simulated Panda in MuJoCo, or an FR3 through franky."""

    kind: RobotKind = "mujoco"
    host: str = Field(default="127.0.0.1", description="the FR3's FCI address (franka)")
    simulated: bool = Field(
        default=False, description="the host is `video2bt franka-sim` (real-time checks off, its camera mirrored)"
    )
    control_port: int = Field(default=1339, ge=1, le=65535, description="the simulator's control channel port")
    camera_calibration: str | None = Field(
        default=None, description="a real cell's RealSense pose file (perception.realsense.load_calibration)"
    )

    @model_validator(mode="before")
    @classmethod
    def _legacy_segmented(cls, data: object) -> object:
        """Reports stored before M1 became a trial setting (``ExecutionReport.m1``) carry ``segmented``: drop it."""
        if isinstance(data, dict) and "segmented" in data:
            return {k: v for k, v in data.items() if k != "segmented"}
        return data

    def describe(self) -> str:
        """One line for the trace and the report."""
        if self.kind == "mujoco":
            return "the simulated Panda (MuJoCo)"
        return f"FR3 at {self.host} over franky" + (" (franka-sim)" if self.simulated else "")


class ExecutionReport(Frozen):
    """The outcome of running a BT plan on a robot (the simulated Panda unless ``robot`` says otherwise)."""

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
    robot: RobotSpec = Field(default_factory=RobotSpec, description="the robot the plan ran on")
    m1: M1 | None = Field(
        default=None, description="where perception's M1 masks came from (None: oracle perception, or not recorded)"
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
