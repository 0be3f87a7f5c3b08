"""The executor's loop on bt's SymbolicWorld: stages, in-tree recovery, rollback, replan, bounds."""

from __future__ import annotations

from bt.symbolic import SymbolicWorld
from bt.synthesize import synthesize_plan
from execution.config import ExecutorConfig
from execution.executor import execute
from execution.plant import Disturbance, Moment
from execution.symbolic_plant import SymbolicPlant
from schemas import BTPlan, Domain, Fact, Scene
from specs import load_assembly


def _kinds(report: object) -> list[str]:
    return [e.kind for e in report.events]  # type: ignore[attr-defined]


def test_undisturbed_plan_succeeds_stage_by_stage(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    report = execute(plan5, SymbolicPlant(domain, scene), domain, scene)
    assert report.success and report.reason == ""
    assert (report.completed, report.subtasks, report.cr, report.drr) == (5, 5, 1.0, None)
    done = [e.stage for e in report.events if e.kind == "stage" and e.detail.startswith("done")]
    assert done == [0, 1, 2, 3, 4]
    assert "replan" not in _kinds(report) and "rollback" not in _kinds(report)
    ticks = [e for e in report.events if e.kind == "tick"]
    assert ticks and all(e.tick % 10 == 0 for e in ticks)  # sampled, not every tick
    assert report.ticks > len(ticks)


def _lose_pose_once(part: str, action: str) -> object:
    fired: list[bool] = []

    def disturber(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        running = moment.running
        if not fired and moment.trigger == "tick" and running and running.action == action and part in running.args:
            fired.append(True)
            world.remove(Fact(predicate="pose_is_known", args=(part,)))
            return (Disturbance(type="I", part=part, stage=moment.stage, detail="moved during approach"),)
        return ()

    return disturber


def test_lost_pose_is_re_estimated_in_the_tree(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    plant = SymbolicPlant(domain, scene, disturber=_lose_pose_once("gear1", "pick_up"))  # type: ignore[arg-type]
    report = execute(plan5, plant, domain, scene)
    assert report.success and (report.disturbances, report.recovered) == (1, 1)
    details = [e.detail for e in report.events]
    assert any(d.startswith("halt pick_up(panda, wide_gripper, gear1)") for d in details)
    recoveries = [e for e in report.events if e.kind == "recovery"]
    assert recoveries and "pick_up(panda, wide_gripper, gear1) resumed" in recoveries[0].detail
    retrieves = [d for d in details if d.startswith("start retrieve_pose(gear1)")]
    assert len(retrieves) == 2  # estimated, lost, re-estimated
    assert "replan" not in _kinds(report)  # recovered inside the tree, no replanning needed


def _pull_off(part: str, shaft: str, after_stage: int) -> object:
    fired: list[bool] = []

    def disturber(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        if not fired and moment.trigger == "stage_start" and moment.stage == after_stage:
            fired.append(True)
            world.remove(Fact(predicate="is_inserted_to", args=(part, shaft)))
            world.remove(Fact(predicate="pose_is_known", args=(part,)))
            stage = [s.part for s in moment.subtasks].index(part)
            return (Disturbance(type="III", part=part, stage=stage, detail="pulled off"),)
        return ()

    return disturber


def test_violated_earlier_goal_rolls_back_and_redoes_that_stage(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    plant = SymbolicPlant(domain, scene, disturber=_pull_off("gear1", "shaft1", 3))  # type: ignore[arg-type]
    report = execute(plan5, plant, domain, scene)
    assert report.success and (report.disturbances, report.recovered) == (1, 1)
    kinds = _kinds(report)
    rollback = next(e for e in report.events if e.kind == "rollback")
    assert rollback.stage == 3 and "back to stage 0" in rollback.detail
    assert kinds.index("replan") > kinds.index("rollback")
    done = [e.stage for e in report.events if e.kind == "stage" and e.detail.startswith("done")]
    assert done == [0, 1, 2, 0, 1, 2, 3, 4]  # stage 0 redone; 1 and 2 pass at once (their goals hold)
    redo = [e for e in report.events if e.kind == "status" and e.detail.startswith("start insert(wide_gripper, gear1")]
    assert len(redo) == 2


def test_ablation_without_recovery_ends_at_the_first_failure(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    plant = SymbolicPlant(domain, scene, disturber=_pull_off("gear1", "shaft1", 3))  # type: ignore[arg-type]
    report = execute(plan5, plant, domain, scene, ExecutorConfig(recovery=False))
    assert not report.success and not report.recovery
    assert "recovery is off" in report.reason and "is_inserted_to(gear1, shaft1)" in report.reason
    assert report.completed == 2 and (report.disturbances, report.recovered) == (1, 0)


def test_action_that_always_fails_ends_with_a_reason(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    # the wide gripper can never be mounted: every attempt at stage 0 fails, replans are bounded
    def jam(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        world.remove(Fact(predicate="is_empty", args=("parallel_gripper",)))
        return ()

    plant = SymbolicPlant(domain, scene, disturber=jam)
    config = ExecutorConfig(max_attempts_per_stage=3)
    report = execute(plan5, plant, domain, scene, config)
    assert not report.success and report.completed == 0
    assert "stage 0 (insert gear1 shaft1)" in report.reason
    assert report.reason.startswith(("stage 0", "cannot replan")), report.reason
    assert report.events[-1].kind == "failure"


def test_a_rollback_re_entry_whose_goal_holds_is_not_a_failed_attempt(domain: Domain, scene: Scene) -> None:
    # gear1 is pulled off at every start of stage 2, twice: stage 0 is redone and stage 1 re-entered each time
    plan = synthesize_plan(load_assembly("gearset_3").steps, domain, scene)
    pulls: list[int] = []

    def pull_at_stage_2(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        if moment.trigger == "stage_start" and moment.stage == 2 and len(pulls) < 2:
            pulls.append(moment.tick)
            world.remove("is_inserted_to(gear1, shaft1)", "pose_is_known(gear1)")
            return (Disturbance(type="III", part="gear1", stage=0, detail="pulled off"),)
        return ()

    config = ExecutorConfig(max_attempts_per_stage=2)  # stages 0 and 1 are each started 3 times
    report = execute(plan, SymbolicPlant(domain, scene, disturber=pull_at_stage_2), domain, scene, config)
    assert len(pulls) == 2 and report.success, report.reason
    for stage in (0, 1):
        starts = [e.detail for e in report.events if e.kind == "stage" and e.detail.startswith(f"start {stage}:")]
        assert len(starts) == 3 and starts[-1].endswith("(attempt 3)")  # redone / re-entered twice, never failed


def test_running_action_hits_the_time_bound(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    plant = SymbolicPlant(domain, scene, durations={"pick_up": 10_000})
    config = ExecutorConfig(max_stage_time_s=5, max_attempts_per_stage=2)
    report = execute(plan5, plant, domain, scene, config)
    assert not report.success and report.ticks < 200
    assert "longer than 5 s" in " ".join(e.detail for e in report.events)
    assert "did not succeed in 2 attempts" in report.reason


def test_goal_undone_after_the_last_stage_is_caught_by_the_final_check(domain: Domain, scene: Scene) -> None:
    plan = synthesize_plan(load_assembly("gearset_1").steps, domain, scene)
    fired: list[bool] = []

    def pull_after_insert(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        running = moment.running
        if not fired and moment.trigger == "action_done" and running is not None and running.action == "insert":
            fired.append(True)
            world.remove("is_inserted_to(gear1, shaft1)", "pose_is_known(gear1)")
            return (Disturbance(type="III", part="gear1", stage=0, detail="pulled off"),)
        return ()

    report = execute(plan, SymbolicPlant(domain, scene, disturber=pull_after_insert), domain, scene)
    assert report.success and (report.disturbances, report.recovered) == (1, 1)
    rollback = next(e for e in report.events if e.kind == "rollback")
    assert "back to stage 0" in rollback.detail
    replan = next(e for e in report.events if e.kind == "replan")
    assert "final check: r_0 = is_inserted_to(gear1, shaft1) does not hold" in replan.detail
    assert [e.detail for e in report.events if e.kind == "stage"][-1] == "verified: every goal holds"


def test_in_tree_recovery_that_never_converges_fails_the_attempt(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    def flicker(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        running = moment.running
        if moment.trigger == "tick" and running is not None and running.action == "pick_up":
            world.remove(Fact(predicate="pose_is_known", args=(running.args[2],)))
        return ()

    plant = SymbolicPlant(domain, scene, disturber=flicker)
    report = execute(plan5, plant, domain, scene, ExecutorConfig(max_resumes_per_attempt=3, max_attempts_per_stage=2))
    assert not report.success and report.completed == 0
    failures = [e.detail for e in report.events if e.kind == "replan"]
    assert failures and "in-tree recovery does not converge: " in failures[0]
    assert failures[0].endswith(" pre-empted 4 times")  # one resume more than max_resumes_per_attempt
    assert "None" not in failures[0]  # it names the action, or says "an action" once it was halted
    first_replan = next(e.tick for e in report.events if e.kind == "replan")
    resumed = [e for e in report.events if e.kind == "recovery" and e.tick < first_replan]
    assert len(resumed) == 4  # the first attempt was given up after exactly that many resumes, each counted once
    assert report.reason == "stage 0 (insert gear1 shaft1) did not succeed in 2 attempts"
