"""Batch planning throughput: videos per hour with 1 and with 2 ``video2bt worker`` processes on one machine.
Prints one JSON object.

One Prefect server (``prefect server start`` on 127.0.0.1), the store on a throwaway PostgreSQL cluster, one
rendered narrated demonstration remuxed into N files of their own (same streams, another sha256 each). For each
worker count a fresh pool and result folder; each worker has its own data dir and Prefect home and ``--limit 2``;
N ``plan/plan`` runs (``--review auto``) are created at once and timed until the last one completes.
Usage: ``python benchmarks/workers.py [N]`` (default 4).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
from _setup import ROOT, fresh_environment


def _run(api: str, store: str, work: Path, video: Path, workers: int, n: int) -> dict[str, float]:
    pool = f"bench-{workers}"
    env = {**os.environ, "VIDEO2BT_DB": store, "PYTHONPATH": str(ROOT), "PREFECT_WORKER_QUERY_SECONDS": "2"}
    env.pop("PREFECT_API_URL", None)
    cli = [sys.executable, "-m", "cli.main"]
    done = subprocess.run([*cli, "deploy", "--server", api, "--pool", pool], env=env, capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(done.stderr)
    procs = []
    for i in range(workers):
        home = work / f"{pool}-host{i}"
        host = env | {"VIDEO2BT_HOME": str(home), "PREFECT_HOME": str(home / "prefect")}
        command = [*cli, "worker", "--server", api, "--pool", pool, "--limit", "2", "--results", str(work / pool)]
        log = (work / f"{pool}-worker{i}.log").open("wb")
        procs.append(subprocess.Popen(command, env=host, stdout=log, stderr=subprocess.STDOUT, start_new_session=True))
    from demo.copies import distinct_copies

    try:
        deployment = httpx.get(f"{api}/deployments/name/plan/plan", timeout=30).json()["id"]
        videos = distinct_copies(video, work / pool, n, pool)
        start = time.monotonic()
        ids = [
            httpx.post(
                f"{api}/deployments/{deployment}/create_flow_run",
                json={"parameters": {"video": str(v), "review": "auto"}},
                timeout=30,
            ).json()["id"]
            for v in videos
        ]
        while True:
            states = [httpx.get(f"{api}/flow_runs/{i}", timeout=30).json()["state"]["type"] for i in ids]
            if all(s in ("COMPLETED", "FAILED", "CRASHED") for s in states):
                break
            time.sleep(1)
        took = time.monotonic() - start
    finally:
        for p in procs:
            p.send_signal(signal.SIGTERM)
        for p in procs:
            p.wait(timeout=60)
    return {"videos": n, "completed": states.count("COMPLETED"), "seconds": round(took, 1),
            "videos_per_hour": round(states.count("COMPLETED") / took * 3600, 1)}  # fmt: skip


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 4
    work = fresh_environment("video2bt-bench-workers-")
    from demo.copies import short_demo
    from flows.server import ensure_server, free_port
    from planning.wording import describe
    from specs import load_assembly, load_domain, load_scene
    from storage.pg_cluster import start_cluster

    cluster = start_cluster()
    os.environ.pop("PREFECT_API_URL", None)
    server = ensure_server(port=free_port(), log=work / "server.log", timeout_s=180)
    try:
        store = cluster.create_database("bench")
        scene, domain = load_scene(), load_domain()
        steps = load_assembly("gearset_3").steps[:2]  # two steps: the inbox's work is planning, not length
        video = short_demo(work / "demo.mp4", steps, [describe(s, "en", scene, domain) for s in steps], scene)
        one = _run(server.url, store, work, video, 1, n)
        two = _run(server.url, store, work, video, 2, n)
    finally:
        server.stop()
        cluster.stop()
    ratio = round(two["videos_per_hour"] / one["videos_per_hour"], 2) if one["videos_per_hour"] else None
    print(json.dumps({"cpus": os.cpu_count(), "one_worker": one, "two_workers": two, "ratio_2_to_1": ratio}))


if __name__ == "__main__":
    main()
