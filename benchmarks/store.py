"""Store write latency: a DuckDB file vs PostgreSQL, side by side in one run. Prints one JSON object.

Both stores live on this machine: the DuckDB file in a temp dir, PostgreSQL in a throwaway cluster on
127.0.0.1 (:mod:`storage.pg_cluster`, fsync on, as a real server), reached over TCP with a password. The
operations alternate between the two in every iteration, so both see the same load on the machine. Each is
what a flow does: open the store (migrations checked, crashed runs marked), start a run, store a stage
(three JSON artifacts and a 64 KB key frame, one transaction), beat the heartbeat, finish the run.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _stats(samples: list[float]) -> dict[str, float]:
    ordered = sorted(samples)
    return {
        "median_ms": round(statistics.median(ordered) * 1000, 3),
        "p95_ms": round(ordered[int(0.95 * (len(ordered) - 1))] * 1000, 3),
    }


def main() -> None:
    iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    os.environ.setdefault("VIDEO2BT_HOME", tempfile.mkdtemp(prefix="video2bt-bench-store-"))
    os.environ["VIDEO2BT_HEARTBEAT_S"] = "3600"  # the benchmark beats by hand
    from storage import Store
    from storage.pg_cluster import start_cluster

    cluster = start_cluster(durable=True)
    try:
        locations: dict[str, str | Path] = {
            "duckdb_file": Path(os.environ["VIDEO2BT_HOME"]) / "bench.duckdb",
            "postgresql": cluster.create_database("bench"),
        }
        stores = {name: Store(location) for name, location in locations.items()}
        samples: dict[str, dict[str, list[float]]] = {name: {} for name in stores}
        frame = os.urandom(64 * 1024)

        def timed(name: str, op: str, call: Callable[[], object]) -> object:
            start = time.perf_counter()
            value = call()
            samples[name].setdefault(op, []).append(time.perf_counter() - start)
            return value

        for i in range(iterations):
            for name, store in stores.items():
                timed(name, "open", lambda loc=locations[name]: Store(loc).close())  # type: ignore[misc]
                inputs = {"video": f"v{i}.mp4"}
                run = str(timed(name, "start_run", lambda s=store, inp=inputs: s.start_run("plan", inp)))
                stage = {"plan": {"steps": list(range(40)), "i": i}, "checks": {"ok": True}, "meta": {"n": i},
                         "frame": frame}  # fmt: skip
                timed(name, "save_stage", lambda s=store, r=run, st=stage: s.save_stage(r, "interpret", st))
                timed(name, "heartbeat", lambda s=store, r=run: s.heartbeat(r))
                timed(name, "finish_run", lambda s=store, r=run: s.finish_run(r, "completed"))
        for store in stores.values():
            store.close()
    finally:
        cluster.stop()
    result: dict[str, object] = {"iterations": iterations, "cpus": os.cpu_count()}
    for name, ops in samples.items():
        result[name] = {op: _stats(values) for op, values in ops.items()}
    result["postgresql_over_duckdb_median"] = {
        op: round(statistics.median(samples["postgresql"][op]) / statistics.median(samples["duckdb_file"][op]), 3)
        for op in samples["duckdb_file"]
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
