"""Rule 1's negative evidence on the real render: the depth looks through the place a part left."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from perception.runtime import PerceptionConfig, PerceptionRuntime
from perception.vacancy import face_points, looks_through
from schemas.bt import Action
from schemas.world import Fact, WorldState
from sim.parts import height
from sim.world import SimWorld

F = Fact.parse


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    w = SimWorld()
    yield w
    w.close()


def _on_shaft1(world: SimWorld) -> np.ndarray:
    x, y, _ = world.scene.object("shaft1").pose.position
    base = world.scene.object("base_plate")
    return np.array([x, y, base.pose.position[2] + height(base)])


def test_a_part_gone_from_view_loses_its_facts_a_hidden_one_keeps_them(world: SimWorld) -> None:
    world.reset()
    rt = PerceptionRuntime(world, config=PerceptionConfig.noiseless(seed=4))
    start, goal = world.body_pose("gear1")[0], _on_shaft1(world)
    for a in np.linspace(0, 1, 12)[1:]:  # carried onto the shaft, tracked frame by frame
        world.set_body_pose("gear1", start + (goal - start) * a)
        rt.observe()
    world.step_physics(50)
    assert rt.retrieve_pose("gear1") is not None
    obj = world.scene.object("gear1")
    state = WorldState(facts=(F("pose_is_known(gear1)"), F("is_inserted_to(gear1, shaft1)")))
    action = Action(action="pick_up", args=("panda", "parallel_gripper", "gear3"))
    for _ in range(3):
        state = rt.update_state(state, action, now=world.time)
    seen = rt.memory.previous["gear1"]
    frame, _ = rt.frame(errors=False)
    assert looks_through(obj, seen, frame.depth, rt.camera) is False  # it is there
    # something 10 cm in front of its top face (a hand): hidden, not gone
    uv = np.floor(rt.camera.project(face_points(obj, seen))).astype(int)
    hidden = frame.depth.copy()
    for u, v in uv:
        hidden[max(0, v - 2) : v + 3, max(0, u - 2) : u + 3] -= 0.10
    assert looks_through(obj, seen, hidden, rt.camera) is False
    # pulled off and carried out of the camera's view: never seen elsewhere, but its place is empty
    world.set_body_pose("gear1", (1.6, 1.6, 0.0))
    frame, _ = rt.frame(errors=False)
    assert looks_through(obj, seen, frame.depth, rt.camera) is True
    for _ in range(3):
        state = rt.update_state(state, action, now=world.time)
    assert rt.tracker.update(rt.frame()[0]).lost("gear1")
    assert not state.holds(F("is_inserted_to(gear1, shaft1)")) and not state.holds(F("pose_is_known(gear1)"))
    rt.close()
