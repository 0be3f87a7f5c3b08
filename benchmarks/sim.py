"""Simulation speed: real-time factor of physics + IK for a pick-and-insert, and render fps.

The skill runs are read from each scene's constraints (for every tool, the first part it can grasp that has
somewhere to go), on the gearset and on the Cranfield-style scene, so the generic skills' cost on a second
assembly is measured against the gearset's in the same run (``cranfield_over_gearset``).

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


SKILL_OF = {"can_insert_to": "insert"}
"""The constraints that give a part somewhere to go from the initial state, and the skill that takes it there
(a placing may wait on precedence: the Cranfield front plate needs its spacers first)."""


def cases(scene_name: str) -> list[tuple[str, str, str, str, str, str]]:
    """(label, scene, skill, part, target, tool) per tool: the first part it grasps that has somewhere to go."""
    from specs import load_scene

    scene = load_scene(scene_name)
    out = []
    for tool in (scene.hand_tool(), *scene.rack_tools()):
        grasped = [f.args[1] for f in scene.constraints if f.predicate == "can_manipulate" and f.args[0] == tool]
        for f in scene.constraints:
            if f.predicate in SKILL_OF and f.args[0] in grasped:
                mount = "hand" if tool == scene.hand_tool() else "rack_tool_with_change"
                out.append(
                    (f"{scene_name}_{mount}", scene_name, SKILL_OF[f.predicate], f.args[0], f.args[1], str(tool))
                )
                break
    return out


def pick_and_insert(scene_name: str, skill: str, part: str, target: str, tool: str) -> dict[str, float]:
    """Simulated and wall seconds of change_tool (if needed) + pick_up + insert/place on a fresh world."""
    from sim.panda import Panda
    from sim.poses import GroundTruthPoses
    from sim.world import SimWorld
    from skills import SKILLS, SkillState
    from specs import load_scene

    scene = load_scene(scene_name)
    world = SimWorld(scene)
    robot = Panda(world)
    poses = GroundTruthPoses(world)
    plan: list[tuple[str, ...]] = []
    if tool != robot.hand_tool:
        plan.append(("change_tool", scene.robot, robot.hand_tool, tool))
    plan += [("pick_up", scene.robot, tool, part), (skill, tool, part, target)]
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


def relations_us(scene_name: str, calls: int = 2000) -> float:
    """Microseconds per :func:`sim.relations.geometric_relations` call on the scene's initial poses."""
    import numpy as np

    from sim.relations import geometric_relations
    from specs import load_scene

    scene = load_scene(scene_name)
    poses = {o.id: (np.array(o.pose.position, float), np.array([1.0, 0.0, 0.0, 0.0])) for o in scene.objects}
    geometric_relations(scene, poses.get)
    t0 = time.perf_counter()
    for _ in range(calls):
        geometric_relations(scene, poses.get)
    return 1e6 * (time.perf_counter() - t0) / calls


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
    for label, *case in cases("gearset") + cases("cranfield"):
        best = min((pick_and_insert(*case) for _ in range(args.repeats)), key=lambda r: r["wall_s"])
        runs[label] = {
            "sim_s": round(best["sim_s"], 2),
            "wall_s": round(best["wall_s"], 3),
            "cpu_s": round(best["cpu_s"], 3),
            "realtime_factor_wall": round(best["sim_s"] / best["wall_s"], 1),
            "realtime_factor_cpu": round(best["sim_s"] / best["cpu_s"], 1),
            "ms_per_control_step_wall": round(1000 * best["wall_s"] / best["control_steps"], 3),
        }
    fps = max((render_fps() for _ in range(args.repeats)), key=lambda r: r["rgb"])
    ratio = {
        mount: round(
            runs[f"cranfield_{mount}"]["ms_per_control_step_wall"]
            / runs[f"gearset_{mount}"]["ms_per_control_step_wall"],
            2,
        )
        for mount in ("hand", "rack_tool_with_change")
        if f"cranfield_{mount}" in runs and f"gearset_{mount}" in runs
    }
    rel = {name: round(min(relations_us(name) for _ in range(args.repeats)), 1) for name in ("gearset", "cranfield")}
    result = {
        "benchmark": "sim",
        "relations_us_per_call": rel,
        "relations_cranfield_over_gearset": round(rel["cranfield"] / rel["gearset"], 2),
        "pick_and_insert": runs,
        "cranfield_over_gearset_ms_per_control_step": ratio,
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
