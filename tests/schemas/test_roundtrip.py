"""Every contract survives JSON and rejects unknown fields."""

from __future__ import annotations

from datetime import UTC, datetime

import pytest
from pydantic import BaseModel, TypeAdapter, ValidationError

import schemas as s
from specs import load_assembly, load_domain, load_pipeline, load_scene


def _values() -> list[BaseModel]:
    tree = s.Selector(
        children=(
            s.Condition(predicate="is_inserted_to", args=("gear1", "shaft1")),
            s.Sequence(
                children=(
                    s.Condition(predicate="hold", args=("wide_gripper", "gear1")),
                    s.Action(action="insert", args=("wide_gripper", "gear1", "shaft1")),
                )
            ),
        )
    )
    task = s.TaskPlan(
        subtasks=(s.Subtask(skill="insert", part="gear1", target="shaft1"),),
        constraints=(s.Constraint(predicate="can_insert_to", o1="gear1", o2="shaft1"),),
        language="en",
    )
    return [
        load_domain(),
        load_scene(),
        load_assembly("gearset_5"),
        load_pipeline(),
        task,
        s.BTPlan(task=task, subtrees=(tree,), states=(s.WorldState(), s.WorldState(facts=(s.Fact.parse("a(b)"),)))),
        s.Transcript(language="de", segments=(s.Segment(start=0.0, end=1.5, text="Stecke das Zahnrad"),)),
        s.KeyFrame(index=3, time_s=0.1, source="auto", png=b"\x89PNG\x00\xff"),
        s.Review(stage="interpret", approved=False, feedback="drop the last step", time=datetime.now(UTC)),
        s.ExecutionReport(
            success=True,
            subtasks=5,
            completed=5,
            disturbances=1,
            recovered=1,
            sim_time_s=3,
            wall_time_s=1,
            ticks=30,
            events=(s.ExecutionEvent(t=0.1, tick=1, kind="disturbance", detail="I"),),
        ),
        s.MatchResult(pairs=(s.MaskMatch(mask=1, name="gear1"), s.MaskMatch(mask=2, name="gear2")), matcher="learned"),
    ]


@pytest.mark.parametrize("value", _values(), ids=lambda v: type(v).__name__)
def test_json_round_trip_is_identity(value: BaseModel) -> None:
    assert type(value).model_validate_json(value.model_dump_json()) == value


def test_bt_union_round_trips_through_the_discriminator() -> None:
    tree = s.Sequence(children=(s.Condition(predicate="p"), s.Selector(children=(s.Action(action="a", args=("x",)),))))
    adapter: TypeAdapter[s.BTNode] = TypeAdapter(s.BTNode)
    assert adapter.validate_json(adapter.dump_json(tree)) == tree


def test_unknown_fields_are_rejected_and_values_are_frozen() -> None:
    with pytest.raises(ValidationError, match="Extra inputs"):
        s.Subtask(skill="insert", part="gear1", target="shaft1", colour="red")  # type: ignore[call-arg]
    sub = s.Subtask(skill="insert", part="gear1", target="shaft1")
    with pytest.raises(ValidationError):
        sub.part = "gear2"  # type: ignore[misc]


def test_world_state_is_a_sorted_set_and_apply_does_not_mutate() -> None:
    a, b = s.Fact.parse("b(x)"), s.Fact.parse("a(y, z)")
    state = s.WorldState(facts=(a, b, a))
    assert state.facts == (b, a)
    after = state.apply(add=[s.Fact.parse("c()")], delete=[a])
    assert state.holds(a) and not after.holds(a) and after.holds(s.Fact(predicate="c"))


def test_match_result_must_be_one_to_one() -> None:
    with pytest.raises(ValidationError, match="two masks"):
        s.MatchResult(pairs=(s.MaskMatch(mask=1, name="gear1"), s.MaskMatch(mask=2, name="gear1")), matcher="x")


def test_execution_rates() -> None:
    r = s.ExecutionReport(
        success=False, subtasks=5, completed=4, disturbances=0, recovered=0, sim_time_s=1, wall_time_s=1, ticks=1
    )
    assert r.cr == 0.8 and r.drr is None and r.ts == 0.0
