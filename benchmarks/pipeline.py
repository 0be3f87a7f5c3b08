"""End-to-end demo time split by stage, and the time of a fully cached second run. Prints one JSON object.

Runs the main job (`video2bt demo`) twice in a fresh data dir: the first run does everything a fresh
machine does (including training the learned matcher); the second finds every stage in the cache.
"""

from __future__ import annotations

import json
import sys
import time

from _setup import fresh_environment, peak_rss_mib


def main() -> None:
    work = fresh_environment("video2bt-bench-pipeline-")
    from flows.pipelines import demo_flow
    from storage import Store

    disturbance = sys.argv[1] if len(sys.argv) > 1 else "I"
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
        "first_run_s": round(first_s, 1),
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
