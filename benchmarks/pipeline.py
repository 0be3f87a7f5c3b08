"""End-to-end demo time split by stage, and the time of a fully cached second run. Prints one JSON object.

On a fresh data dir, as a user meets it: ``video2bt setup`` first (the Panda model checked, the Whisper model
joined, the learned matcher trained: timed on its own as ``setup_s``), then the main job (`video2bt demo`)
twice: the first run renders, transcribes, plans, matches, executes and reports (issue 30 asks ≤ 60 s for
it: ``first_over_target``); the second finds every stage in the cache.

    .venv/bin/python benchmarks/pipeline.py [DISTURBANCE]
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from _setup import fresh_environment, peak_rss_mib

DEMO_TARGET_S = 60.0
"""Issue 30's bar for the demo after setup on a fresh data dir."""


def _setup() -> float:
    """``video2bt setup`` in this data dir (the environment fresh_environment set), as a user runs it first;
    its wall time (s)."""
    exe = shutil.which("video2bt", path=str(Path(sys.executable).parent))
    if exe is None:
        raise SystemExit(f"no video2bt beside {sys.executable}: run `make setup` first")
    t0 = time.perf_counter()
    done = subprocess.run([exe, "setup"], capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"video2bt setup failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    return time.perf_counter() - t0


def main() -> None:
    work = fresh_environment("video2bt-bench-pipeline-")
    from flows.pipelines import demo_flow
    from storage import Store

    disturbance = sys.argv[1] if len(sys.argv) > 1 else "I"
    setup_s = _setup()
    t0 = time.perf_counter()
    first = demo_flow(str(work / "out"), disturbance=disturbance)
    first_s = time.perf_counter() - t0
    first_rss = peak_rss_mib()  # the first run is the one that does everything
    t0 = time.perf_counter()
    second = demo_flow(str(work / "out"), disturbance=disturbance)
    second_s = time.perf_counter() - t0
    with Store() as store:
        stages = {k.removeprefix("stage_seconds."): round(v, 2) for k, (v, _u) in store.metrics(first["run_id"]).items()
                  if k.startswith("stage_seconds.")}  # fmt: skip
    report = first["report"]
    print(json.dumps({
        "setup_s": round(setup_s, 1),
        "first_run_s": round(first_s, 1),
        "first_over_target": round(first_s / DEMO_TARGET_S, 3),
        "stages_s": stages,
        "stages_total_s": round(sum(stages.values()), 1),
        "overhead_s": round(first_s - sum(stages.values()), 1),
        "cached_run_s": round(second_s, 1),
        "cached_over_first": round(second_s / first_s, 3),
        "cached_stages": second["stages"],
        "peak_rss_mib": first_rss,
        "execution": {"success": report["success"], "completed": report["completed"], "subtasks": report["subtasks"],
                      "disturbance": report["disturbance"], "sim_time_s": report["sim_time_s"]},
    }))  # fmt: skip


if __name__ == "__main__":
    main()
