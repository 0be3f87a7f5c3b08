"""What the executor tells its plant, tick by tick and in the final check, and how it scores disturbances.

Perception and the disturber see the executor only through ``Moment``s, ``advance(dt)`` and ``clear_view``; the
final check must wait for the arm to leave the camera's view (at most ``CLEAR_VIEW_S``), let the scene settle
under perception, and roll back to the *earliest* goal that no longer holds. Found missing by ``make mutants``
(``execution/executor.py``): the tests only read the report, never what the plant was asked.
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees
import pytest

from bt.symbolic import SymbolicWorld
from execution.config import ExecutorConfig
from execution.executor import CLEAR_VIEW_S, execute
from execution.plant import Disturbance, Moment, Profile
from execution.symbolic_plant import SymbolicDisturber, SymbolicPlant
from schemas import Action, BTPlan, Condition, Domain, Fact, Scene, Selector, Subtask, WorldState


class Watched(SymbolicPlant):
    """A symbolic plant that records what the executor asks of it; the arm hides the camera ``blocked`` times."""

    def __init__(self, *args: object, blocked: int = 0, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self.blocked = blocked
        self.log: list[tuple[str, Moment | float, float]] = []  # (what, moment or dt, time)

    def perceive(self, moment: Moment) -> None:
        self.log.append(("perceive", moment, self.now()))

    def disturb(self, moment: Moment) -> tuple[Disturbance, ...]:
        self.log.append(("disturb", moment, self.now()))
        return super().disturb(moment)

    def advance(self, dt: float) -> None:
        self.log.append(("advance", dt, self.now()))
        super().advance(dt)

    def clear_view(self) -> bool:
        if self.blocked > 0:
            self.blocked -= 1
            return True
        return False

    def verify(self) -> list[tuple[str, Moment | float, float]]:
        """What happened from the first final-check call on."""
        first = next(i for i, (_, m, _t) in enumerate(self.log) if isinstance(m, Moment) and m.trigger == "verify")
        return self.log[first:]


@pytest.mark.parametrize(("blocked", "settle_s"), [(3, 1.0), (0, 0.0), (10_000, 0.5)])
def test_the_final_check_waits_for_a_clear_view_and_settles_under_perception(
    blocked: int, settle_s: float, plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    tick_hz = 4.0  # dt = 0.25 s: simulated time adds up exactly
    plant = Watched(domain, scene, blocked=blocked)
    report = execute(plan5, plant, domain, scene, ExecutorConfig(tick_hz=tick_hz, settle_s=settle_s))
    assert report.success
    dt = 1.0 / tick_hz
    waits = min(blocked, round(CLEAR_VIEW_S / dt))  # the arm gets CLEAR_VIEW_S to move away, then it is checked
    settles = max(1, round(settle_s / dt))
    log = plant.verify()
    kinds = [k for k, _m, _t in log]
    assert kinds == ["disturb", "perceive", "advance"] * (waits + settles) + ["perceive"] + (
        ["advance"] if settle_s > 0 else []  # execute() lets the scene settle before scoring
    )
    assert all(m == dt for k, m, _t in log[:-1] if k == "advance")
    assert all(isinstance(m, Moment) for k, m, _t in log if k != "advance")
    n = len(plan5.task.subtasks)
    for _k, m, t in (e for e in log if isinstance(e[1], Moment)):
        assert (m.trigger, m.tick, m.time, m.stage, m.completed) == ("verify", report.ticks, t, n, tuple(range(n)))
        assert m.running is None  # every action has finished
    verified = [e for e in report.events if e.kind == "stage" and e.detail == "verified: every goal holds"]
    assert [e.stage for e in verified] == [n]


def test_ticks_tell_the_plant_the_tick_time_stage_and_running_action(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    plant = Watched(domain, scene)
    report = execute(plan5, plant, domain, scene, ExecutorConfig(tick_hz=4.0, sample_every=1))
    sampled = [e.detail for e in report.events if e.kind == "tick"]
    assert len(sampled) == report.ticks and any(d.startswith("root RUNNING; running pick_up(") for d in sampled)
    ticks = [(m, t) for k, m, t in plant.log if k == "perceive" and isinstance(m, Moment) and m.trigger == "tick"]
    assert len(ticks) == report.ticks
    assert [m.tick for m, _t in ticks] == list(range(report.ticks))  # before the tick it is about
    assert all(m.time == t for m, t in ticks)
    assert [m.completed for m, _t in ticks] == sorted(m.completed for m, _t in ticks)
    assert {m.completed for m, _t in ticks} == {tuple(range(i)) for i in range(len(plan5.task.subtasks))}
    done = [m.running for k, m, _t in plant.log if isinstance(m, Moment) and m.trigger == "action_done"]
    assert done and None not in done  # the disturber is told which action just succeeded
    statuses = [e for e in report.events if e.kind == "status"]
    assert statuses and all(
        e.stage is not None and " @ " in e.detail and not e.detail.endswith(" @ None") for e in statuses
    )


def test_a_goal_undone_after_the_last_stage_rolls_back_to_the_earliest_one(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    first = plan5.task.subtasks[0]
    fired: list[bool] = []

    def pull_first_at_the_end(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        if not fired and moment.trigger == "verify":
            fired.append(True)
            world.remove(f"is_inserted_to({first.part}, {first.target})", f"pose_is_known({first.part})")
            return (Disturbance(type="III", part=first.part, stage=0, detail="pulled off"),)
        return ()

    report = execute(plan5, SymbolicPlant(domain, scene, disturber=pull_first_at_the_end), domain, scene)
    assert report.success and (report.disturbances, report.recovered) == (1, 1)
    rollbacks = [e.detail for e in report.events if e.kind == "rollback"]
    assert rollbacks == [f"is_inserted_to({first.part}, {first.target}) violated: back to stage 0"]


def test_a_disturbance_is_recovered_when_its_stages_goal_holds_at_the_end(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    n = len(plan5.task.subtasks)
    whole = execute(plan5, SymbolicPlant(domain, scene), domain, scene)
    first_done = next(e.tick for e in whole.events if e.kind == "stage" and e.detail.startswith("done 0"))

    def report_three(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        if moment.trigger == "stage_start" and moment.stage == 0:
            return tuple(Disturbance(type="I", part="gear1", stage=s, detail="noted") for s in (0, None, n))
        return ()

    plant = SymbolicPlant(domain, scene, disturber=report_three)
    report = execute(plan5, plant, domain, scene, ExecutorConfig(max_ticks=first_done + 1))
    assert not report.success and report.completed >= 1 and report.disturbances == 3
    assert report.recovered == 1  # stage 0's goal holds; the other two follow the run, which failed


def test_a_disturbance_is_traced_with_its_stage_and_the_time_it_cost_is_profiled(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    def note(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        if moment.trigger == "stage_start" and moment.stage == 1:
            return (
                Disturbance(type="III", part="gear1", stage=0, detail="nudged"),
                Disturbance(type="I", part="gear3", stage=None, detail="dropped nearby"),
            )
        return ()

    profile = Profile()
    report = execute(plan5, SymbolicPlant(domain, scene, disturber=note), domain, scene, profile=profile)
    traced = [(e.detail, e.stage) for e in report.events if e.kind == "disturbance"]
    assert traced == [("III: gear1 (part of stage 0); nudged", 1), ("I: gear3; dropped nearby", 1)]
    assert all(0 <= profile.seconds[k] <= report.wall_time_s for k in ("disturb", "perceive", "bt"))


def test_the_goals_guarding_a_stage_come_from_the_domain_not_the_shape_of_earlier_subtrees(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    unit = plan5.subtrees[0]
    assert isinstance(unit, Selector) and isinstance(unit.children[0], Condition)
    bare = plan5.model_copy(update={"subtrees": (unit.children[1], *plan5.subtrees[1:])})  # no goal check at its root
    report = execute(bare, SymbolicPlant(domain, scene), domain, scene)
    assert report.success, report.reason


def test_a_failure_names_the_node_that_failed(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    bogus = Action(action="weld", args=("panda",))  # no such action: the symbolic world fails it
    broken = plan5.model_copy(update={"subtrees": (bogus, *plan5.subtrees[1:])})
    first = plan5.task.subtasks[0]
    report = execute(broken, SymbolicPlant(domain, scene, disturber=_pull_off_at_stage(first, 3)), domain, scene)
    assert report.success, report.reason
    replans = [e.detail for e in report.events if e.kind == "replan"]
    assert " (weld(panda)): " in replans[0]
    reason = replans[0].split(" (weld(panda)): ", 1)[1]  # what the action said, in its status event too
    failed = [e.detail for e in report.events if e.kind == "status" and e.detail.startswith("failure weld(panda) @ ")]
    assert failed and failed[0].endswith(f": {reason}")
    assert f" (is_inserted_to({first.part}, {first.target}))" in replans[1]  # r_0, undone at stage 3


def _pull_off_at_stage(subtask: Subtask, stage: int) -> SymbolicDisturber:
    def pull(moment: Moment, world: SymbolicWorld) -> tuple[Disturbance, ...]:
        if not fired and moment.trigger == "stage_start" and moment.stage == stage:
            fired.append(True)
            world.remove(goal, f"pose_is_known({subtask.part})")
            return (Disturbance(type="III", part=subtask.part, stage=0, detail="pulled off"),)
        return ()

    goal, fired = Fact.parse(f"is_inserted_to({subtask.part}, {subtask.target})"), []
    return pull


class Observer:
    """A TickObserver that records what it is shown (Groot2's view of the run)."""

    def __init__(self) -> None:
        self.stages: list[tuple[str, BTPlan, int, Domain]] = []
        self.ticks: list[tuple[WorldState, Action | None]] = []

    def stage(self, tree: py_trees.behaviour.Behaviour, plan: BTPlan, stage: int, domain: Domain) -> None:
        self.stages.append((tree.name, plan, stage, domain))

    def ticked(self, belief: Callable[[], WorldState], running: Action | None) -> None:
        self.ticks.append((belief(), running))


def test_an_observer_sees_each_stage_s_tree_and_every_tick(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    observer, profile = Observer(), Profile()
    plant = SymbolicPlant(domain, scene)
    report = execute(plan5, plant, domain, scene, observer=observer, profile=profile)
    n = len(plan5.task.subtasks)
    assert [(name, stage) for name, _p, stage, _d in observer.stages] == [(f"stage_{i}", i) for i in range(n)]
    assert all(p == plan5 and d == domain for _n, p, _s, d in observer.stages)
    assert len(observer.ticks) == report.ticks
    assert observer.ticks[-1][0] == plant.belief()  # ω^t as the tick left it
    assert any(running is not None for _b, running in observer.ticks)
    assert 0 <= profile.seconds["observer"] <= report.wall_time_s
