"""One execution trial on an FR3 through franky: connect, home, (reset the simulator), execute, report.

:func:`run_franka_trial` is :func:`execution.trial.run_trial`'s Franka branch. Against ``video2bt
franka-sim`` (``robot.simulated``) it mirrors the simulator's world for the camera, resets the parts
between trials (the arm goes home first, by franky), lets the study's disturber act inside the simulator,
and scores by its geometry. On a real cell it opens the RealSense the calibration file describes; there
is no tool changer and no simulated disturbance.
"""

from __future__ import annotations

import time
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

from execution.config import ExecutorConfig
from execution.disturbances import StudyDisturber
from execution.errors import ExecutionError
from execution.executor import TickObserver, execute
from execution.franka.arm import HAND_MAX_OPENING, HOME_Q, FrankaArm
from execution.franka.cell import FrankaCell
from execution.franka.plant import FrankaPlant
from execution.plant import Profile
from schemas import BTPlan, Domain, ExecutionEvent, ExecutionReport, MatchResult, RobotSpec, Scene
from schemas.execution import DEFAULT_M1, M1
from sim.mirror import ControlClient, MirrorWorld

HOMING_TIMEOUT_S = 60.0


@dataclass(frozen=True)
class FrankaTrial:
    """What one trial runs: the plan, the robot, and the executor's inputs."""

    plan: BTPlan
    robot: RobotSpec
    domain: Domain
    scene: Scene
    disturbance: str
    seed: int
    config: ExecutorConfig
    profile: Profile
    match: MatchResult | None
    m1: M1 = DEFAULT_M1
    """M1's masks from the camera's depth, or from the mirror's rendered segmentation (franky-sim only: a real
    cell always sees from depth)"""
    observer: TickObserver | None = None
    """watches every tree and tick (Groot2); a breakpoint holds the tick loop while franky finishes the motion
    it was given, so the arm comes to rest at that motion's end"""


def run_franka_trial(trial: FrankaTrial) -> ExecutionReport:
    """Execute the trial's plan once on the FR3 its robot names (see :func:`execution.trial.run_trial`)."""
    plant = _simulated_cell(trial) if trial.robot.simulated else _real_cell(trial)
    try:
        events = (
            ExecutionEvent(t=0.0, tick=0, kind="info", detail=f"robot: {trial.robot.describe()}"),
            ExecutionEvent(t=0.0, tick=0, kind="info", detail=plant.perception.seeding()),
        )
        report = execute(
            trial.plan, plant, trial.domain, trial.scene, trial.config, seed=trial.seed,
            disturbance=trial.disturbance, profile=trial.profile, observer=trial.observer,
        )  # fmt: skip
    finally:
        plant.close()
    update = {"match": trial.match, "robot": trial.robot, "m1": _m1(trial), "events": (*events, *report.events)}
    return report.model_copy(update=update)


def _m1(trial: FrankaTrial) -> M1:
    """The M1 the trial sees by: its own on franky-sim; depth on a real cell, whose camera has no segmentation."""
    return trial.m1 if trial.robot.simulated else "depth"


def _simulated_cell(trial: FrankaTrial) -> FrankaPlant:
    """franky-sim: the arm homed, the parts reset, the camera mirrored, the study's disturber inside."""
    from specs import load_disturbance

    with ExitStack() as undo:  # everything opened so far is closed again if a later step fails
        arm = FrankaArm(trial.robot.host, simulated=True)
        undo.callback(arm.close)
        mirror = MirrorWorld(ControlClient("127.0.0.1", trial.robot.control_port), trial.scene)
        undo.callback(mirror.close)
        _home(arm)
        mirror.client.ask({"reset": True})
        mirror.sync()
        n = len(trial.plan.task.subtasks)
        disturbed = trial.disturbance != "none"
        disturber = StudyDisturber(load_disturbance(trial.disturbance), trial.seed, n) if disturbed else None
        plant = FrankaPlant(
            trial.domain, trial.scene, FrankaCell(arm, trial.scene, coupler=mirror.couple), mirror,
            m1=trial.m1, seed=trial.seed, update_state=trial.config.recovery,
            disturber=disturber, profile=trial.profile, match=trial.match,
        )  # fmt: skip
        undo.pop_all()
    return plant


def _real_cell(trial: FrankaTrial) -> FrankaPlant:
    """A real FR3 and its RealSense: no mirror, no simulated disturbance, no tool changer."""
    robot = trial.robot
    if trial.disturbance != "none":
        raise ExecutionError(f"disturbance {trial.disturbance} is the simulator's; on a real cell, disturb it by hand")
    if robot.camera_calibration is None:
        raise ExecutionError(
            "a real FR3 cell needs --camera-calibration FILE: the RealSense's pose in the robot's base frame "
            "(see the README's Franka section)"
        )
    from perception.realsense import RealSenseCamera, load_calibration

    with ExitStack() as undo:
        camera = RealSenseCamera(load_calibration(Path(robot.camera_calibration)))
        undo.callback(camera.close)
        arm = FrankaArm(robot.host, simulated=False)
        undo.callback(arm.close)
        _home(arm)
        plant = FrankaPlant(
            trial.domain, trial.scene, FrankaCell(arm, trial.scene), None, camera=camera, m1=_m1(trial),
            seed=trial.seed, update_state=trial.config.recovery, profile=trial.profile, match=trial.match,
        )  # fmt: skip
        undo.pop_all()
    return plant


def _home(arm: FrankaArm) -> None:
    """Open the hand and move to the home configuration (blocking: before the run's clock starts)."""
    arm.open_hand(HAND_MAX_OPENING)
    arm.move_joints(HOME_Q)
    deadline = time.monotonic() + HOMING_TIMEOUT_S
    while arm.moving() or arm.gripper_busy():
        if time.monotonic() > deadline:
            raise ExecutionError(f"the FR3 did not reach its home configuration within {HOMING_TIMEOUT_S:.0f} s")
        time.sleep(0.02)
    arm.gripper_result()
