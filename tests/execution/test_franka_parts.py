"""The Franka path's pieces that need no simulator running: geometry, guards, the tool changer, errors, options."""

from __future__ import annotations

import math
import time
import xml.etree.ElementTree as ET
from types import SimpleNamespace
from typing import Any

import mink
import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cli.main import main
from execution.errors import ExecutionError
from execution.franka.arm import check_reachable, closing_axis, down_quat
from execution.franka.motion import dwell
from schemas import RobotSpec, StageSpec
from sim.franky_tool import (
    HIDDEN_GROUP,
    SHOWN_GROUP,
    ToolChanger,
    blade_tool,
    is_coupled,
    model_tool,
    parked_blades,
    set_coupled,
)
from sim.poses import PoseTuple
from skills.retrieve_pose import LOOK_S, LOOKS, OBSERVE_TCP, look_for
from specs import load_scene


@pytest.mark.parametrize("yaw", [0.0, 0.7, -1.2, math.pi / 2])
def test_the_hand_points_down_and_closes_across_its_yaw(yaw: float) -> None:
    rot = Rotation.from_quat(down_quat(yaw)).as_matrix()  # franky's (x, y, z, w) order
    assert np.allclose(rot[:, 2], [0, 0, -1], atol=1e-9)  # the end-effector z axis points at the table
    assert np.allclose(rot[:2, 0], [math.cos(yaw), math.sin(yaw)], atol=1e-9)
    # the FR3's left finger lies on the end-effector frame's +y (world -y at yaw 0, measured in franky-sim):
    # the closing axis, left finger to right, is the frame's -y
    assert np.allclose(-rot[:2, 1], closing_axis(yaw), atol=1e-9)


def test_the_reach_guard_names_what_is_wrong() -> None:
    assert check_reachable((0.55, 0.0, 0.1)) is None
    far = check_reachable((1.5, 0.2, 0.2))
    assert far is not None and "1.513 m from the base axis" in far and "0.25–0.78 m" in far
    low = check_reachable((0.5, 0.0, -0.01))
    assert low is not None and "below the table" in low


def _franky_world() -> tuple[mujoco.MjModel, mujoco.MjData]:
    from franky_sim.mujoco_simulator import MujocoSimulator

    from sim.franky_world import add_gearset, gearset_elements

    sim = MujocoSimulator()
    sim.add_robot()
    add_gearset(sim.scene, sim.worldbody, gearset_elements(load_scene()))
    model = mujoco.MjModel.from_xml_string(ET.tostring(sim.scene, encoding="unicode"))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_the_tool_changer_locks_only_with_the_fingers_at_the_rack() -> None:
    model, data = _franky_world()
    set_coupled(model, False)
    answer = ToolChanger().couple(model, data, True)  # the arm stands at its zero pose, far from the rack
    assert "error" in answer and "from its blade's place in the rack" in answer["error"]
    assert not is_coupled(model)
    # the world names the rack tool its blades belong to: the scene's first rack tool
    tool = model_tool(model)
    assert tool is not None and tool == blade_tool(load_scene())
    # put the fingers' blades where the parked ones are: the changer locks, and the blades swap worlds
    for side, slot in parked_blades(load_scene()).items():
        assert np.linalg.norm(data.geom(f"{tool}_{side}_parked").xpos - slot) < 1e-6
    set_coupled(model, True)
    assert is_coupled(model)
    assert model.geom(f"{tool}_left").contype[0] == 1 and model.geom(f"{tool}_left").group[0] == SHOWN_GROUP
    assert model.geom(f"{tool}_left_parked").contype[0] == 0
    assert model.geom(f"{tool}_left_parked").group[0] == HIDDEN_GROUP


def test_a_real_fr3_needs_its_camera_before_any_connection() -> None:
    from bt.synthesize import synthesize_plan
    from execution.trial import run_trial
    from specs import load_assembly, load_domain

    assembly = load_assembly("gearset_1")
    plan = synthesize_plan(assembly.steps, load_domain(), load_scene())
    with pytest.raises(ExecutionError, match="needs --camera-calibration FILE"):
        run_trial(plan, robot=RobotSpec(kind="franka", host="192.0.2.10"))
    with pytest.raises(ExecutionError, match="disturb it by hand"):
        run_trial(plan, robot=RobotSpec(kind="franka", host="192.0.2.10"), disturbance="III")


def test_no_robot_at_the_host_is_a_communication_fault_with_a_hint() -> None:
    import os
    import subprocess
    import sys

    if os.geteuid() != 0:
        pytest.fail("needs root for a private network namespace (where nothing listens on 1337)")
    code = (
        "from sim.netns import loopback_up; loopback_up()\n"
        "from execution.franka.arm import FrankaArm, RobotFault\n"
        "try:\n    FrankaArm('127.0.0.1', simulated=True)\n"
        "except RobotFault as e:\n    print(e.kind, '|', e)\n"
    )
    out = subprocess.run(["unshare", "-n", sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    kind, message = out.stdout.strip().split(" | ")
    assert kind == "communication", out.stderr
    assert "cannot connect to the Franka at 127.0.0.1" in message and "video2bt franka-sim" in message


def test_the_pipeline_spec_names_the_robot_and_refuses_unknown_ones() -> None:
    stage = StageSpec(name="execute", options={"robot": "franka", "host": "10.0.0.2", "simulated": False})
    assert stage.robot() == RobotSpec(kind="franka", host="10.0.0.2")
    assert StageSpec(name="execute").robot().kind == "mujoco"
    with pytest.raises(ValueError, match="robot: mujoco or franka"):
        StageSpec(name="execute", options={"robot": "ur5"})


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["execute", "gearset_1", "--robot", "franka"], "--robot franka needs --host"),
        (["execute", "gearset_1", "--host", "10.0.0.2"], "--host, --simulated and --camera-calibration"),
        (["execute", "gearset_1", "--robot", "franka", "--host", "h", "--camera-calibration", "nope.yaml"], "no such"),
        (["execute", "gearset_1", "--robot", "franka", "--host", "h", "--perception", "oracle"], "the FR3 has its own"),
        (["eval", "execution", "--disturbances", "none,IV"], "--disturbances ['IV']: valid are"),
        (["execute", "gearset_1", "--perception", "oracle", "--m1", "segmentation"], "--perception oracle has no M1"),
        (["execute", "gearset_1", "--camera-only", "--m1", "segmentation"], "--camera-only means --m1 depth"),
        (["eval", "execution", "--camera-only", "--m1", "segmentation"], "--camera-only means --m1 depth"),
    ],
)
def test_robot_options_fail_with_one_line(argv: list[str], expected: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) != 0
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err


def test_loopback_comes_up_in_a_fresh_namespace_without_the_ip_tool() -> None:
    import os
    import subprocess
    import sys

    if os.geteuid() != 0:
        pytest.fail("needs root for a private network namespace")
    code = (
        "import socket\nfrom sim.netns import loopback_up\nloopback_up()\n"
        "s = socket.socket(); s.bind(('127.0.0.1', 0)); s.listen(); c = socket.create_connection(s.getsockname())\n"
        "print('connected')\n"
    )
    out = subprocess.run(["unshare", "-n", sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "connected", out.stderr


class _Blind:
    """A pose source that sees the part only from its ``seen_from``-th look on."""

    def __init__(self, seen_from: int) -> None:
        self.seen_from, self.looks = seen_from, 0

    def pose(self, name: str) -> PoseTuple | None:
        self.looks += 1
        return (np.zeros(3), np.array([1.0, 0, 0, 0])) if self.looks >= self.seen_from else None


def _drain(program: Any) -> Any:
    while True:
        try:
            next(program)
        except StopIteration as stop:
            return stop.value


@pytest.mark.parametrize("seen_from", [LOOKS, 10**6])
def test_a_part_is_looked_for_with_the_view_clear_before_it_is_called_lost(seen_from: int) -> None:
    syncs: list[float] = []
    # the hand already waits out of the camera's way: no motion, only looks
    cell = SimpleNamespace(tool_tcp=lambda: mink.SE3.from_translation(np.array(OBSERVE_TCP)), wait=dwell,
                           refresh_view=lambda: syncs.append(time.monotonic()))  # fmt: skip
    poses = _Blind(seen_from)
    t0 = time.monotonic()
    found = _drain(look_for(cell, poses, "gear1"))  # type: ignore[arg-type]
    assert (found is not None) == (seen_from == LOOKS)
    assert poses.looks == LOOKS and len(syncs) == LOOKS  # a fresh frame for every look
    assert time.monotonic() - t0 >= LOOKS * LOOK_S - 0.01  # spread over time, not one frame asked six times


def test_m1_is_segmentation_until_depth_meets_the_study_bars_and_a_bad_one_is_refused() -> None:
    from bt.synthesize import synthesize_plan
    from cli.execute import M1_KINDS
    from execution.trial import run_trial
    from perception.masks import PerceptionError
    from perception.runtime import PerceptionConfig
    from schemas.execution import M1_CHOICES
    from specs import load_assembly, load_domain

    # depth gives TS 20 % on the 5-subtask study (stacked gears): not the default until it meets the bars
    assert M1_KINDS == M1_CHOICES and PerceptionConfig().m1 == "segmentation"
    with pytest.raises(PerceptionError, match=r"unknown M1 'sam'; valid: \['depth', 'segmentation'\]"):
        PerceptionConfig(m1="sam")  # type: ignore[arg-type]
    with pytest.raises(ExecutionError, match=r"unknown M1 'sam'; valid: \['depth', 'segmentation'\]"):
        plan = synthesize_plan(load_assembly("gearset_1").steps, load_domain(), load_scene())
        run_trial(plan, m1="sam")  # type: ignore[arg-type]
    # reports stored while M1 was a robot setting still load
    assert RobotSpec.model_validate({"kind": "franka", "segmented": True}) == RobotSpec(kind="franka")
