"""``max_attempts_per_stage`` bounds how many times a stage is *run*, not only what the reason says.

Kills the mutant ``run.failures[i] >= max_attempts_per_stage`` → ``>`` (one extra attempt that still
reports "did not succeed in N attempts").
"""

from __future__ import annotations

import pytest

from bt.synthesize import synthesize_plan
from execution.config import ExecutorConfig
from execution.executor import execute
from execution.symbolic_plant import SymbolicPlant
from schemas import BTPlan, Domain, ExecutionReport, Scene
from specs import load_assembly


@pytest.fixture(scope="module")
def plan1(domain: Domain, scene: Scene) -> BTPlan:
    return synthesize_plan(load_assembly("gearset_1").steps, domain, scene)


def _starts(report: ExecutionReport, stage: int) -> list[str]:
    return [e.detail for e in report.events if e.kind == "stage" and e.detail.startswith(f"start {stage}:")]


@pytest.mark.parametrize("attempts", [1, 2, 3])
def test_a_stage_that_always_times_out_runs_exactly_max_attempts_times(
    attempts: int, plan1: BTPlan, domain: Domain, scene: Scene
) -> None:
    plant = SymbolicPlant(domain, scene, durations={"pick_up": 10_000})  # pick_up never finishes
    config = ExecutorConfig(max_stage_time_s=5, max_attempts_per_stage=attempts)
    report = execute(plan1, plant, domain, scene, config)
    assert not report.success
    assert report.reason == f"stage 0 (insert gear1 shaft1) did not succeed in {attempts} attempts"
    starts = _starts(report, 0)
    assert len(starts) == attempts, starts
    assert starts[-1].endswith(f"(attempt {attempts})")
    timeouts = [e for e in report.events if e.kind == "replan" and "longer than 5 s" in e.detail]
    assert len(timeouts) == attempts  # every attempt failed once, and was replanned once
