"""Recovery on the simulated Panda (real MuJoCo, real skills): rollback after III, in-tree after I, and a
run that cannot recover. Perception is the executor's noisy-oracle backend, so each trial takes seconds."""

from __future__ import annotations

import pytest

from bt.synthesize import synthesize_plan
from execution.config import ExecutorConfig
from execution.disturbances import StudyDisturber
from execution.executor import execute
from execution.plant import Disturbance, Moment
from execution.sim_plant import SimPlant
from schemas import BTPlan, DisturbanceSpec, Domain, ExecutionReport, Fact, Scene, Subtask

pytestmark = pytest.mark.slow


def _plan(domain: Domain, scene: Scene, *steps: tuple[str, str, str]) -> BTPlan:
    subtasks = [Subtask(skill=s, part=p, target=t) for s, p, t in steps]
    return synthesize_plan(subtasks, domain, scene)


def _run(plan: BTPlan, domain: Domain, scene: Scene, disturber: object, seed: int = 0) -> ExecutionReport:
    plant = SimPlant(domain, scene, seed=seed, perception="oracle", disturber=disturber)  # type: ignore[arg-type]
    try:
        report = execute(plan, plant, domain, scene, seed=seed)
    finally:
        plant.close()
    return report


def _done(report: ExecutionReport) -> list[int | None]:
    return [e.stage for e in report.events if e.kind == "stage" and e.detail.startswith("done")]


def test_pulled_part_rolls_back_and_its_stage_is_redone(domain: Domain, scene: Scene) -> None:
    plan = _plan(domain, scene, ("insert", "gear3", "shaft3"), ("insert", "compound_gear", "shaft2"))
    spec = DisturbanceSpec(name="III", type="III", trigger="after_insert", stage=1, displacement_m=(0.08, 0.14))
    report = _run(plan, domain, scene, StudyDisturber(spec, seed=0, n_stages=2))
    assert report.success, report.reason
    assert (report.disturbances, report.recovered, report.completed) == (1, 1, 2)
    disturbance = next(e for e in report.events if e.kind == "disturbance")
    assert disturbance.detail.startswith("III: gear3 (part of stage 0); moved gear3")
    rollback = next(e for e in report.events if e.kind == "rollback")
    assert "is_inserted_to(gear3, shaft3) violated: back to stage 0" in rollback.detail
    replan = next(e for e in report.events if e.kind == "replan" and e.t >= rollback.t)
    assert replan.stage == 0
    assert rollback.stage == 1 and _done(report) == [0, 0, 1]  # stage 0 redone, then stage 1
    inserts = [
        e for e in report.events if e.kind == "status" and e.detail.startswith("success insert(parallel_gripper, gear3")
    ]
    assert len(inserts) == 2 and inserts[1].t > rollback.t


def test_part_moved_during_approach_is_re_estimated_inside_the_tree(domain: Domain, scene: Scene) -> None:
    plan = _plan(domain, scene, ("insert", "gear3", "shaft3"))
    spec = DisturbanceSpec(name="I", type="I", trigger="approach", stage=0, displacement_m=(0.05, 0.07))
    report = _run(plan, domain, scene, StudyDisturber(spec, seed=1, n_stages=1))
    assert report.success, report.reason
    assert (report.disturbances, report.recovered) == (1, 1)
    details = [e.detail for e in report.events]
    moved = next(i for i, d in enumerate(details) if d.startswith("I: gear3"))
    halted = next(i for i, d in enumerate(details) if d.startswith("halt pick_up(panda, parallel_gripper, gear3)"))
    assert halted > moved
    assert sum(d.startswith("success retrieve_pose(gear3)") for d in details) == 2  # estimated, lost, re-estimated
    recovery = next(e for e in report.events if e.kind == "recovery")
    assert "pick_up(panda, parallel_gripper, gear3) resumed" in recovery.detail
    assert not any(e.kind in ("replan", "rollback") for e in report.events)


def test_part_pushed_out_of_reach_ends_the_run_with_a_reason(domain: Domain, scene: Scene) -> None:
    fired: list[bool] = []

    def out_of_reach(moment: Moment, plant: SimPlant) -> tuple[Disturbance, ...]:
        if fired or moment.trigger != "stage_start":
            return ()
        fired.append(True)
        plant.sim.set_body_pose("gear3", (0.05, -0.95, 0.0005))
        return (Disturbance(type="custom", part="gear3", stage=0, detail="pushed out of reach"),)

    plan = _plan(domain, scene, ("insert", "gear3", "shaft3"))
    plant = SimPlant(domain, scene, seed=0, perception="oracle", disturber=out_of_reach)
    try:
        report = execute(plan, plant, domain, scene, ExecutorConfig(max_attempts_per_stage=3))
    finally:
        plant.close()
    assert not report.success and report.completed == 0
    assert report.reason == "stage 0 (insert gear3 shaft3) did not succeed in 3 attempts"
    failures = [e.detail for e in report.events if e.kind == "status" and e.detail.startswith("failure pick_up")]
    assert failures and all("unreachable" in d for d in failures)
    assert report.events[-1].kind == "failure" and report.sim_time_s < 60
    assert not plant.holds(Fact(predicate="is_inserted_to", args=("gear3", "shaft3")))


def test_part_pulled_after_the_last_stage_is_caught_by_the_final_check(domain: Domain, scene: Scene) -> None:
    """The final check first moves the arm out of the camera's view: right after the last insertion the
    tool hides the shaft, and the pulled gear lies behind the arm (rendered-frame perception)."""
    from execution.trial import run_trial

    plan = _plan(domain, scene, ("insert", "gear1", "shaft1"))
    report = run_trial(plan, disturbance="III", seed=0)
    assert report.success, report.reason
    assert (report.disturbances, report.recovered) == (1, 1)
    kinds = [e.kind for e in report.events]
    assert kinds.index("disturbance") < kinds.index("rollback") < kinds.index("replan")
    done = [e.detail for e in report.events if e.kind == "stage" and e.detail.startswith(("done", "verified"))]
    assert done == ["done 0: insert gear1 shaft1", "done 0: insert gear1 shaft1", "verified: every goal holds"]


def test_the_ablation_still_sees_for_its_skills_and_assembles_undisturbed(domain: Domain, scene: Scene) -> None:
    """Without recovery and world-state updates the camera still serves the skills: an undisturbed run
    assembles (the engage needs the compound gear's pose after the robot itself moved it), while a
    pulled gear (III) is never noticed and the run ends with the goal it undid."""
    from execution.trial import run_trial
    from specs import load_assembly

    plan = synthesize_plan(load_assembly("gearset_5").steps, domain, scene)
    calm = run_trial(plan, disturbance="none", seed=0, recovery=False)
    assert calm.success and calm.completed == 5, calm.reason
    pulled = run_trial(plan, disturbance="III", seed=0, recovery=False)
    assert not pulled.success and pulled.disturbances == 1 and pulled.recovered == 0
    assert not any(e.kind in ("rollback", "replan") for e in pulled.events)
