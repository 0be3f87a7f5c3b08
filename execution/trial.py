"""One execution trial on the simulated Panda: plant + disturber + executor → report (the library entry point).

:func:`run_trial` is what ``tasks.execute`` and the study call; it builds a fresh simulation per call
(no state survives between trials), and returns the report — storing it is the caller's business.
"""

from __future__ import annotations

import os
from pathlib import Path

from execution.config import ExecutorConfig
from execution.disturbances import StudyDisturber
from execution.errors import ExecutionError
from execution.executor import TickObserver, execute
from execution.plant import Profile
from schemas import BTPlan, ExecutionEvent, ExecutionReport, MatchResult, RobotSpec
from schemas.execution import DEFAULT_M1, M1, M1_CHOICES

DISTURBANCE_CHOICES = ("none", "I", "II", "III")
PERCEPTION_CHOICES = ("runtime", "oracle")


def run_trial(
    plan: BTPlan,
    *,
    disturbance: str = "none",
    seed: int = 0,
    recovery: bool = True,
    config: ExecutorConfig | None = None,
    perception: str = "runtime",
    video: Path | None = None,
    profile: Profile | None = None,
    match: MatchResult | None = None,
    robot: RobotSpec | None = None,
    observer: TickObserver | None = None,
    m1: M1 = DEFAULT_M1,
) -> ExecutionReport:
    """Execute ``plan`` once on a fresh simulated cell (or on the FR3 ``robot`` names).

    ``disturbance``: none, I, II or III (``specs/disturbances``); ``recovery=False`` is the ablation
    (no rollback/replan, no world-state update). ``video``: write the robot camera as MP4 there.
    ``match``: the approved match of the matching stage; its named masks seed perception's tracks (by
    3-D position) and the report records it. ``None``: tracks start from the scene spec's initial poses.
    ``robot``: ``kind="franka"`` runs on an FR3 through franky (:mod:`execution.franka.trial`); the cell
    is then whatever the robot's world is, reset between trials when it is ``video2bt franka-sim``.
    ``observer``: watches every tree and tick (a :class:`bt.groot2.Groot2Publisher`).
    ``m1``: runtime perception's M1 masks from the camera's depth, or from the rendered segmentation (ground
    truth no camera has; default: ``schemas.execution.DEFAULT_M1``); the report records which.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    from execution.sim_plant import SimPlant
    from execution.video import CameraVideo
    from specs import load_disturbance, load_domain, load_scene

    if disturbance not in DISTURBANCE_CHOICES:
        raise ExecutionError(f"unknown disturbance {disturbance!r}; valid: {list(DISTURBANCE_CHOICES)}")
    if perception not in PERCEPTION_CHOICES:
        raise ExecutionError(f"unknown perception {perception!r}; valid: {list(PERCEPTION_CHOICES)}")
    if m1 not in M1_CHOICES:
        raise ExecutionError(f"unknown M1 {m1!r}; valid: {list(M1_CHOICES)}")
    config = (config or ExecutorConfig()).model_copy(update={"recovery": recovery})
    domain, scene = load_domain(plan.domain), load_scene(plan.scene)
    profile = profile if profile is not None else Profile()
    if robot is not None and robot.kind == "franka":
        if perception != "runtime" or video is not None:
            raise ExecutionError("the FR3 runs with runtime perception and without --video (the camera is the cell's)")
        from execution.franka.trial import FrankaTrial, run_franka_trial

        trial = FrankaTrial(plan, robot, domain, scene, disturbance, seed, config, profile, match, m1, observer)
        return run_franka_trial(trial)
    n = len(plan.task.subtasks)
    disturber = StudyDisturber(load_disturbance(disturbance), seed, n) if disturbance != "none" else None
    recorder = CameraVideo() if video is not None else None
    plant = SimPlant(
        domain,
        scene,
        seed=seed,
        perception=perception,
        update_state=recovery,
        disturber=disturber,
        profile=profile,
        recorder=recorder,
        match=match,
        m1=m1,
    )
    try:
        seeded = ExecutionEvent(t=0.0, tick=0, kind="info", detail=plant.perception.seeding())
        report = execute(
            plan, plant, domain, scene, config, seed=seed, disturbance=disturbance, profile=profile, observer=observer
        )
    finally:
        plant.close()
    used = m1 if perception == "runtime" else None
    report = report.model_copy(update={"match": match, "m1": used, "events": (seeded, *report.events)})
    if recorder is not None and video is not None:
        report = report.model_copy(update={"video": str(recorder.write(video))})
    return report
