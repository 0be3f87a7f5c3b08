"""Perception speed: time per frame (render, M1, M2, rules) and the real-time factor of a
pick-and-insert with physics + IK alone and with perception at 10 Hz, for both M1s side by side in one run:
``depth`` (masks from the depth image alone, as a camera allows) and ``segmentation`` (the renderer's
segmentation buffer plus seeded errors, still the default M1). Prints one JSON object, with the process's peak RSS.

    .venv/bin/python benchmarks/perception.py [--frames 60]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from schemas.execution import M1
    from schemas.scene import Scene


def hand_insertion(scene: Scene) -> tuple[str, str, str]:
    """(tool, part, target) of the scene's last insertion its hand tool can do (the gearset's gear3 → shaft3)."""
    tool = scene.hand_tool()
    grasped = {f.args[1] for f in scene.constraints if f.predicate == "can_manipulate" and f.args[0] == tool}
    fits = [f.args for f in scene.constraints if f.predicate == "can_insert_to" and f.args[0] in grasped]
    if tool is None or not fits:
        raise SystemExit(f"scene {scene.name!r} has no insertion its hand tool can do")
    return tool, fits[-1][0], fits[-1][1]


def _frame_breakdown(frames: int, which: M1) -> dict[str, Any]:
    from dataclasses import replace

    import numpy as np

    from perception.detected import detected_frame
    from perception.render import DepthSegRenderer
    from perception.runtime import PerceptionConfig, PerceptionRuntime
    from perception.update_state import update_memory, update_state
    from schemas.bt import Action
    from schemas.world import WorldState
    from sim.world import SimWorld

    world = SimWorld()
    rt = PerceptionRuntime(world, config=PerceptionConfig(m1=which))
    tool, part, _ = hand_insertion(world.scene)
    action = Action(action="pick_up", args=(world.scene.robot, tool, part))
    state = WorldState()
    rng = np.random.default_rng(0)
    parts = {"render": 0.0, "masks+noise": 0.0, "track": 0.0, "pose": 0.0, "rules": 0.0}
    cpu = 0.0
    for _ in range(frames):
        world.step_physics(50)
        c0 = time.process_time()
        t0 = time.perf_counter()
        shot = rt.source.capture()
        t1 = time.perf_counter()
        if which == "segmentation":
            assert shot.segmentation is not None
            frame, _ = rt.segment(shot.segmentation, shot.depth, shot.t)
        else:
            noisy = rt.config.depth_noise.apply(shot.depth, rng)
            frame, _ = detected_frame(replace(shot, depth=noisy), rt.scene)
        t2 = time.perf_counter()
        m1 = rt.tracker.update(frame)
        t3 = time.perf_counter()
        m2 = {n: rt.estimator.estimate(n, m1.mask(n), frame.depth, frame.t) for n in rt.tracker.names}
        t4 = time.perf_counter()
        new = update_state(state, action, m1, m2, scene=rt.scene, memory=rt.memory)
        rt.memory = update_memory(rt.memory, state, new, action, m2, rt.scene, rt.config.rules)
        state = new
        t5 = time.perf_counter()
        cpu += time.process_time() - c0
        for key, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4), strict=True):
            parts[key] += dt
    out: dict[str, Any] = {}
    if which == "segmentation":  # the renderer's alternatives, measured once
        t0 = time.perf_counter()
        for _ in range(frames):
            world.render("realsense", segmentation=True, width=320, height=240)
            world.render("realsense", depth=True, width=320, height=240)
        two_pass = (time.perf_counter() - t0) / frames
        full = DepthSegRenderer(world.model, "realsense", 320, 240)  # the Panda by its visual meshes
        t0 = time.perf_counter()
        for _ in range(frames):
            full.render(world.data)
        full_robot = (time.perf_counter() - t0) / frames
        full.close()
        out = {
            "world_render_seg_plus_depth_ms": round(1e3 * two_pass, 2),
            "render_with_visual_robot_meshes_ms": round(1e3 * full_robot, 2),
            "render_ratio_hulls_over_visual_meshes": round(parts["render"] / frames / max(1e-9, full_robot), 3),
        }
    rt.close()
    world.close()
    ms = {k: round(1e3 * v / frames, 2) for k, v in parts.items()}
    # CPU seconds of this process (all its threads, the renderer's included): robust to other work on the machine
    cpu_ms = round(1e3 * cpu / frames, 2)
    return {"frame_ms": round(sum(ms.values()), 2), "frame_cpu_ms": cpu_ms, "breakdown_ms": ms, **out}


def _pick_and_insert(with_perception: bool, hz: float = 10.0, m1: M1 = "depth") -> dict[str, Any]:
    from execution.perception_backends import RuntimePerception
    from schemas.bt import Action
    from schemas.world import Fact, WorldState
    from sim.panda import Panda
    from sim.poses import GroundTruthPoses
    from sim.world import SimWorld
    from skills import SKILLS

    world = SimWorld()
    robot = Panda(world)
    # the executor's perception: M1 + M2 + rules on rendered frames, a held part from kinematics
    rt = RuntimePerception(world, robot, world.scene, m1=m1) if with_perception else None
    poses = rt.poses if rt is not None else GroundTruthPoses(world)
    tool, part, target = hand_insertion(world.scene)
    state = WorldState(facts=(Fact(predicate="pose_is_known", args=(part,)),))
    steps = [
        ("pick_up", (world.scene.robot, tool, part)),
        ("insert", (tool, part, target)),
    ]
    outcome = []
    perception_s = 0.0
    frames = 0
    t_start = time.perf_counter()
    c_start = time.process_time()
    sim0 = world.time
    next_frame = world.time
    if rt is not None:
        rt.runtime.retrieve_pose(part)
    for name, args in steps:
        skill = SKILLS[name](robot, poses, *args)
        skill.start()
        status = skill.step()
        while not status.done:
            if rt is not None and world.time >= next_frame:
                p0 = time.perf_counter()
                moving = frozenset({robot.held}) if robot.held else frozenset()
                state = rt.update(state, Action(action=name, args=args), moving)
                perception_s += time.perf_counter() - p0
                frames += 1
                next_frame += 1.0 / hz
            status = skill.step()
        if rt is not None:
            rt.action_ended()
        why = f" ({status.reason}: {status.detail})" if status.reason else ""
        outcome.append(f"{name}: {status.state.value}{why}")
    wall = time.perf_counter() - t_start
    cpu = time.process_time() - c_start
    sim = world.time - sim0
    if rt is not None:
        rt.close()
    world.close()
    out: dict[str, Any] = {
        "sim_s": round(sim, 2),
        "wall_s": round(wall, 2),
        "real_time_factor": round(sim / wall, 2),
        "real_time_factor_cpu": round(sim / max(cpu, 1e-9), 2),
        "skills": outcome,
    }
    if rt is not None:
        out.update(frames=frames, perception_ms_per_frame=round(1e3 * perception_s / max(1, frames), 2))
    return out


def main() -> None:
    """Run the measurements and print one JSON object (each M1's frame split and 10 Hz real-time factor)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != here]  # this file would shadow the package
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    args = parser.parse_args()
    result = {
        "resolution": "320x240",
        "perception_frame": {m1: _frame_breakdown(args.frames, m1) for m1 in ("depth", "segmentation")},
        "physics_ik": _pick_and_insert(False),
        "physics_ik_perception_10hz": {m1: _pick_and_insert(True, m1=m1) for m1 in ("depth", "segmentation")},
        "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "load_1min": round(os.getloadavg()[0], 2),
        "cores": os.cpu_count(),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
