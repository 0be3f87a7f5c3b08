"""One execution trial on an FR3 through franky: connect, home, (reset the simulator), execute, report.

:func:`run_franka_trial` is :func:`execution.trial.run_trial`'s Franka branch. Against ``video2bt
franka-sim`` (``robot.simulated``) it mirrors the simulator's world for the camera, resets the parts
between trials (the arm goes home first, by franky), lets the study's disturber act inside the simulator,
and scores by its geometry.
"""

from __future__ import annotations

import time
from pathlib import Path

from execution.config import ExecutorConfig
from execution.disturbances import StudyDisturber
from execution.errors import ExecutionError
from execution.executor import execute
from execution.franka.arm import HAND_MAX_OPENING, HOME_Q, FrankaArm
from execution.franka.cell import FrankaCell
from execution.franka.plant import FrankaPlant
from execution.plant import Profile
from schemas import BTPlan, Domain, ExecutionEvent, ExecutionReport, MatchResult, RobotSpec, Scene
from sim.mirror import ControlClient, MirrorWorld

HOMING_TIMEOUT_S = 60.0


def run_franka_trial(
    plan: BTPlan,
    robot: RobotSpec,
    domain: Domain,
    scene: Scene,
    *,
    disturbance: str,
    seed: int,
    config: ExecutorConfig,
    profile: Profile,
    match: MatchResult | None,
) -> ExecutionReport:
    """Execute ``plan`` once on the FR3 ``robot`` names (see :func:`execution.trial.run_trial`)."""
    from specs import load_disturbance

    if not robot.simulated:
        return _real_cell(plan, robot, domain, scene, disturbance=disturbance, seed=seed, config=config,
                          profile=profile, match=match)  # fmt: skip
    arm = FrankaArm(robot.host, simulated=True)
    try:
        mirror = MirrorWorld(ControlClient("127.0.0.1", robot.control_port), scene)
    except BaseException:
        arm.close()
        raise
    try:
        _home(arm)
        mirror.client.ask({"reset": True})
        mirror.sync()
    except BaseException:
        arm.close()
        mirror.close()
        raise
    cell = FrankaCell(arm, scene, coupler=mirror.couple)
    n = len(plan.task.subtasks)
    disturber = StudyDisturber(load_disturbance(disturbance), seed, n) if disturbance != "none" else None
    plant = FrankaPlant(
        domain, scene, cell, mirror, camera_only=not robot.segmented, seed=seed, update_state=config.recovery,
        disturber=disturber, profile=profile, match=match,
    )  # fmt: skip
    return _run(plan, plant, robot, domain, scene, disturbance=disturbance, seed=seed, config=config,
                profile=profile, match=match)  # fmt: skip


def _real_cell(
    plan: BTPlan,
    robot: RobotSpec,
    domain: Domain,
    scene: Scene,
    *,
    disturbance: str,
    seed: int,
    config: ExecutorConfig,
    profile: Profile,
    match: MatchResult | None,
) -> ExecutionReport:
    """A real FR3 and its RealSense: no mirror, no simulated disturbances, no tool changer."""
    if disturbance != "none":
        raise ExecutionError(
            f"disturbance {disturbance} is applied by the simulator; on a real cell, disturb it by hand"
        )
    if robot.camera_calibration is None:
        raise ExecutionError(
            "a real FR3 cell needs --camera-calibration FILE: the RealSense's pose in the robot's base frame "
            "(see the README's Franka section)"
        )
    from perception.realsense import RealSenseCamera, load_calibration

    camera = RealSenseCamera(load_calibration(Path(robot.camera_calibration)))
    try:
        arm = FrankaArm(robot.host, simulated=False)
    except BaseException:
        camera.close()
        raise
    try:
        _home(arm)
    except BaseException:
        arm.close()
        camera.close()
        raise
    plant = FrankaPlant(
        domain, scene, FrankaCell(arm, scene), None, camera=camera, seed=seed, update_state=config.recovery,
        profile=profile, match=match,
    )  # fmt: skip
    return _run(plan, plant, robot, domain, scene, disturbance=disturbance, seed=seed, config=config,
                profile=profile, match=match)  # fmt: skip


def _run(
    plan: BTPlan,
    plant: FrankaPlant,
    robot: RobotSpec,
    domain: Domain,
    scene: Scene,
    *,
    disturbance: str,
    seed: int,
    config: ExecutorConfig,
    profile: Profile,
    match: MatchResult | None,
) -> ExecutionReport:
    try:
        events = (
            ExecutionEvent(t=0.0, tick=0, kind="info", detail=f"robot: {robot.describe()}"),
            ExecutionEvent(t=0.0, tick=0, kind="info", detail=plant.perception.seeding()),
        )
        report = execute(plan, plant, domain, scene, config, seed=seed, disturbance=disturbance, profile=profile)
    finally:
        plant.close()
    return report.model_copy(update={"match": match, "robot": robot, "events": (*events, *report.events)})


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
