"""Matching benchmark: learned-matcher training from scratch, per-match time, and the study grid.

Prints ONE JSON object. Trains into a fresh temporary data dir unless ``--cached`` is given.
Usage: ``.venv/bin/python benchmarks/matching.py [--trials 15] [--cached] [--clutter]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

# benchmarks/perception.py would shadow the perception package when run as a script
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]


def main() -> None:
    """Run the benchmark and print its JSON."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--trials", type=int, default=15)
    parser.add_argument("--cached", action="store_true", help="reuse the cached model (no from-scratch training)")
    parser.add_argument("--clutter", action="store_true", help="the study on cluttered views (matching.clutter)")
    args = parser.parse_args()
    if not args.cached:
        os.environ["VIDEO2BT_HOME"] = tempfile.mkdtemp(prefix="video2bt-bench-")
    os.environ.setdefault("MUJOCO_GL", "egl")

    from matching.clutter import ClutterConfig
    from matching.descriptor import DescriptorMatcher
    from matching.learned import LearnedMatcher, TrainConfig, load_or_train
    from matching.study import format_table, run_study
    from specs import load_scene

    scene = load_scene()
    cfg = TrainConfig()
    t0 = time.perf_counter()
    model = load_or_train(scene, cfg)
    train_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    load_or_train(scene, cfg)
    load_s = time.perf_counter() - t0
    matchers = {"learned": LearnedMatcher(scene, cfg, model=model), "descriptor": DescriptorMatcher()}
    t0 = time.perf_counter()
    study = run_study(scene, matchers, trials=args.trials, clutter=ClutterConfig() if args.clutter else None)
    out = {
        "train_from_scratch_s": None if args.cached else round(train_s, 2),
        "train_meta": model.meta,
        "cached_load_s": round(load_s, 3),
        "study_s": round(time.perf_counter() - t0, 1),
        "per_view_ms": {
            k.removesuffix("_s").removesuffix("_match"): round(1000 * v, 1) for k, v in study.timings.items()
        },
        "detection_ok": study.detection_ok,
        "trials": args.trials,
        "table": format_table(study),
        **study.to_json(),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
