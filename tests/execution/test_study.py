"""The study's bookkeeping: the grid, per-cell rates (DRR pooled, None without disturbance), table, JSON, figure."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from execution.study import TrialSpec, cells, figure, grid, table, write_json
from schemas import ExecutionReport


def _report(success: bool, completed: int, subtasks: int, disturbances: int = 0, recovered: int = 0) -> ExecutionReport:
    return ExecutionReport(
        success=success,
        subtasks=subtasks,
        completed=completed,
        disturbances=disturbances,
        recovered=recovered,
        sim_time_s=10.0,
        wall_time_s=1.0,
        ticks=100,
    )


def test_grid_has_every_cell_and_the_ablation_on_the_same_seeds() -> None:
    specs = grid(3, first_seed=10)
    assert len(specs) == 3 * 4 * 3 + 4 * 3
    ablation = [s for s in specs if not s.recovery]
    assert {s.subtasks for s in ablation} == {5} and {s.seed for s in ablation} == {10, 11, 12}
    assert {(s.subtasks, s.assembly) for s in specs} == {(1, "gearset_1"), (3, "gearset_3"), (5, "gearset_5")}
    assert len({s.name for s in specs}) == len(specs)


def test_cells_pool_rates_per_cell(tmp_path: Path) -> None:
    specs = grid(2, subtasks=(5,))
    reports = {
        ("none", True): [_report(True, 5, 5), _report(False, 4, 5)],
        ("III", True): [_report(True, 5, 5, 1, 1), _report(False, 3, 5, 1, 0)],
        ("III", False): [_report(False, 4, 5, 1, 0), _report(False, 4, 5, 1, 0)],
    }
    results = []
    counters: dict[tuple[str, bool], int] = {}
    for s in specs:
        key = (s.disturbance, s.recovery)
        if key in reports:
            k = counters.get(key, 0)
            counters[key] = k + 1
            results.append((s, reports[key][k]))
    rows = cells(results)
    by = {(c.disturbance, c.recovery): c for c in rows}
    assert by[("none", True)].model_dump() == {
        "subtasks": 5, "disturbance": "none", "recovery": True, "trials": 2, "TS": 0.5, "CR": 0.9, "DRR": None,
    }  # fmt: skip
    assert (by[("III", True)].TS, by[("III", True)].CR, by[("III", True)].DRR) == (0.5, 0.8, 0.5)
    assert (by[("III", False)].TS, by[("III", False)].DRR) == (0.0, 0.0)
    assert [c.recovery for c in rows] == [True, True, False]  # the ablation comes last
    text = table(rows)
    assert "III   no" in text and "50%" in text
    doc = json.loads(write_json(tmp_path / "s.json", rows, results).read_text())
    assert len(doc["trials"]) == 6 and doc["cells"][0]["DRR"] is None
    png = figure(tmp_path / "s.png", rows, results)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_a_trial_that_lost_the_fr3_is_a_failed_trial_and_the_study_goes_on() -> None:
    from execution.franka.arm import RobotFault
    from flows.execution_study import trial_result
    from schemas import RobotSpec

    class Lost:
        def result(self) -> None:
            raise RobotFault("communication", "lost the robot at 127.0.0.1: NetworkException: UDP receive: Timeout")

    spec = TrialSpec(subtasks=5, assembly="gearset_5", disturbance="III", seed=3)
    fr3 = RobotSpec(kind="franka", host="127.0.0.1", simulated=True)
    report = trial_result(Lost(), spec, fr3)
    assert not report.success and "lost the robot" in report.reason and report.robot == fr3
    assert (report.seed, report.disturbance, report.subtasks, report.completed) == (3, "III", 5, 0)
    with pytest.raises(RobotFault):  # on the simulated Panda an error is a bug, not a lost robot: it stops the study
        trial_result(Lost(), spec, None)
