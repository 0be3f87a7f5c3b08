"""The Franka path beside the MuJoCo plant: wall seconds per subtask for the same plan, one run each.

Runs the plan (default: the 5-step assembly, undisturbed, seed 0) on the simulated Panda, then on franky-sim's
FR3 over the Franka network protocol, and prints ONE JSON object: per robot the outcome, robot seconds,
wall seconds and wall seconds per subtask, and the ratio Franka / MuJoCo. Without ``--host`` it runs itself
again inside a private network namespace with its own ``video2bt franka-sim`` (needs root), since the
simulator's UDP socket binds every interface.

    .venv/bin/python benchmarks/franka.py [--assembly gearset_3] [--host 127.0.0.1]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]


def _one(plan: Any, robot: Any) -> dict[str, Any]:
    from execution.plant import Profile
    from execution.trial import run_trial

    profile = Profile()
    t0 = time.perf_counter()
    report = run_trial(plan, robot=robot, profile=profile)
    wall = time.perf_counter() - t0
    n = len(plan.task.subtasks)
    return {
        "success": report.success,
        "completed": report.completed,
        "robot_time_s": round(report.sim_time_s, 2),
        "wall_time_s": round(wall, 2),
        "wall_per_subtask_s": round(wall / n, 2),
        "perception_s": round(profile.seconds.get("perception", 0.0), 2),
        "replans": sum(1 for e in report.events if e.kind in ("replan", "rollback")),
    }


def _mujoco(assembly: str, n: int) -> dict[str, Any]:
    """The same plan on the MuJoCo plant, in a process of its own (two GL contexts in one process do not mix)."""
    script = Path(__file__).resolve().parent / "execution.py"
    done = subprocess.run([sys.executable, str(script), "--assembly", assembly], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"benchmarks/execution.py failed: {done.stderr[-2000:]}")
    doc = json.loads(done.stdout.strip().splitlines()[-1])
    wall = float(doc["wall_time_s"])
    return {"robot_time_s": doc["sim_time_s"], "wall_time_s": wall, "wall_per_subtask_s": round(wall / n, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--assembly", default="gearset_5")
    parser.add_argument("--host", help="a running `video2bt franka-sim` (default: start one in a namespace)")
    parser.add_argument("--control-port", type=int, default=1339)
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    from sim import netns

    if args.host is None and not netns.inside():
        why = netns.can_isolate()
        if why:
            sys.exit(f"benchmarks/franka.py: {why}; start `video2bt franka-sim` and pass --host 127.0.0.1")
        sys.exit(netns.run_isolated([sys.executable, *sys.argv]))
    from bt.synthesize import synthesize_plan
    from schemas import RobotSpec
    from specs import load_assembly, load_domain, load_scene

    plan = synthesize_plan(load_assembly(args.assembly).steps, load_domain(), load_scene())
    mujoco = _mujoco(args.assembly, len(plan.task.subtasks))
    robot = RobotSpec(kind="franka", host=args.host or "127.0.0.1", simulated=True, control_port=args.control_port)
    if args.host is None:
        netns.loopback_up()
        with netns.simulator(control_port=args.control_port):
            franka = _one(plan, robot)
    else:
        franka = _one(plan, robot)
    out = {
        "assembly": args.assembly,
        "subtasks": len(plan.task.subtasks),
        "mujoco": mujoco,
        "franka": franka,
        "franka_over_mujoco_wall": round(franka["wall_time_s"] / max(mujoco["wall_time_s"], 1e-9), 2),
        "cpus": os.cpu_count(),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
