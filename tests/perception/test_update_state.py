"""UpdateState: each of the three rules on its own (synthetic M1/M2), then all of them on the real render."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from perception.masks import InstanceFrame, InstanceMask
from perception.pose import PoseEstimate
from perception.runtime import PerceptionConfig, PerceptionRuntime
from perception.tracker import MaskObservation, ObjectTrack
from perception.update_state import (
    RuleMemory,
    UpdateRules,
    pose_consistency,
    position_invariance,
    relation_validity,
    update_memory,
    update_state,
)
from schemas.bt import Action
from schemas.scene import Pose, Scene
from schemas.world import Fact, WorldState
from sim.parts import height, support_top
from sim.world import SimWorld
from specs import load_scene

RULES = UpdateRules(confirm_frames=1)  # the rules one frame at a time; the debounce has its own test
F = Fact.parse


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


def pos(scene: Scene, name: str, dz: float = 0.0, dx: float = 0.0, dy: float = 0.0) -> tuple[float, float, float]:
    x, y, z = scene.object(name).pose.position
    return (x + dx, y + dy, z + dz)


def on_shaft(scene: Scene, shaft: str, dx: float = 0.0, dz: float = 0.0) -> tuple[float, float, float]:
    """Where a part rests when inserted on ``shaft`` down to the base plate."""
    base = scene.object("base_plate")
    return pos(scene, shaft, dz=-pos(scene, shaft)[2] + base.pose.position[2] + height(base) + dz, dx=dx)


def est(
    name: str, p: tuple[float, float, float], *, yaw: float = 0.0, t: float = 1.0, c: float = 1.0, arc: float = 0.9
) -> PoseEstimate:
    """A synthetic M2 estimate: gears as from a rim fit seeing ``arc`` of the rim, plates from the top's centroid."""
    gear = name != "cover_plate"
    return PoseEstimate(
        name=name,
        pose=Pose(position=p, yaw=yaw),
        t=t,
        points=200,
        completeness=c,
        top_z=p[2],
        fit="circle" if gear else "centroid",
        arc=arc if gear else 0.0,
        round=gear,
    )


_PIX = np.zeros((4, 4), bool)
_MASK = InstanceMask(number=1, pixels=_PIX, area=1, centroid=(0.0, 0.0), depth=0.8, bbox=(0, 0, 1, 1))


def obs(t: float, seen: dict[str, float]) -> MaskObservation:
    """M1 where each object was last seen at the given time (seen now when that time is ``t``)."""
    frame = InstanceFrame(t=t, masks=(), depth=np.zeros((4, 4), np.float32))
    tracks = {n: ObjectTrack(n, _MASK if ts == t else None, _MASK, ts, lost=ts != t) for n, ts in seen.items()}
    return MaskObservation(t=t, frame=frame, tracks=tracks)


# ---------------------------------------------------------------- rule 1: position invariance
def test_rule1_moved_object_loses_pose_and_position_relations(scene: Scene) -> None:
    state = WorldState(
        facts=(
            F("pose_is_known(gear1)"),
            F("is_inserted_to(gear1, shaft1)"),
            F("pose_is_known(compound_gear)"),
            F("is_inserted_to(compound_gear, shaft2)"),
            F("hold(panda, parallel_gripper)"),
        )
    )
    g1, cg = on_shaft(scene, "shaft1"), on_shaft(scene, "shaft2")
    memory = RuleMemory(anchors={"gear1": g1, "compound_gear": cg})
    pulled = (g1[0], g1[1], g1[2] + 0.09)  # disturbance III: pulled off its shaft
    out = position_invariance(
        state, {"gear1": est("gear1", pulled), "compound_gear": est("compound_gear", cg)}, memory, RULES
    )
    assert not out.holds(F("pose_is_known(gear1)")) and not out.holds(F("is_inserted_to(gear1, shaft1)"))
    assert out.holds(F("pose_is_known(compound_gear)")) and out.holds(F("is_inserted_to(compound_gear, shaft2)"))
    assert out.holds(F("hold(panda, parallel_gripper)"))


def test_rule1_spares_the_action_objects_small_moves_and_untrusted_views(scene: Scene) -> None:
    state = WorldState(facts=(F("pose_is_known(gear2)"),))
    home = pos(scene, "gear2")
    memory = RuleMemory(anchors={"gear2": home})
    moved = est("gear2", pos(scene, "gear2", dx=0.05))
    assert position_invariance(state, {"gear2": moved}, memory, RULES, involved={"gear2"}) == state
    small = est("gear2", pos(scene, "gear2", dx=0.01))
    assert position_invariance(state, {"gear2": small}, memory, RULES) == state
    half_hidden = est("gear2", pos(scene, "gear2", dx=0.05), c=0.3, arc=0.2)
    assert position_invariance(state, {"gear2": half_hidden}, memory, RULES) == state
    assert position_invariance(state, {"gear2": None}, memory, RULES) == state  # unseen: assumed still
    assert not position_invariance(state, {"gear2": moved}, memory, RULES).holds(F("pose_is_known(gear2)"))


# ---------------------------------------------------------------- rule 2: relation validity
def test_rule2_contradicted_insertion_is_removed_with_hysteresis(scene: Scene) -> None:
    state = WorldState(facts=(F("is_inserted_to(gear1, shaft1)"),))
    memory = RuleMemory()

    def check(p: tuple[float, float, float]) -> bool:
        return relation_validity(state, {"gear1": est("gear1", p)}, memory, scene, RULES).holds(
            F("is_inserted_to(gear1, shaft1)")
        )

    assert check(on_shaft(scene, "shaft1"))
    assert check(on_shaft(scene, "shaft1", dx=0.006))  # within the keep tolerance
    assert not check(on_shaft(scene, "shaft1", dx=0.02))  # beside the shaft
    top = pos(scene, "shaft1")[2] + height(scene.object("shaft1"))
    assert not check((*on_shaft(scene, "shaft1")[:2], top + 0.01))  # above the shaft's top
    fresh = WorldState()
    seen = {"gear1": est("gear1", on_shaft(scene, "shaft1", dx=0.006))}
    assert not relation_validity(fresh, seen, memory, scene, RULES).holds(F("is_inserted_to(gear1, shaft1)"))


def test_rule2_adds_newly_observed_relations_only_for_idle_parts(scene: Scene) -> None:
    state = WorldState(facts=(F("hold(parallel_gripper, gear2)"),))
    seen = {"gear3": est("gear3", on_shaft(scene, "shaft3")), "gear2": est("gear2", on_shaft(scene, "shaft2"))}
    out = relation_validity(state, seen, RuleMemory(), scene, RULES)
    assert out.holds(F("is_inserted_to(gear3, shaft3)"))
    assert not out.holds(F("is_inserted_to(gear2, shaft2)"))  # held: the insert skill is still running
    busy = relation_validity(state, seen, RuleMemory(), scene, RULES, involved={"gear3"})
    assert not busy.holds(F("is_inserted_to(gear3, shaft3)"))
    off = relation_validity(state, seen, RuleMemory(), scene, UpdateRules(add_relations=False))
    assert not off.holds(F("is_inserted_to(gear3, shaft3)"))


def test_rule2_placement_and_engagement_geometry(scene: Scene) -> None:
    base = scene.object("base_plate")
    rest = (base.pose.position[0], base.pose.position[1], base.pose.position[2] + support_top(base))
    placed = WorldState(facts=(F("is_placed_on(cover_plate, base_plate)"),))
    good = {"cover_plate": est("cover_plate", rest)}
    assert relation_validity(placed, good, RuleMemory(), scene, RULES) == placed
    turned = {"cover_plate": est("cover_plate", rest, yaw=0.5)}
    assert not relation_validity(placed, turned, RuleMemory(), scene, RULES).holds(
        F("is_placed_on(cover_plate, base_plate)")
    )
    cg = on_shaft(scene, "shaft2")
    compound = est("compound_gear", cg)
    engaged = WorldState(facts=(F("is_engaged_with(gear2, compound_gear)"),))
    stacked = (cg[0], cg[1], cg[2] + height(scene.object("compound_gear")))
    fact = F("is_engaged_with(gear2, compound_gear)")
    both = {"gear2": est("gear2", stacked), "compound_gear": compound}
    assert relation_validity(engaged, both, RuleMemory(), scene, RULES).holds(fact)
    r_mesh = scene.object("compound_gear").geometry.radius + scene.object("gear2").geometry.radius  # type: ignore[union-attr]
    beside = {"gear2": est("gear2", (cg[0], cg[1] - r_mesh, cg[2])), "compound_gear": compound}
    assert relation_validity(engaged, beside, RuleMemory(), scene, RULES).holds(fact)  # meshing side by side
    fallen = {"gear2": est("gear2", pos(scene, "gear2")), "compound_gear": compound}
    assert not relation_validity(engaged, fallen, RuleMemory(), scene, RULES).holds(fact)
    # the target's pose may come from memory when it is not estimated this frame
    remembered = RuleMemory(previous={"compound_gear": compound})
    assert relation_validity(engaged, {"gear2": est("gear2", stacked)}, remembered, scene, RULES).holds(fact)
    assert relation_validity(engaged, {"gear2": est("gear2", stacked)}, RuleMemory(), scene, RULES).holds(fact)


# ---------------------------------------------------------------- rule 3: pose consistency
def test_rule3_lost_action_part_loses_pose_after_grace(scene: Scene) -> None:
    state = WorldState(facts=(F("pose_is_known(gear2)"), F("pose_is_known(gear3)")))
    memory = RuleMemory(anchors={"gear2": pos(scene, "gear2")})
    involved = {"gear2"}
    brief = obs(1.0, {"gear2": 0.8, "gear3": 0.0})
    assert pose_consistency(state, brief, {"gear2": None}, memory, RULES, involved=involved) == state
    long = obs(1.0, {"gear2": 0.3, "gear3": 0.0})
    out = pose_consistency(state, long, {"gear2": None}, memory, RULES, involved=involved)
    assert not out.holds(F("pose_is_known(gear2)"))
    assert out.holds(F("pose_is_known(gear3)"))  # not in the action: rule 3 leaves it alone
    carried = pose_consistency(state, long, {"gear2": None}, memory, RULES, involved=involved, moving={"gear2"})
    assert carried == state  # the fingers hide a carried part; that is no loss


def test_rule3_jump_of_a_resting_action_part(scene: Scene) -> None:
    state = WorldState(facts=(F("pose_is_known(gear2)"),))
    memory = RuleMemory(anchors={"gear2": pos(scene, "gear2")})
    m1 = obs(1.0, {"gear2": 1.0})
    pushed = {"gear2": est("gear2", pos(scene, "gear2", dx=0.03))}  # disturbance I
    assert not pose_consistency(state, m1, pushed, memory, RULES, involved={"gear2"}).holds(F("pose_is_known(gear2)"))
    jitter = {"gear2": est("gear2", pos(scene, "gear2", dx=0.005))}
    assert pose_consistency(state, m1, jitter, memory, RULES, involved={"gear2"}) == state
    lifted = {"gear2": est("gear2", pos(scene, "gear2", dz=0.05))}  # a lift is no horizontal jump
    assert pose_consistency(state, m1, lifted, memory, RULES, involved={"gear2"}) == state


def test_rule3_carried_part_may_move_fast_but_not_teleport(scene: Scene) -> None:
    state = WorldState(facts=(F("pose_is_known(gear2)"), F("hold(parallel_gripper, gear2)")))
    prev = est("gear2", pos(scene, "gear2"), t=0.9)
    memory = RuleMemory(anchors={"gear2": prev.pose.position}, previous={"gear2": prev})
    m1 = obs(1.0, {"gear2": 1.0})
    carried = {"gear2": est("gear2", pos(scene, "gear2", dx=0.05))}  # 0.5 m/s
    assert pose_consistency(state, m1, carried, memory, RULES, involved={"gear2"}) == state
    teleported = {"gear2": est("gear2", pos(scene, "gear2", dx=0.3))}
    out = pose_consistency(state, m1, teleported, memory, RULES, involved={"gear2"})
    assert not out.holds(F("pose_is_known(gear2)"))


# ---------------------------------------------------------------- composition and memory
def test_update_state_and_memory_compose(scene: Scene) -> None:
    state = WorldState(facts=(F("pose_is_known(gear1)"), F("is_inserted_to(gear1, shaft1)"), F("pose_is_known(gear2)")))
    g1 = on_shaft(scene, "shaft1")
    memory = RuleMemory(anchors={"gear1": g1, "gear2": pos(scene, "gear2")})
    action = Action(action="pick_up", args=("panda", "parallel_gripper", "gear2"))
    m1 = obs(1.0, {"gear1": 1.0, "gear2": 0.2})
    m2 = {"gear1": est("gear1", (g1[0], g1[1], g1[2] + 0.1)), "gear2": None}
    out = update_state(state, action, m1, m2, scene=scene, memory=memory, rules=RULES)
    assert out == WorldState()  # rule 1 took gear1's facts, rule 3 gear2's pose
    new = update_memory(memory, state, out, action, m2, scene, RULES)
    assert new.anchors["gear1"] == m2["gear1"].pose.position  # re-anchored where it now is
    assert new.anchors["gear2"] == memory.anchors["gear2"]
    held = WorldState(facts=(F("hold(parallel_gripper, gear2)"),))
    lifted = {"gear2": est("gear2", pos(scene, "gear2", dz=0.05))}
    follow = update_memory(memory, held, held, action, lifted, scene, RULES)
    assert follow.anchors["gear2"] == pos(scene, "gear2", dz=0.05)  # anchors follow what the robot carries


def test_rules_1_and_2_need_evidence_in_consecutive_frames(scene: Scene) -> None:
    rules = UpdateRules()  # confirm_frames = 2
    g1 = on_shaft(scene, "shaft1")
    state = WorldState(facts=(F("pose_is_known(gear1)"), F("is_inserted_to(gear1, shaft1)")))
    memory = RuleMemory(anchors={"gear1": g1})
    m1 = obs(1.0, {"gear1": 1.0})
    away = {"gear1": est("gear1", (g1[0] - 0.1, g1[1], 0.0))}
    home = {"gear1": est("gear1", g1)}

    def frame(state: WorldState, memory: RuleMemory, m2: dict) -> tuple[WorldState, RuleMemory]:
        new = update_state(state, None, m1, m2, scene=scene, memory=memory, rules=rules)
        return new, update_memory(memory, state, new, None, m2, scene, rules)

    once, memory1 = frame(state, memory, away)
    assert once == state  # one frame of a moved, contradicted gear: nothing yet
    assert memory1.strikes == {"moved:gear1": 1, "contradicted:is_inserted_to(gear1, shaft1)": 1}
    assert memory1.anchors["gear1"] == g1  # the anchor waits for the move to be confirmed
    glitch, memory2 = frame(once, memory1, home)
    assert glitch == state and memory2.strikes == {}  # it was a glitch: the strikes reset
    _, memory3 = frame(glitch, memory2, away)
    twice, memory4 = frame(glitch, memory3, away)
    assert twice == WorldState()  # two frames in a row: rule 1 (and 2) act
    assert memory4.anchors["gear1"] == away["gear1"].pose.position


# ---------------------------------------------------------------- the rules on the real render
@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    w = SimWorld()
    yield w
    w.close()


def test_rules_on_the_render_keep_then_drop_a_pulled_insertion(world: SimWorld, scene: Scene) -> None:
    world.reset()
    rt = PerceptionRuntime(world, config=PerceptionConfig(seed=8))
    start, goal = world.body_pose("gear1")[0], np.asarray(on_shaft(world.scene, "shaft1"))
    for a in np.linspace(0, 1, 12)[1:]:  # carried onto the shaft (tracked frame by frame)
        world.set_body_pose("gear1", start + (goal - start) * a)
        rt.observe()
    world.step_physics(50)
    state = WorldState(facts=(F("pose_is_known(gear1)"), F("is_inserted_to(gear1, shaft1)")))
    action = Action(action="pick_up", args=("panda", "parallel_gripper", "gear3"))
    assert rt.retrieve_pose("gear1") is not None
    for _ in range(10):
        world.step_physics(50)
        state = rt.update_state(state, action, now=world.time)
    assert state.holds(F("is_inserted_to(gear1, shaft1)")) and state.holds(F("pose_is_known(gear1)"))
    world.set_body_pose("gear1", goal + np.array([-0.12, 0.0, 0.0]))  # disturbance III: pulled off, laid down
    for _ in range(3):
        world.step_physics(50)
        state = rt.update_state(state, action, now=world.time)
    assert not state.holds(F("is_inserted_to(gear1, shaft1)"))
    assert not state.holds(F("pose_is_known(gear1)"))
    rt.close()
