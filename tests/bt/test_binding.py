"""bt.binding on hand-made actions over the gearset scene: when a goal atom unifies with an effect (predicate, arity,
constants, kinds, a parameter used twice), and how a parameter no fact binds gets the robot or the first object of
its kind, or a refusal naming what is missing."""

from __future__ import annotations

import pytest

from bt.binding import complete, unify
from bt.errors import BTError
from schemas import Domain, Fact, Scene
from schemas.domain import ActionDef, Parameter

PART = Parameter(name="part", kinds=("part",))
OTHER = Parameter(name="other", kinds=("part",))
TOOL = Parameter(name="tool", kinds=("tool",))
ROBOT = Parameter(name="arm", kinds=("robot",))


def _action(*params: Parameter) -> ActionDef:
    return ActionDef(name="act", params=params, preconditions=(), add=(), delete=(), description="")


def _kinds(scene: Scene) -> dict[str, str]:
    return {o.id: o.kind for o in scene.objects}


def test_unify_binds_each_parameter_from_the_goal(scene: Scene) -> None:
    action = _action(TOOL, PART)
    got = unify(Fact.parse("hold(tool, part)"), Fact.parse("hold(parallel_gripper, gear2)"), action, _kinds(scene))
    assert got == {"tool": "parallel_gripper", "part": "gear2"}


def test_unify_refuses_another_predicate_or_arity(scene: Scene) -> None:
    action = _action(TOOL, PART)
    kinds = _kinds(scene)
    assert unify(Fact.parse("hold(tool, part)"), Fact.parse("held(parallel_gripper, gear2)"), action, kinds) is None
    assert unify(Fact.parse("hold(tool, part)"), Fact.parse("hold(parallel_gripper)"), action, kinds) is None


def test_a_constant_must_match_and_the_parameters_after_it_are_still_bound(scene: Scene) -> None:
    action = _action(PART)
    kinds = _kinds(scene)
    atom = Fact.parse("hold(parallel_gripper, part)")
    assert unify(atom, Fact.parse("hold(parallel_gripper, gear2)"), action, kinds) == {"part": "gear2"}
    assert unify(atom, Fact.parse("hold(wide_gripper, gear2)"), action, kinds) is None


def test_a_value_of_the_wrong_kind_or_a_parameter_with_two_values_does_not_unify(scene: Scene) -> None:
    kinds = _kinds(scene)
    assert unify(Fact.parse("hold(tool, part)"), Fact.parse("hold(gear2, gear3)"), _action(TOOL, PART), kinds) is None
    twice = Fact.parse("touch(part, part)")
    assert unify(twice, Fact.parse("touch(gear2, gear3)"), _action(PART), kinds) is None
    assert unify(twice, Fact.parse("touch(gear2, gear2)"), _action(PART), kinds) == {"part": "gear2"}


def test_unbound_parameters_get_the_robot_or_the_first_object_of_their_kind(domain: Domain, scene: Scene) -> None:
    bare = scene.model_copy(update={"constraints": ()})  # nothing relates one object to another
    out = complete(_action(ROBOT, PART, OTHER), {"part": "gear2"}, (), domain, bare)
    parts = sorted(o.id for o in scene.objects if o.kind == "part")
    assert out == {"arm": scene.robot, "part": "gear2", "other": parts[0]}  # the sorted first: deterministic


def test_no_object_of_the_kind_is_a_refusal_naming_it(domain: Domain, scene: Scene) -> None:
    no_parts = scene.model_copy(update={"objects": tuple(o for o in scene.objects if o.kind != "part")})
    message = rf"^no object of kinds \['part'\] in scene {scene.name!r} for parameter 'part'$"
    with pytest.raises(BTError, match=message):
        complete(_action(PART), {}, (), domain, no_parts)
