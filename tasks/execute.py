"""Stage ``execute``: run a BT plan on the simulated Panda or an FR3 (Algorithm 1 with recovery) → ExecutionReport.

Thin wrappers over :func:`execution.trial.run_trial` (the approved match, when given, seeds perception);
cached on their inputs and source like every stage (pass ``refresh_cache=True`` through ``.with_options``
to force a fresh run). The flow process stores the returned reports (``storage.Store.save_execution``).
"""

from __future__ import annotations

from schemas import BTPlan, ExecutionReport, MatchResult, RobotSpec
from schemas.execution import DEFAULT_M1, M1
from tasks.conventions import stage_task
from tasks.spec_contents import PlanSpecs


@stage_task("execute", reads=(PlanSpecs("plan"),), timeout_seconds=1800)
def execute_stage(
    plan: BTPlan,
    disturbance: str = "none",
    seed: int = 0,
    recovery: bool = True,
    video: str | None = None,
    perception: str = "runtime",
    tick_hz: float = 10.0,
    match: MatchResult | None = None,
    robot: RobotSpec | None = None,
    groot2: str | None = None,
    m1: M1 = DEFAULT_M1,
) -> ExecutionReport:
    """Execute ``plan`` once on a fresh simulated cell; ``video``: write the robot camera MP4 there.

    ``match``: the approved match; its named masks seed perception (``None``: the scene spec's poses).
    ``robot``: the FR3 to drive instead (``kind="franka"``); callers refresh its cache, the world is real.
    ``groot2``: ``[ADDRESS:]PORT`` to publish the running tree on for Groot2 (callers refresh the cache).
    ``m1``: perception's M1 masks from depth or from the rendered segmentation (default: ``DEFAULT_M1``).
    """
    import sys
    from contextlib import ExitStack
    from pathlib import Path

    from execution.config import ExecutorConfig
    from execution.trial import run_trial

    with ExitStack() as stack:
        observer = None
        if groot2 is not None:
            from bt.groot2 import Groot2Publisher, parse_address
            from specs import load_domain

            address, port = parse_address(groot2)
            observer = stack.enter_context(Groot2Publisher(port, address, domain=load_domain(plan.domain)))
            print(f"video2bt: Groot2: connect to {observer.url} (Monitor mode)", file=sys.stderr, flush=True)
        return run_trial(
            plan,
            disturbance=disturbance,
            seed=seed,
            recovery=recovery,
            config=ExecutorConfig(tick_hz=tick_hz),
            perception=perception,
            video=Path(video) if video else None,
            match=match,
            robot=robot,
            observer=observer,
            m1=m1,
        )


@stage_task("execution-trial", reads=(PlanSpecs("plan"),), timeout_seconds=1800)
def execution_trial(
    plan: BTPlan,
    disturbance: str,
    seed: int,
    recovery: bool,
    perception: str = "runtime",
    robot: RobotSpec | None = None,
    m1: M1 = DEFAULT_M1,
) -> ExecutionReport:
    """One trial of the execution study (no video), on the simulated Panda or the FR3 ``robot`` names."""
    from execution.trial import run_trial

    return run_trial(
        plan, disturbance=disturbance, seed=seed, recovery=recovery, perception=perception, robot=robot, m1=m1
    )
