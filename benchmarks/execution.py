"""Execution speed: wall time per simulated second for the 5-step assembly, and where the time goes.

Runs the canonical 5-step plan undisturbed on a fresh simulated cell (seed 0) and prints ONE JSON object:
wall seconds per simulated second, and the share of wall time in BT ticking, physics, IK + skill control,
perception (render + M1 + M2 + UpdateState) and the rest (building the cell, the executor's bookkeeping).

    .venv/bin/python benchmarks/execution.py [--perception runtime|oracle] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

# this script is called execution.py: keep its folder off sys.path so `execution` is the package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--perception", default="runtime", choices=("runtime", "oracle"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--assembly", default="gearset_5")
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    from bt.synthesize import synthesize_plan
    from execution.plant import Profile
    from execution.trial import run_trial
    from specs import load_assembly, load_domain, load_scene

    domain, scene = load_domain(), load_scene()
    t0 = time.perf_counter()
    plan = synthesize_plan(load_assembly(args.assembly).steps, domain, scene)
    synth = time.perf_counter() - t0
    profile = Profile()
    t1 = time.perf_counter()
    report = run_trial(plan, seed=args.seed, perception=args.perception, profile=profile)
    total = time.perf_counter() - t1
    s = profile.seconds
    physics = s.get("physics", 0.0)
    control = s.get("control", 0.0)  # IK + skill logic + the physics substeps inside each control period
    parts = {
        "bt_ticking": s.get("bt", 0.0),
        "physics": physics,
        "ik_and_skills": max(0.0, control - physics),
        "perception": s.get("perception", 0.0),
    }
    parts["other"] = max(0.0, total - sum(parts.values()))
    print(
        json.dumps(
            {
                "assembly": args.assembly,
                "perception": args.perception,
                "success": report.success,
                "completed": report.completed,
                "sim_time_s": round(report.sim_time_s, 2),
                "wall_time_s": round(total, 2),
                "wall_per_sim_s": round(total / max(report.sim_time_s, 1e-9), 4),
                "real_time_factor": round(report.sim_time_s / max(total, 1e-9), 2),
                "ticks": report.ticks,
                "bt_ticks_per_s": round(report.ticks / max(s.get("bt", 0.0), 1e-9), 1),
                "share": {k: round(v / total, 4) for k, v in parts.items()},
                "seconds": {k: round(v, 3) for k, v in parts.items()},
                "synthesis_s": round(synth, 4),
                "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
            }
        )
    )


if __name__ == "__main__":
    main()
