"""Batch planning throughput: videos per hour with 1 and with 2 ``video2bt worker`` processes on one machine.
Prints one JSON object.

One Prefect server (``prefect server start`` on 127.0.0.1), the store on a throwaway PostgreSQL cluster, one
rendered narrated demonstration remuxed into N files of their own (same streams, another sha256 each). For each
worker count a fresh pool and result folder; each worker has its own data dir and Prefect home and ``--limit 2``;
N ``plan/plan`` runs (``--review auto``) are created at once and timed until the last one completes.

Beside the throughput, what a team's sizing rests on (the README's "100 hosts" paragraph), per plan run: the
Prefect server's CPU seconds, the task runs and log lines it records, the store's bytes (artifacts) and the
result storage's bytes, and the most connections the store's PostgreSQL saw at once (sampled every 0.5 s).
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
import psutil
from _setup import ROOT, fresh_environment


class Sampler:
    """The most connections to the store's PostgreSQL cluster at once, sampled every 0.5 s in a thread."""

    def __init__(self, admin_url: str) -> None:
        import threading

        self.admin_url, self.most, self._stop = admin_url, 0, threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()

    def _sample(self) -> None:
        import psycopg

        with psycopg.connect(self.admin_url, autocommit=True) as con:
            while not self._stop.wait(0.5):
                row = con.execute(
                    "SELECT count(*) FROM pg_stat_activity WHERE backend_type = 'client backend'"
                ).fetchone()
                self.most = max(self.most, int(row[0]) - 1 if row else 0)  # not this sampler's own

    def stop(self) -> int:
        self._stop.set()
        self._thread.join()
        return self.most


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process and everything under it."""
    procs = [psutil.Process(pid)]
    procs += procs[0].children(recursive=True)
    total = 0.0
    for p in procs:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            continue
    return total


def _bytes_under(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) if folder.is_dir() else 0


def _sizing(api: str, store: str, ids: list[str], results: Path) -> dict[str, float]:
    """Per plan run: task runs and log lines on the server, artifact bytes in the store, bytes of results."""
    import psycopg

    flows = {"flow_runs": {"id": {"any_": ids}}}
    tasks = httpx.post(f"{api}/task_runs/count", json=flows, timeout=30).json()
    logs = httpx.post(f"{api}/logs/filter", json={"logs": {"flow_run_id": {"any_": ids}}, "limit": 200}, timeout=30)
    with psycopg.connect(store) as con:
        row = con.execute(
            "SELECT count(DISTINCT run_id), coalesce(sum(coalesce(octet_length(payload::text), 0) + "
            "coalesce(octet_length(blob), 0)), 0) FROM artifacts"
        ).fetchone()
    runs, stored = (int(row[0]), int(row[1])) if row else (0, 0)
    n = max(len(ids), 1)
    return {
        "task_runs_per_run": round(tasks / n, 1), "log_lines_per_run": round(len(logs.json()) / n, 1),
        "store_kib_per_run": round(stored / max(runs, 1) / 1024, 1),
        "results_kib_per_run": round(_bytes_under(results) / n / 1024, 1),
    }  # fmt: skip


def _run(
    api: str, server_pid: int, store: str, admin: str, work: Path, video: Path, workers: int, n: int
) -> dict[str, float]:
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
        command = [
            *cli,
            "worker",
            "--server",
            api,
            "--pool",
            pool,
            "--limit",
            "2",
            "--results",
            str(work / pool / "results"),
        ]
        log = (work / f"{pool}-worker{i}.log").open("wb")
        procs.append(subprocess.Popen(command, env=host, stdout=log, stderr=subprocess.STDOUT, start_new_session=True))
    from demo.copies import distinct_copies

    try:
        deployment = httpx.get(f"{api}/deployments/name/plan/plan", timeout=30).json()["id"]
        videos = distinct_copies(video, work / pool, n, pool)
        sampler, server_cpu = Sampler(admin), _cpu_s(server_pid)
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
        server_cpu, connections = _cpu_s(server_pid) - server_cpu, sampler.stop()
    finally:
        for p in procs:
            p.send_signal(signal.SIGTERM)
        for p in procs:
            p.wait(timeout=60)
    return {
        "videos": n, "completed": states.count("COMPLETED"), "seconds": round(took, 1),
        "videos_per_hour": round(states.count("COMPLETED") / took * 3600, 1),
        "server_cpu_s_per_run": round(server_cpu / n, 2), "most_store_connections": connections,
        "store_connections_per_slot": round(connections / (2 * workers), 2),
    } | _sizing(api, store, ids, work / pool / "results")  # fmt: skip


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
        admin = cluster.url()
        assert server.process is not None  # started here, on a free port
        server_pid = server.process.pid
        scene, domain = load_scene(), load_domain()
        steps = load_assembly("gearset_3").steps[:2]  # two steps: the inbox's work is planning, not length
        video = short_demo(work / "demo.mp4", steps, [describe(s, "en", scene, domain) for s in steps], scene)
        # a database per worker count: each one's bytes per run are its own
        one = _run(server.url, server_pid, cluster.create_database("bench1"), admin, work, video, 1, n)
        two = _run(server.url, server_pid, cluster.create_database("bench2"), admin, work, video, 2, n)
    finally:
        server.stop()
        cluster.stop()
    ratio = round(two["videos_per_hour"] / one["videos_per_hour"], 2) if one["videos_per_hour"] else None
    print(json.dumps({"cpus": os.cpu_count(), "one_worker": one, "two_workers": two, "ratio_2_to_1": ratio}))


if __name__ == "__main__":
    main()
