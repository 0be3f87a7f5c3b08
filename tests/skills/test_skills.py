"""Every skill runs in MuJoCo and leaves the geometry it promises; the 5-step assembly ends assembled.

One world runs the canonical assembly skill by skill (module fixture); each test checks the
geometry recorded right after its skill. A second world checks put_down, retrieve_pose, halt and
the failure reasons.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from schemas.world import Fact
from sim.panda import Panda
from sim.parts import height, support_top
from sim.poses import GroundTruthPoses, PoseTuple
from sim.relations import fact, relations
from sim.world import SimWorld
from skills import SKILLS, SkillState, SkillStatus
from skills.retrieve_pose import LOOK_S, LOOKS
from specs import load_assembly, load_scene

SCENE = load_scene()
TOOL_FOR = {f.args[1]: f.args[0] for f in SCENE.constraints if f.predicate == "can_manipulate"}


@dataclass(frozen=True)
class After:
    """The world right after one skill."""

    action: tuple[str, ...]
    status: SkillStatus
    facts: frozenset[Fact]
    poses: dict[str, PoseTuple]
    tcp: np.ndarray
    mounted: str


def canonical_plan() -> list[tuple[str, ...]]:
    """The gearset_5 assembly as domain actions, tool changes included, in canonical order."""
    plan: list[tuple[str, ...]] = []
    mounted = "parallel_gripper"
    for step in load_assembly("gearset_5").steps:
        tool = TOOL_FOR[step.part]
        if tool != mounted:
            plan.append(("change_tool", "panda", mounted, tool))
            mounted = tool
        plan.append(("pick_up", "panda", tool, step.part))
        if step.skill == "engage":
            plan.append(("engage", tool, step.part, step.target, "shaft2"))
        else:
            plan.append((step.skill, tool, step.part, step.target))
    return plan


@pytest.fixture(scope="module")
def trace() -> list[After]:
    world = SimWorld()
    robot = Panda(world)
    poses = GroundTruthPoses(world)
    out = []
    for action in canonical_plan():
        status = SKILLS[action[0]](robot, poses, *action[1:]).run()
        out.append(
            After(
                action=action,
                status=status,
                facts=frozenset(relations(world.model, world.data, world.scene)),
                poses={o: world.body_pose(o) for o in SCENE.ids("part")},
                tcp=robot.tool_tcp().translation().copy(),
                mounted=robot.mounted,
            )
        )
        if status.state is not SkillState.SUCCESS:
            break
    world.check_warnings()
    return out


def _after(trace: list[After], *action: str) -> After:
    for a in trace:
        if a.action == action:
            assert a.status.state is SkillState.SUCCESS, (a.action, a.status)
            return a
    pytest.fail(f"{action} never ran; trace: {[(a.action, a.status.reason) for a in trace]}")


def test_change_tool_mounts_the_wide_gripper_physically(trace: list[After]) -> None:
    a = _after(trace, "change_tool", "panda", "parallel_gripper", "wide_gripper")
    assert fact("hold", "panda", "wide_gripper") in a.facts
    assert fact("hold", "panda", "parallel_gripper") not in a.facts
    back = _after(trace, "change_tool", "panda", "wide_gripper", "parallel_gripper")
    assert fact("hold", "panda", "parallel_gripper") in back.facts and back.mounted == "parallel_gripper"


def test_pick_up_lifts_the_part_between_the_fingers(trace: list[After]) -> None:
    for part in ("gear1", "compound_gear", "gear2", "gear3", "cover_plate"):
        a = _after(trace, "pick_up", "panda", TOOL_FOR[part], part)
        assert fact("hold", TOOL_FOR[part], part) in a.facts
        assert a.poses[part][0][2] > 0.08, part  # lifted off the table
        assert np.hypot(*(a.poses[part][0][:2] - a.tcp[:2])) < 0.004, part  # centred under the tcp


def test_insert_puts_each_bore_on_its_shaft(trace: list[After]) -> None:
    for part, shaft in (("gear1", "shaft1"), ("compound_gear", "shaft2"), ("gear3", "shaft3")):
        a = _after(trace, "insert", TOOL_FOR[part], part, shaft)
        pos = a.poses[part][0]
        sx, sy, sz = SCENE.object(shaft).pose.position
        assert np.hypot(pos[0] - sx, pos[1] - sy) < 0.0025, part
        assert pos[2] == pytest.approx(sz, abs=0.002), part  # down on the plate
        assert fact("is_inserted_to", part, shaft) in a.facts
        assert not any(f.predicate == "hold" and f.args[1] == part for f in a.facts)


def test_engage_stacks_gear2_on_the_compound_gear(trace: list[After]) -> None:
    a = _after(trace, "engage", "parallel_gripper", "gear2", "compound_gear", "shaft2")
    top = a.poses["compound_gear"][0][2] + height(SCENE.object("compound_gear"))
    assert a.poses["gear2"][0][2] == pytest.approx(top, abs=0.002)
    assert fact("is_engaged_with", "gear2", "compound_gear") in a.facts


def test_place_lays_the_cover_plate_on_its_standoffs(trace: list[After]) -> None:
    a = _after(trace, "place", "wide_gripper", "cover_plate", "base_plate")
    bx, by, bz = SCENE.object("base_plate").pose.position
    pos = a.poses["cover_plate"][0]
    assert np.hypot(pos[0] - bx, pos[1] - by) < 0.003
    assert pos[2] == pytest.approx(bz + support_top(SCENE.object("base_plate")), abs=0.002)
    assert fact("is_placed_on", "cover_plate", "base_plate") in a.facts


def test_the_five_step_assembly_ends_with_every_relation_true(trace: list[After]) -> None:
    assert [a.status.state for a in trace] == [SkillState.SUCCESS] * len(canonical_plan())
    final = trace[-1].facts
    relation_of = {"insert": "is_inserted_to", "engage": "is_engaged_with", "place": "is_placed_on"}
    expected = {fact(relation_of[s.skill], s.part, s.target) for s in load_assembly("gearset_5").steps}
    assert expected <= final, sorted(map(str, expected - final))


# ---------------------------------------------------------------------- the other world


class Shifted:
    """A pose source that is wrong about one object by a fixed offset (a bad estimate), from its
    ``after``-th answer about it on."""

    def __init__(self, world: SimWorld, name: str, offset: tuple[float, float, float], after: int = 0) -> None:
        self.truth = GroundTruthPoses(world)
        self.name, self.offset = name, np.array(offset)
        self.calls, self.after = 0, after

    def pose(self, name: str) -> PoseTuple | None:
        p = self.truth.pose(name)
        if p is None or name != self.name:
            return p
        self.calls += 1
        return p if self.calls <= self.after else (p[0] + self.offset, p[1])


@pytest.fixture(scope="module")
def bench() -> tuple[SimWorld, Panda, GroundTruthPoses]:
    world = SimWorld()
    return world, Panda(world), GroundTruthPoses(world)


def test_put_down_returns_the_part_to_the_table(bench: tuple[SimWorld, Panda, GroundTruthPoses]) -> None:
    world, robot, poses = bench
    assert SKILLS["pick_up"](robot, poses, "panda", "parallel_gripper", "gear3").run().state is SkillState.SUCCESS
    status = SKILLS["put_down"](robot, poses, "parallel_gripper", "gear3").run()
    assert status.state is SkillState.SUCCESS, status
    pos, _quat = world.body_pose("gear3")
    assert np.allclose(pos, SCENE.object("gear3").pose.position, atol=0.003)
    assert robot.held is None
    assert not any(f.predicate == "hold" and f.args[-1] == "gear3" for f in relations(world.model, world.data, SCENE))


def test_retrieve_pose_clears_the_view_and_reports_the_pose(bench: tuple[SimWorld, Panda, GroundTruthPoses]) -> None:
    world, robot, poses = bench
    skill = SKILLS["retrieve_pose"](robot, poses, "gear2")
    assert skill.run().state is SkillState.SUCCESS
    assert skill.result is not None and np.allclose(skill.result[0], world.body_pose("gear2")[0])
    assert robot.tool_tcp().translation()[2] > 0.3  # the hand waits above the workspace


class Unseen:
    """A pose source that cannot see one object for its first ``misses`` looks."""

    def __init__(self, world: SimWorld, name: str, misses: int) -> None:
        self.truth, self.name, self.misses, self.looks = GroundTruthPoses(world), name, misses, 0

    def pose(self, name: str) -> PoseTuple | None:
        if name != self.name:
            return self.truth.pose(name)
        self.looks += 1
        return None if self.looks <= self.misses else self.truth.pose(name)


def test_retrieve_pose_looks_again_before_it_calls_a_part_lost(bench: tuple[SimWorld, Panda, GroundTruthPoses]) -> None:
    world, robot, _poses = bench
    late = Unseen(world, "gear3", misses=LOOKS - 1)  # seen only on the last look
    skill = SKILLS["retrieve_pose"](robot, late, "gear3")
    assert skill.run().state is SkillState.SUCCESS and late.looks == LOOKS
    never = Unseen(world, "gear3", misses=10**6)
    t0 = world.time
    status = SKILLS["retrieve_pose"](robot, never, "gear3").run()
    assert status.reason == "pose_unknown" and f"{LOOKS} looks" in status.detail, status
    assert never.looks == LOOKS and world.time - t0 >= LOOKS * LOOK_S - 1e-6  # the looks are spread in time


def test_pick_up_fails_unreachable_grasp_missed_and_halts(bench: tuple[SimWorld, Panda, GroundTruthPoses]) -> None:
    world, robot, poses = bench
    far = Shifted(world, "gear2", (0.6, 0.0, 0.0))
    assert SKILLS["pick_up"](robot, far, "panda", "parallel_gripper", "gear2").run().reason == "unreachable"
    beside = Shifted(world, "gear2", (0.0, 0.07, 0.0))  # the estimate is 7 cm off: nothing to grasp there
    status = SKILLS["pick_up"](robot, beside, "panda", "parallel_gripper", "gear2").run()
    assert status.reason == "grasp_missed", status
    assert robot.held is None
    skill = SKILLS["pick_up"](robot, poses, "panda", "parallel_gripper", "gear2")
    skill.start()
    for _ in range(20):
        assert skill.step().state is SkillState.RUNNING
    skill.halt()
    before = robot.tool_tcp().translation().copy()
    for _ in range(30):
        robot.control_step(None)
    assert np.linalg.norm(robot.tool_tcp().translation() - before) < 0.003  # halted: it stays put


def test_insert_onto_a_misperceived_shaft_fails_misaligned(bench: tuple[SimWorld, Panda, GroundTruthPoses]) -> None:
    world, robot, poses = bench
    assert SKILLS["pick_up"](robot, poses, "panda", "parallel_gripper", "gear2").run().state is SkillState.SUCCESS
    wrong = Shifted(world, "shaft2", (0.006, 0.0, 0.0))  # 6 mm off: the bore lands on the shaft's end
    status = SKILLS["insert"](robot, wrong, "parallel_gripper", "gear2", "shaft2").run()
    assert status.reason == "misaligned_insertion", status
    assert fact("is_inserted_to", "gear2", "shaft2") not in relations(world.model, world.data, SCENE)


def test_a_skill_times_out(bench: tuple[SimWorld, Panda, GroundTruthPoses]) -> None:
    _world, robot, poses = bench
    skill = SKILLS["retrieve_pose"](robot, poses, "gear1")
    skill.timeout_s = 0.05
    status = skill.run()
    assert status.reason == "timeout"


def test_a_part_beside_the_base_plate_is_grasped_with_the_hand_turned_clear(
    bench: tuple[SimWorld, Panda, GroundTruthPoses],
) -> None:
    world, robot, poses = bench
    if robot.held is not None:  # the misaligned insertion above kept its part
        assert SKILLS["put_down"](robot, poses, robot.mounted, robot.held).run().state is SkillState.SUCCESS
    world.set_body_pose("gear3", (0.414, -0.112, 0.0005))  # the home wrist would hit a standoff here
    world.step_physics(50)
    status = SKILLS["pick_up"](robot, poses, "panda", "parallel_gripper", "gear3").run()
    assert status.state is SkillState.SUCCESS, status
    assert fact("hold", "parallel_gripper", "gear3") in relations(world.model, world.data, SCENE)
    status = SKILLS["insert"](robot, poses, "parallel_gripper", "gear3", "shaft3").run()
    assert status.state is SkillState.SUCCESS, status


def test_a_gear_grasped_off_centre_is_known_where_the_fingers_put_it(
    bench: tuple[SimWorld, Panda, GroundTruthPoses],
) -> None:
    """The fingers push a round part into their middle: the grasp is measured from where they closed,
    not from an estimate that is off along the closing axis (here: the one seen as the fingers close)."""
    world, robot, poses = bench
    if robot.held is not None:
        assert SKILLS["put_down"](robot, poses, robot.mounted, robot.held).run().state is SkillState.SUCCESS
    world.set_body_pose("gear2", SCENE.object("gear2").pose.position)
    world.step_physics(50)
    yaw = robot.home_yaw()
    closing = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    off = Shifted(world, "gear2", tuple(0.003 * closing), after=2)  # right for the approach, then 3 mm off
    status = SKILLS["pick_up"](robot, off, "panda", "parallel_gripper", "gear2").run()
    assert status.state is SkillState.SUCCESS, status
    assert robot.grasp_offset is not None
    believed = (robot.tool_tcp() @ robot.grasp_offset).translation()
    true = world.body_pose("gear2")[0]
    assert np.linalg.norm(believed[:2] - true[:2]) < 0.0015
    assert SKILLS["put_down"](robot, poses, "parallel_gripper", "gear2").run().state is SkillState.SUCCESS
