"""Relations from geometry: rules on poses, and a gear that physics slides onto its shaft."""

from __future__ import annotations

import numpy as np
import pytest

from sim.parts import height, support_top
from sim.poses import PoseTuple
from sim.relations import fact, geometric_relations, relations
from sim.world import SimWorld
from specs import load_scene

SCENE = load_scene()
UP = np.array([1.0, 0.0, 0.0, 0.0])


def _poses(**moved: tuple[float, float, float]) -> dict[str, PoseTuple]:
    out = {o.id: (np.array(o.pose.position, float), UP) for o in SCENE.objects}
    for name, pos in moved.items():
        out[name] = (np.array(pos, float), UP)
    return out


def _rel(**moved: tuple[float, float, float]) -> set:
    poses = _poses(**moved)
    return geometric_relations(SCENE, poses.get)


def test_nothing_holds_in_the_initial_scene() -> None:
    assert _rel() == set()


def test_inserted_needs_concentric_and_low() -> None:
    x, y, z = SCENE.object("shaft1").pose.position
    assert fact("is_inserted_to", "gear1", "shaft1") in _rel(gear1=(x + 0.001, y, z))
    assert fact("is_inserted_to", "gear1", "shaft1") not in _rel(gear1=(x + 0.004, y, z))  # off axis
    assert fact("is_inserted_to", "gear1", "shaft1") not in _rel(gear1=(x, y, z + 0.02))  # hanging high


def test_engaged_and_stacked_insertion() -> None:
    x, y, z = SCENE.object("shaft2").pose.position
    top = z + height(SCENE.object("compound_gear"))
    rel = _rel(compound_gear=(x, y, z), gear2=(x, y, top))
    assert fact("is_engaged_with", "gear2", "compound_gear") in rel
    assert fact("is_inserted_to", "gear2", "shaft2") in rel  # resting low: on the stack
    assert fact("is_placed_on", "gear2", "compound_gear") not in rel
    assert fact("is_engaged_with", "gear2", "compound_gear") not in _rel(
        compound_gear=(x, y, z), gear2=(x, y, top + 0.01)
    )


def test_cover_plate_placed_on_the_standoffs() -> None:
    bx, by, bz = SCENE.object("base_plate").pose.position
    on = bz + support_top(SCENE.object("base_plate"))
    assert fact("is_placed_on", "cover_plate", "base_plate") in _rel(cover_plate=(bx, by, on))
    assert fact("is_placed_on", "cover_plate", "base_plate") not in _rel(cover_plate=(bx, by, on + 0.01))


@pytest.fixture(scope="module")
def world() -> SimWorld:
    return SimWorld()


def test_physics_slides_a_dropped_gear_onto_its_shaft(world: SimWorld) -> None:
    x, y, z = SCENE.object("shaft3").pose.position
    world.set_body_pose("gear3", (x + 0.0008, y, z + height(SCENE.object("shaft3")) + 0.005))
    world.step_physics(400)
    pos, _ = world.body_pose("gear3")
    assert pos[2] == pytest.approx(z, abs=0.002)  # it fell down the shaft to the plate
    facts = relations(world.model, world.data, world.scene)
    assert fact("is_inserted_to", "gear3", "shaft3") in facts
    assert fact("hold", "panda", "parallel_gripper") in facts
    assert world.warnings() == {}


def test_a_misaligned_gear_rests_on_the_shaft_top_not_inserted(world: SimWorld) -> None:
    x, y, z = SCENE.object("shaft1").pose.position
    top = z + height(SCENE.object("shaft1"))
    world.set_body_pose("gear2", (x + 0.012, y, top + 0.004))  # the bore misses the shaft
    world.step_physics(300)
    facts = relations(world.model, world.data, world.scene)
    assert fact("is_inserted_to", "gear2", "shaft1") not in facts
