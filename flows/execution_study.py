"""The execution-study flow: every trial of :func:`execution.study.grid` as a Prefect task, in parallel.

Trials run in a process pool (``workers`` processes: MuJoCo, IK and rendering are CPU-bound and hold
the GIL), each on a fresh simulated cell; results come back to the flow process, which stores them
and prints one progress line per finished trial to stderr.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from typing import Any

from execution.study import DISTURBANCES, TrialSpec, assemblies_for, grid
from schemas import BTPlan, ExecutionReport, RobotSpec
from schemas.execution import DEFAULT_M1, M1
from specs.loader import DEFAULT_PIPELINE


def run_study(
    trials: int,
    *,
    first_seed: int = 0,
    subtasks: Sequence[int] | None = None,
    workers: int = 2,
    perception: str = "runtime",
    fresh: bool = False,
    disturbances: Sequence[str] = DISTURBANCES,
    ablation: bool = True,
    robot: RobotSpec | None = None,
    pipeline: str = DEFAULT_PIPELINE,
    m1: M1 = DEFAULT_M1,
) -> tuple[list[tuple[TrialSpec, ExecutionReport]], float]:
    """Run the grid on ``pipeline``'s domain, scene and that scene's assemblies (``subtasks``: the sizes to run,
    default all); returns (spec, report) per trial in grid order and the wall time in seconds.

    On an FR3 (``robot``) the trials run one after another in this process: one robot, one arm at a time.
    ``m1``: runtime perception's M1 masks from depth or from the rendered segmentation (default: ``DEFAULT_M1``).
    """
    from prefect import flow
    from prefect.futures import as_completed

    from bt.synthesize import synthesize_plan
    from flows.runners import task_runner
    from specs import load_assembly, load_domain, load_pipeline, load_scene
    from tasks.execute import execution_trial

    chosen = load_pipeline(pipeline)
    domain, scene = load_domain(chosen.domain), load_scene(chosen.scene)
    named = assemblies_for(chosen.scene)
    sizes = tuple(named) if subtasks is None else tuple(subtasks)
    plans: dict[int, BTPlan] = {n: synthesize_plan(load_assembly(named[n]).steps, domain, scene) for n in sizes}
    specs = grid(
        trials, first_seed=first_seed, subtasks=sizes, disturbances=disturbances, ablation=ablation, assemblies=named
    )
    trial = execution_trial.with_options(refresh_cache=fresh)
    if robot is not None:  # a thread cannot be timed out (Prefect warns each trial); the executor's bounds end it
        trial = trial.with_options(timeout_seconds=0)  # 0, not None: None means "keep the task's own"
    runner = task_runner("processes", workers=workers) if robot is None else task_runner("threads", workers=1)

    @flow(name="eval-execution", task_runner=runner)
    def study() -> list[ExecutionReport]:
        futures = [
            trial.submit(plans[s.subtasks], s.disturbance, s.seed, s.recovery, perception, robot, m1) for s in specs
        ]
        index = {id(f): k for k, f in enumerate(futures)}
        reports: dict[int, ExecutionReport] = {}
        for done, future in enumerate(as_completed(futures), 1):
            k = index[id(future)]
            spec = specs[k]
            reports[k] = report = trial_result(future, spec, robot)
            outcome = "success" if report.success else f"failed: {report.reason}"
            elapsed = time.perf_counter() - start
            print(f"[{done}/{len(specs)} {elapsed:.0f} s] {spec.name}: {outcome}", file=sys.stderr, flush=True)
        return [reports[k] for k in range(len(futures))]

    start = time.perf_counter()
    reports = study()
    return list(zip(specs, reports, strict=True)), time.perf_counter() - start


def trial_result(future: Any, spec: TrialSpec, robot: RobotSpec | None) -> ExecutionReport:
    """The trial's report; on an FR3, a trial that lost the robot (a dropped connection, a simulator that fell
    behind) is a failed trial with that reason, and the next trial connects afresh (it is not cached)."""
    from execution.errors import ExecutionError

    try:
        report: ExecutionReport = future.result()
    except ExecutionError as exc:
        if robot is None:
            raise
        return ExecutionReport(
            success=False, subtasks=spec.subtasks, completed=0, disturbances=0, recovered=0, reason=str(exc),
            sim_time_s=0.0, wall_time_s=0.0, ticks=0, seed=spec.seed, disturbance=spec.disturbance,
            recovery=spec.recovery, robot=robot,
        )  # fmt: skip
    return report
