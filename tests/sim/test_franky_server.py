"""``video2bt franka-sim`` in a private network namespace: franky drives the simulated FR3 over the Franka network
protocol, and the control channel reads and moves our gearset parts inside the simulator's own physics."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.slow

CLIENT = r"""
import json, socket, subprocess, sys, time
subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
srv = subprocess.Popen([sys.executable, "-m", "cli.main", "franka-sim", "--control-port", "1339"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
out = {}
try:
    out["ready"] = srv.stdout.readline().strip()
    import franky
    robot = franky.Robot("127.0.0.1", realtime_config=franky.RealtimeConfig.Ignore)
    robot.relative_dynamics_factor = 0.2
    z0 = float(robot.current_cartesian_state.pose.end_effector_pose.translation[2])
    robot.move(franky.CartesianMotion(franky.Affine([0.0, 0.0, 0.03]), franky.ReferenceType.Relative))
    out["ee_dz"] = float(robot.current_cartesian_state.pose.end_effector_pose.translation[2]) - z0
    conn = socket.create_connection(("127.0.0.1", 1339), timeout=30)
    f = conn.makefile("rw")
    def ask(req):
        f.write(json.dumps(req) + "\n"); f.flush(); return json.loads(f.readline())
    out["start"] = ask({"pose": "gear1"})
    out["moved"] = ask({"set_pose": "gear1", "position": [0.30, 0.30, 0.05]})
    time.sleep(1.5)
    out["settled"] = ask({"pose": "gear1"})
    out["unknown"] = ask({"pose": "banana"})
    out["fixed"] = ask({"set_pose": "base_plate", "position": [0, 0, 0]})
    out["garbage"] = ask({"hello": 1})
finally:
    srv.terminate()
    try:
        srv.wait(15)
    except subprocess.TimeoutExpired:
        srv.kill()
    out["stderr"] = srv.stderr.read()[-2000:]
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def session() -> dict[str, Any]:
    """One client session against the simulator, inside ``unshare -n`` (its UDP socket binds all interfaces)."""
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run(
        ["unshare", "-n", sys.executable, "-c", CLIENT],
        capture_output=True, text=True, timeout=300, env=env, cwd=Path(__file__).resolve().parents[2],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def test_franky_drives_the_simulated_arm(session: dict[str, Any]) -> None:
    assert session["ready"].startswith("FR3 simulator for franky on 127.0.0.1 (arm 1337, gripper 1338)")
    # a relative motion is along the flange's z, which points down: the hand goes 3 cm lower
    assert abs(session["ee_dz"] + 0.03) < 0.002, session


def test_the_gearset_lives_in_the_simulators_physics(session: dict[str, Any]) -> None:
    x, y, z = session["start"]["position"]
    assert abs(x - 0.38) < 1e-3 and abs(y - 0.22) < 1e-3 and abs(z) < 0.002  # gear1 at its spec pose
    assert session["moved"] == {"ok": True}
    x, y, z = session["settled"]["position"]
    assert abs(x - 0.30) < 0.01 and abs(y - 0.30) < 0.01 and abs(z) < 0.002  # dropped from 5 cm, resting


def test_bad_control_requests_say_what_is_valid(session: dict[str, Any]) -> None:
    assert (
        "no body 'banana'; free bodies: ['compound_gear', 'cover_plate', 'gear1', 'gear2', 'gear3']"
        in (session["unknown"]["error"])
    )
    assert "fixed in the world" in session["fixed"]["error"]
    assert "requests are" in session["garbage"]["error"]
    assert "Traceback" not in session["stderr"]
