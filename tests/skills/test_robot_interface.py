"""The skills drive any robot that implements :class:`skills.robot.SkillRobot`, not only the two we ship.

A kinematic robot (its tcp goes where it is sent in one period, the held part rides along) runs the same
skill classes as the MuJoCo Panda and the FR3: the order of its motions, the geometry it leaves, and the
failures it reports come from the skills alone.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import NoReturn

import mink
import numpy as np
import pytest

from schemas.scene import Scene
from sim.parts import GripSpec
from sim.poses import PoseSource, PoseTuple, as_tuple, top_down
from sim.relations import fact, geometric_relations
from skills import SKILLS, SkillState
from skills.carry import JAM_M
from specs import load_assembly, load_scene


def _yawed(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


class KinematicRobot:
    """A robot without dynamics: what it is told happens at once; it logs what it was told."""

    timeout_scale = 1.0
    pose_noise_m = 0.0

    def __init__(self, scene: Scene) -> None:
        hand = scene.hand_tool()
        assert hand is not None
        self._scene = scene
        self.hand_tool = self.mounted = hand
        self.held: str | None = None
        self.grasp_offset: mink.SE3 | None = None
        self.tcp = top_down((0.3, 0.0, 0.4), 0.0)
        self.width = 0.08
        self.t = 0.0
        self.log: list[str] = []
        self.world: dict[str, PoseTuple] = {
            o.id: (
                np.array(o.pose.position, float),
                np.array([math.cos(o.pose.yaw / 2), 0, 0, math.sin(o.pose.yaw / 2)]),
            )
            for o in scene.objects
            if o.kind in ("part", "fixed")
        }
        self.jam_at: float | None = None
        """a floor under the held part (world z of its bottom): lowering stops there, as on a missed shaft"""
        self.grip_fails = False
        self.blocked: str | None = None
        """a kind of motion that something blocks: the arm stops short of its target"""
        self.hidden: set[str] = set()
        """what the camera cannot see now"""

    @property
    def scene(self) -> Scene:
        return self._scene

    def now(self) -> float:
        return self.t

    def begin(self) -> None:
        self.log.append("begin")

    def stop(self) -> None:
        self.log.append("stop")

    def on_error(self, exc: Exception) -> NoReturn:
        raise exc

    def tool_tcp(self) -> mink.SE3:
        return self.tcp

    def home_yaw(self) -> float:
        return 0.0

    def max_opening(self) -> float:
        return 0.08

    def gripper_width(self) -> float:
        return self.width

    def finger_tip_below_tcp(self) -> float:
        return 0.0

    def reachable(self, target: mink.SE3) -> bool:
        return bool(np.linalg.norm(target.translation()) < 0.9)

    def _tick(self) -> Generator[None, None, None]:
        self.t += 0.01
        yield

    def move(self, target: mink.SE3, kind: str) -> Generator[None, None, bool]:
        self.log.append(kind)
        self.tcp = target
        if kind == self.blocked:  # the arm stops a centimetre short, the hand hiding what it holds
            self.hidden.add(self.held or "")
            self.tcp = mink.SE3.from_rotation_and_translation(
                target.rotation(), target.translation() + np.array([0.0, 0.0, 0.01])
            )
        if self.held is not None and self.grasp_offset is not None:
            pos, quat = as_tuple(self.tcp @ self.grasp_offset)
            if self.jam_at is not None and pos[2] < self.jam_at:
                pos[2] = self.jam_at
            self.world[self.held] = (pos, quat)
        yield from self._tick()
        return True

    def wait(self, seconds: float) -> Generator[None, None, None]:
        self.t += seconds
        yield from self._tick()

    def open_fingers(self, width: float, *, wait: bool = True) -> Generator[None, None, None]:
        self.width = width
        yield from self._tick()

    def grasp(self, part: str, spec: GripSpec) -> Generator[None, None, tuple[bool, float]]:
        self.log.append("grasp")
        yield from self._tick()
        near = np.linalg.norm(self.world[part][0][:2] - self.tcp.translation()[:2]) < 0.005
        if self.grip_fails or not near:
            self.width = 0.0
            return False, 0.0
        self.width, self.held = spec.width, part
        return True, spec.width

    def let_go(self) -> None:
        self.log.append("let_go")
        self.held, self.grasp_offset = None, None

    def finger_midline(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.tcp.translation()[:2], float), np.array([0.0, 1.0])

    def refresh_view(self) -> None:
        self.log.append("look")

    def change_problem(self, old: str, new: str) -> str | None:
        return None

    def tool_station(self, tool: str, poses: PoseSource) -> mink.SE3 | None:
        x, y, z = self._scene.object(tool).pose.position
        return top_down((x, y, z + 0.1), 0.0)

    def to_station(self, tool: str) -> Generator[None, None, None]:
        self.log.append(f"to_station {tool}")
        yield from self._tick()

    def couple(self, tool: str) -> Generator[None, None, str | None]:
        self.log.append(f"couple {tool}")
        self.mounted = tool
        yield from self._tick()
        return None

    def uncouple(self, tool: str) -> Generator[None, None, str | None]:
        self.log.append(f"uncouple {tool}")
        self.mounted = self.hand_tool
        yield from self._tick()
        return None

    def from_station(self) -> Generator[None, None, None]:
        self.log.append("from_station")
        yield from self._tick()


class Seen:
    """The kinematic robot's world as a pose source (a perfect camera)."""

    def __init__(self, robot: KinematicRobot) -> None:
        self.robot = robot

    def pose(self, name: str) -> PoseTuple | None:
        return None if name in self.robot.hidden else self.robot.world.get(name)


SCENE = load_scene()


def _first_insert() -> tuple[str, str, str]:
    """(tool, part, target) of the first ``insert`` of the gearset's assembly whose tool is the hand's own."""
    tools = {f.args[1]: f.args[0] for f in SCENE.constraints if f.predicate == "can_manipulate"}
    for step in load_assembly("gearset_5").steps:
        if step.skill == "insert" and tools[step.part] == SCENE.hand_tool():
            return tools[step.part], step.part, step.target
    raise AssertionError("no insert by the hand tool in gearset_5")


@pytest.fixture
def robot() -> KinematicRobot:
    return KinematicRobot(SCENE)


def test_a_third_robot_assembles_a_step_with_the_shared_skills(robot: KinematicRobot) -> None:
    tool, part, target = _first_insert()
    poses = Seen(robot)
    assert SKILLS["pick_up"](robot, poses, "robot", tool, part).run().state is SkillState.SUCCESS
    assert robot.held == part
    assert robot.log == ["begin", "transit", "descend", "grasp", "lift"]
    robot.log.clear()
    status = SKILLS["insert"](robot, poses, tool, part, target).run()
    assert status.state is SkillState.SUCCESS, status
    assert robot.log == ["begin", "transit", "align", "lower", "let_go", "retreat"]
    assert robot.held is None
    assert fact("is_inserted_to", part, target) in geometric_relations(SCENE, poses.pose)


def test_a_missed_grasp_reopens_and_backs_off(robot: KinematicRobot) -> None:
    tool, part, _ = _first_insert()
    robot.grip_fails = True
    status = SKILLS["pick_up"](robot, Seen(robot), "robot", tool, part).run()
    assert (status.state, status.reason) == (SkillState.FAILURE, "grasp_missed")
    assert robot.log[-2:] == ["grasp", "retreat"] and robot.width > 0.0 and robot.held is None


def test_a_jammed_lowering_backs_off_holding_the_part(robot: KinematicRobot) -> None:
    tool, part, target = _first_insert()
    poses = Seen(robot)
    assert SKILLS["pick_up"](robot, poses, "robot", tool, part).run().state is SkillState.SUCCESS
    shaft_top = float(poses.pose(target)[0][2]) + 0.05  # type: ignore[index]
    robot.jam_at = shaft_top
    robot.log.clear()
    status = SKILLS["insert"](robot, poses, tool, part, target).run()
    assert (status.state, status.reason) == (SkillState.FAILURE, "misaligned_insertion")
    assert robot.log[-3:] == ["lower", "begin", "back"] and robot.held == part
    stuck = float(status.detail.split(" stuck ")[1].split(" m ")[0])
    assert stuck > JAM_M  # the detail says how far above its goal the part stopped


def test_a_hand_that_stops_short_is_a_jam_even_with_the_part_out_of_sight(robot: KinematicRobot) -> None:
    tool, part, target = _first_insert()
    poses = Seen(robot)
    assert SKILLS["pick_up"](robot, poses, "robot", tool, part).run().state is SkillState.SUCCESS
    robot.blocked = "lower"
    status = SKILLS["insert"](robot, poses, tool, part, target).run()
    assert (status.state, status.reason) == (SkillState.FAILURE, "misaligned_insertion")
    assert "not seen" in status.detail and robot.held == part


def test_a_part_that_leaves_the_fingers_on_the_way_is_slipped(robot: KinematicRobot) -> None:
    tool, part, target = _first_insert()
    poses = Seen(robot)
    assert SKILLS["pick_up"](robot, poses, "robot", tool, part).run().state is SkillState.SUCCESS
    robot.width = 0.0  # pulled out of the hand: the fingers close on nothing
    status = SKILLS["insert"](robot, poses, tool, part, target).run()
    assert (status.state, status.reason) == (SkillState.FAILURE, "part_slipped")
    assert robot.held is None and "lower" not in robot.log[-3:]


def test_a_tool_change_stores_the_old_tool_before_it_fetches_the_new(robot: KinematicRobot) -> None:
    rack = SCENE.rack_tools()
    assert len(rack) >= 1
    other = rack[0]
    poses = Seen(robot)
    status = SKILLS["change_tool"](robot, poses, "robot", robot.hand_tool, other).run()
    assert status.state is SkillState.SUCCESS and robot.mounted == other
    assert [e for e in robot.log if " " in e] == [f"to_station {other}", f"couple {other}"]
    robot.log.clear()
    status = SKILLS["change_tool"](robot, poses, "robot", other, robot.hand_tool).run()
    assert status.state is SkillState.SUCCESS and robot.mounted == robot.hand_tool
    assert robot.log[1:] == [
        f"to_station {other}",
        "transit",
        "dock",
        f"uncouple {other}",
        "retreat",
        "from_station",
    ]


def test_a_robot_that_says_it_cannot_change_tools_fails_invalid(robot: KinematicRobot) -> None:
    robot.change_problem = lambda old, new: "no changer here"  # type: ignore[method-assign]
    status = SKILLS["change_tool"](robot, Seen(robot), "robot", robot.hand_tool, SCENE.rack_tools()[0]).run()
    assert (status.state, status.reason, status.detail) == (SkillState.FAILURE, "invalid", "no changer here")
    assert robot.mounted == robot.hand_tool


def test_the_timeout_runs_on_the_robots_clock_scaled_by_the_robot(robot: KinematicRobot) -> None:
    robot.timeout_scale = 0.001  # 30 ms of the robot's clock
    skill = SKILLS["retrieve_pose"](robot, Seen(robot), "nothing_by_this_name")
    status = skill.run()
    assert (status.state, status.reason) == (SkillState.FAILURE, "timeout")
    assert robot.t < 0.5  # it gave up on the robot's clock long before six looks (1.2 s) were over
