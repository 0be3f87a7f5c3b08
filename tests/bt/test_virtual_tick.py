"""Virtual tick: never mutates ω, tick bound, trace; reactivity on the symbolic world."""

from __future__ import annotations

from bt import Outcome, SymbolicWorld, extend, goal_of, virtual_tick
from schemas import BTPlan, Domain, Fact, Scene, WorldState


def test_reaches_the_goal_without_touching_the_callers_state(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    before = plan5.states[0]
    snapshot = before.model_dump()
    status, after, trace = virtual_tick(plan5.subtrees[0], before, domain, scene)
    assert status is Outcome.SUCCESS
    assert after.holds(Fact.parse("is_inserted_to(gear1, shaft1)"))
    assert before.model_dump() == snapshot and not before.holds(Fact.parse("is_inserted_to(gear1, shaft1)"))
    started = [str(e.action.action) for e in trace.events if e.event == "start"]
    assert started == ["change_tool", "retrieve_pose", "pick_up", "insert"]
    assert trace.failed is None and trace.ticks >= 1


def test_tick_bound_reports_running(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    status, _after, trace = virtual_tick(
        plan5.subtrees[0], plan5.states[0], domain, scene, max_ticks=3, ticks_per_action=5
    )
    assert status is Outcome.RUNNING
    assert trace.ticks == 3
    assert trace.events[-1].event == "halt"  # what still ran at the bound was halted


def test_lost_pose_mid_action_is_recovered_and_the_subtask_succeeds(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    """A pose becomes unknown while pick_up runs: pick_up is halted, the pose re-estimated, pick_up resumes."""
    lost: list[int] = []

    def disturb(tick: int, world: SymbolicWorld) -> None:
        if not lost and any(a.action == "pick_up" for a in world.running):
            world.remove("pose_is_known(gear1)")
            lost.append(tick)

    status, after, trace = virtual_tick(
        plan5.subtrees[0], plan5.states[0], domain, scene, ticks_per_action=3, disturb=disturb
    )
    assert status is Outcome.SUCCESS
    assert after.holds(goal_of(plan5.task.subtasks[0], domain))
    sequence = [(e.event, e.action.action) for e in trace.events]
    i = sequence.index(("halt", "pick_up"))
    assert trace.events[i].tick == lost[0]  # halted in the very tick the pose was lost
    assert sequence[:i] == [
        ("start", "change_tool"), ("success", "change_tool"),
        ("start", "retrieve_pose"), ("success", "retrieve_pose"),
        ("start", "pick_up"), ("start", "retrieve_pose"),
    ]  # fmt: skip
    assert sequence[i + 1 :] == [
        ("success", "retrieve_pose"),
        ("start", "pick_up"), ("success", "pick_up"),
        ("start", "insert"), ("success", "insert"),
    ]  # fmt: skip


def test_removed_earlier_relation_fails_the_extended_tree_at_that_condition(
    plan5: BTPlan, domain: Domain, scene: Scene
) -> None:
    """compound_gear is knocked off shaft2 during stage 3: the extended tree fails at r_1 and says so."""
    tree = extend(plan5, 3, domain)

    def disturb(tick: int, world: SymbolicWorld) -> None:
        if tick == 4:
            world.remove("is_inserted_to(compound_gear, shaft2)")

    status, after, trace = virtual_tick(tree, plan5.states[3], domain, scene, ticks_per_action=3, disturb=disturb)
    assert status is Outcome.FAILURE
    assert trace.failed is not None
    assert trace.failed.stage == 1
    assert trace.failed.path == "root/1"
    assert trace.failed.node.model_dump() == {
        "kind": "condition",
        "predicate": "is_inserted_to",
        "args": ("compound_gear", "shaft2"),
    }
    assert trace.events[-1].event == "halt" and trace.events[-1].tick == 4  # the running action of b_3 was halted
    assert not after.holds(goal_of(plan5.task.subtasks[3], domain))


def test_failure_inside_the_subtree_has_no_stage(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    tree = extend(plan5, 1, domain)
    state = WorldState(facts=tuple(f for f in plan5.states[1].facts if f.predicate != "is_empty"))  # grippers full
    status, _, trace = virtual_tick(tree, state, domain, scene)
    assert status is Outcome.FAILURE
    assert trace.failed is not None and trace.failed.stage is None
    assert trace.failed.path.startswith("root/1/")  # inside b_1
    assert trace.failed.node.kind == "condition" and trace.failed.node.predicate == "is_empty"
