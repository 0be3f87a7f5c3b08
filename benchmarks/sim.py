"""Simulation speed: real-time factor of physics + IK for a pick-and-insert, and render fps.

Prints one JSON object. Run: ``.venv/bin/python benchmarks/sim.py [--repeats N]``.
On a shared machine wall time includes waiting for a core: the best of ``--repeats`` runs is
reported, with its real-time factor against wall time and against this process's CPU time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

# Run as a script, this file's folder comes first on sys.path and "sim" would import this file
# instead of the package: drop that entry.
if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
    sys.path.pop(0)
os.environ.setdefault("MUJOCO_GL", "egl")


def pick_and_insert(part: str, shaft: str, tool: str) -> dict[str, float]:
    """Simulated and wall seconds of change_tool (if needed) + pick_up + insert on a fresh world."""
    from sim.poses import GroundTruthPoses
    from sim.robot import Robot
    from sim.skills import SKILLS, SkillState
    from sim.world import SimWorld

    world = SimWorld()
    robot = Robot(world)
    poses = GroundTruthPoses(world)
    plan: list[tuple[str, ...]] = []
    if tool != "parallel_gripper":
        plan.append(("change_tool", "panda", "parallel_gripper", tool))
    plan += [("pick_up", "panda", tool, part), ("insert", tool, part, shaft)]
    steps = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for action in plan:
        skill = SKILLS[action[0]](robot, poses, *action[1:])
        skill.start()
        while True:
            steps += 1
            status = skill.step()
            if status.done:
                break
        if status.state is not SkillState.SUCCESS:
            raise SystemExit(f"{action} failed: {status}")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"sim_s": world.time, "wall_s": wall, "cpu_s": cpu, "control_steps": steps}


def physics_only(seconds: float = 2.0) -> tuple[float, float]:
    """Real-time factors (wall, CPU) of the world stepping with the arm holding still."""
    from sim.world import SimWorld

    world = SimWorld()
    n = round(seconds / world.timestep)
    t0, c0 = time.perf_counter(), time.process_time()
    world.step_physics(n)
    return world.time / (time.perf_counter() - t0), world.time / (time.process_time() - c0)


def render_fps(frames: int = 40) -> dict[str, float]:
    """Frames per second at 640×480 from the ``realsense`` camera: RGB, depth, segmentation."""
    from sim.world import SimWorld

    world = SimWorld()
    out = {}
    for kind, kw in (("rgb", {}), ("depth", {"depth": True}), ("segmentation", {"segmentation": True})):
        world.render("realsense", **kw)  # warm up the context
        t0 = time.perf_counter()
        for _ in range(frames):
            world.render("realsense", **kw)
        out[kind] = frames / (time.perf_counter() - t0)
    world.close()
    return out


def main() -> None:
    """Measure and print one JSON object."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    runs = {}
    for label, part, shaft, tool in (
        ("gear3_parallel", "gear3", "shaft3", "parallel_gripper"),
        ("gear1_wide_with_tool_change", "gear1", "shaft1", "wide_gripper"),
    ):
        best = min((pick_and_insert(part, shaft, tool) for _ in range(args.repeats)), key=lambda r: r["wall_s"])
        runs[label] = {
            "sim_s": round(best["sim_s"], 2),
            "wall_s": round(best["wall_s"], 3),
            "cpu_s": round(best["cpu_s"], 3),
            "realtime_factor_wall": round(best["sim_s"] / best["wall_s"], 1),
            "realtime_factor_cpu": round(best["sim_s"] / best["cpu_s"], 1),
            "ms_per_control_step_wall": round(1000 * best["wall_s"] / best["control_steps"], 3),
        }
    fps = max((render_fps() for _ in range(args.repeats)), key=lambda r: r["rgb"])
    result = {
        "benchmark": "sim",
        "pick_and_insert": runs,
        "physics_only_realtime_factor_wall_cpu": [
            round(v, 1) for v in max(physics_only() for _ in range(args.repeats))
        ],
        "render_fps_640x480": {k: round(v, 1) for k, v in fps.items()},
        "control_hz": 100,
        "physics_dt_s": 0.002,
        "target_realtime_factor": 10,
        "load_average": round(os.getloadavg()[0], 2),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
