"""Scale-out: the planning evaluation's stage tasks run on a Dask cluster; DuckDB is written by the flow alone."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from flows.eval_planning import run_eval_planning
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


def test_eval_planning_on_a_local_dask_cluster(
    shared_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from distributed import Client, LocalCluster, get_task_stream
    from prefect.settings import PREFECT_API_URL

    # worker processes must report to this session's server, not start ephemeral ones of their own
    monkeypatch.setenv("PREFECT_API_URL", str(PREFECT_API_URL.value()))

    items = tmp_path / "items"
    items.mkdir()
    for suffix in (".yaml", ".wav"):
        shutil.copy(shared_dir / "narrations" / f"demo_01{suffix}", items / f"demo_01{suffix}")
    with (
        LocalCluster(
            n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None, memory_limit=0
        ) as cluster,
        Client(cluster) as client,
    ):
        with get_task_stream(client) as stream:  # its records arrive when the block closes
            report = run_eval_planning(items, None, workers=2, dask_address=cluster.scheduler_address)
        ran = {entry["key"].split("-")[0] for entry in stream.data}
        worker_pids = set(client.run(lambda: __import__("os").getpid()).values())
    assert worker_pids and __import__("os").getpid() not in worker_pids
    # the heavy stages ran as Dask tasks in the worker process
    assert any(k.startswith(("render", "transcribe")) for k in ran), ran
    assert report["overall"]["initial"]["TDA"] == 1.0 and report["items"][0]["id"] == "demo_01"
    with Store() as store:
        run = store.run(report["run_id"])
        assert run.status == "completed" and run.flow == "eval-planning"
        assert {a.stage for a in store.artifacts(run.id)} == {"item:demo_01"}
