"""The three disturbance types, each with a fixed seed, applied by the external disturber."""

from __future__ import annotations

import numpy as np
import pytest

from sim.disturb import Disturber
from sim.panda import Panda
from sim.parts import height
from sim.poses import GroundTruthPoses
from sim.relations import fact, relations
from sim.world import SimWorld
from skills import SKILLS, SkillState
from specs import load_disturbance, load_scene

SCENE = load_scene()


@pytest.fixture(scope="module")
def world() -> SimWorld:
    return SimWorld()


def test_seed_fixes_the_stage_and_the_landing_spot(world: SimWorld) -> None:
    spec = load_disturbance("II").model_copy(update={"stage": None})
    assert Disturber(spec, 7).stage == Disturber(spec, 7).stage
    assert {Disturber(spec, s).stage for s in range(20)} <= set(range(5))
    world.reset()
    a = Disturber(spec.model_copy(update={"stage": 0}), 3).maybe_apply(world, 0, None, "stage_start")
    world.reset()
    b = Disturber(spec.model_copy(update={"stage": 0}), 3).maybe_apply(world, 0, None, "stage_start")
    assert a is not None and a == b


def test_type_I_moves_the_part_while_the_robot_approaches_and_pick_up_follows_it(world: SimWorld) -> None:
    world.reset()
    robot, poses = Panda(world), GroundTruthPoses(world)
    disturber = Disturber(load_disturbance("I").model_copy(update={"stage": 0}), 11)
    action = ("pick_up", "panda", "parallel_gripper", "gear3")
    skill = SKILLS["pick_up"](robot, poses, *action[1:])
    skill.start()
    assert disturber.maybe_apply(world, 0, action, "stage_start") is None  # not its trigger
    event = None
    for _ in range(3000):
        status = skill.step()
        event = event or disturber.maybe_apply(world, 0, action, skill.phase)
        if status.done:
            break
    assert event is not None and event.type == "I" and event.part == "gear3"
    lo, hi = disturber.spec.displacement_m
    assert lo - 1e-9 <= event.distance <= hi + 1e-9
    assert status.state is SkillState.SUCCESS, status  # the skill re-read the pose and followed the part
    assert fact("hold", "parallel_gripper", "gear3") in relations(world.model, world.data, SCENE)
    assert disturber.maybe_apply(world, 0, action, "approach") is None  # it fires once


def test_type_II_moves_a_part_not_used_yet(world: SimWorld) -> None:
    world.reset()
    x, y, z = SCENE.object("shaft1").pose.position
    world.set_body_pose("gear1", (x, y, z))  # gear1 is used (inserted)
    world.step_physics(200)
    disturber = Disturber(load_disturbance("II").model_copy(update={"stage": 1}), 5)
    event = disturber.maybe_apply(world, 1, ("insert", "parallel_gripper", "gear3", "shaft3"), "stage_start")
    assert event is not None and event.part not in ("gear1", "gear3")
    moved, _ = world.body_pose(event.part)
    assert np.allclose(moved[:2], event.after[:2]) and event.distance >= disturber.spec.displacement_m[0]
    world.step_physics(200)
    assert world.warnings() == {}


def test_type_III_pulls_an_inserted_part_off_its_shaft(world: SimWorld) -> None:
    world.reset()
    x, y, z = SCENE.object("shaft3").pose.position
    world.set_body_pose("gear3", (x, y, z + height(SCENE.object("shaft3")) + 0.003))
    world.step_physics(300)
    assert fact("is_inserted_to", "gear3", "shaft3") in relations(world.model, world.data, SCENE)
    disturber = Disturber(load_disturbance("III").model_copy(update={"stage": 2}), 2)
    assert disturber.maybe_apply(world, 1, None, "stage_start") is None  # another stage
    event = disturber.maybe_apply(world, 2, ("pick_up", "panda", "parallel_gripper", "gear2"), "stage_start")
    assert event is not None and event.type == "III" and event.part == "gear3"
    world.step_physics(300)
    facts = relations(world.model, world.data, SCENE)
    assert fact("is_inserted_to", "gear3", "shaft3") not in facts
    assert world.body_pose("gear3")[0][2] < 0.005  # on the table


def test_parts_land_where_the_robot_can_reach_them_top_down(world: SimWorld) -> None:
    from sim.disturb import REACH_XY

    spec = load_disturbance("II").model_copy(update={"stage": 0, "displacement_m": (0.04, 0.30)})
    landed = []
    for seed in range(40):
        world.reset()
        event = Disturber(spec, seed).maybe_apply(world, 0, None, "stage_start")
        assert event is not None
        landed.append(float(np.hypot(event.after[0], event.after[1])))
    assert REACH_XY[0] <= min(landed) and max(landed) <= REACH_XY[1]
    assert min(landed) < REACH_XY[0] + 0.1  # the spots reach close to the inner bound: the bound acts
