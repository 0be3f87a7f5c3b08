"""The Franka path end to end: ``video2bt execute --robot franka`` drives franky-sim's FR3 over the Franka
network protocol, inside a private network namespace, and the simulator's own physics says what was built."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]

CLIENT = r"""
import json, subprocess, sys
from sim import netns
from sim.mirror import ControlClient

netns.loopback_up()
out = {}
with netns.simulator(control_port=1339) as ready:
    out["ready"] = ready
    control = ControlClient("127.0.0.1", 1339)
    # the plain run sees from the camera's depth alone (as on hardware), the disturbed one takes the default M1
    for name, extra in (("plain", ["--m1", "depth"]), ("III", ["--disturbance", "III", "--seed", "0"])):
        done = subprocess.run(
            [sys.executable, "-m", "cli.main", "execute", "gearset_1", "--robot", "franka", "--host", "127.0.0.1",
             "--simulated", "--json", *extra], capture_output=True, text=True, timeout=400)
        out[name] = {"rc": done.returncode, "stdout": done.stdout, "stderr": done.stderr[-3000:],
                     "gear1": control.ask({"pose": "gear1"}), "shaft1": control.ask({"pose": "shaft1"})}
    control.close()
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def runs() -> dict[str, Any]:
    """Two executions of the one-subtask plan on one simulator: undisturbed, then under disturbance III."""
    if os.geteuid() != 0:
        pytest.fail("the Franka tests make a private network namespace (unshare -n): run them as root, as CI does")
    done = subprocess.run(
        ["unshare", "-n", sys.executable, "-c", CLIENT], capture_output=True, text=True, timeout=900, cwd=REPO,
        env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def _report(run: dict[str, Any]) -> dict[str, Any]:
    assert run["stdout"], run["stderr"]
    report: dict[str, Any] = json.loads(run["stdout"])
    return report


def _on_shaft(run: dict[str, Any]) -> bool:
    gx, gy, gz = run["gear1"]["position"]
    sx, sy, sz = run["shaft1"]["position"]
    return abs(gx - sx) < 0.004 and abs(gy - sy) < 0.004 and abs(gz - sz) < 0.003


def test_the_gear_ends_on_its_shaft_in_the_simulators_physics(runs: dict[str, Any]) -> None:
    run = runs["plain"]
    report = _report(run)
    assert run["rc"] == 0 and report["success"], report["reason"]
    robot = report["robot"]
    assert (robot["kind"], robot["host"], robot["simulated"]) == ("franka", "127.0.0.1", True)
    assert report["m1"] == "depth"  # the camera's depth alone, as asked
    # the simulator's own bodies, asked over its control channel: the gear's bore around shaft 1, on the plate
    assert _on_shaft(run), (run["gear1"], run["shaft1"])
    kinds = [e["detail"] for e in report["events"] if e["kind"] == "status"]
    started = [d.split("(")[0].removeprefix("start ") for d in kinds if d.startswith("start")]
    assert started[:4] == ["change_tool", "retrieve_pose", "pick_up", "insert"], started  # the wide gripper first
    assert report["events"][0]["detail"] == "robot: FR3 at 127.0.0.1 over franky (franka-sim)"


def test_disturbance_three_is_applied_inside_the_simulator_and_noticed(runs: dict[str, Any]) -> None:
    run = runs["III"]
    report = _report(run)
    assert report["disturbances"] == 1, report["reason"]
    kinds = {e["kind"] for e in report["events"]}
    pulled = [e["detail"] for e in report["events"] if e["kind"] == "disturbance"]
    assert "gear1" in pulled[0], pulled  # III pulls the inserted gear off its shaft in franky-sim's world
    assert "rollback" in kinds or "replan" in kinds, kinds  # perception saw it and the executor acted
    assert report["success"] == _on_shaft(run)  # the score is the simulator's geometry
