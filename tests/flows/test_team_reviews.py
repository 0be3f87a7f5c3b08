"""Reviews that wait without a worker: in deployment runs a review suspends the run (its process ends, its worker
slot is free), the store shows it waiting; answered, it runs again from the top on another worker (another
host's data dir and Prefect home, the same result storage) with its earlier stages cached and the answer
delivered."""

from __future__ import annotations

from pathlib import Path

import pytest

from demo.copies import distinct_copies
from storage import Store
from tests.flows.plan_processes import cli, resume
from tests.flows.team_processes import create_run, host_env, outputs, start_worker, state_of, wait_until

pytestmark = pytest.mark.slow


def test_runs_waiting_at_reviews_free_their_worker_and_resume_on_another(
    real_server: str, pg_url: str, demo_video: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIDEO2BT_DB", pg_url)
    results = tmp_path / "results"
    hosts = [host_env(tmp_path / f"host{i}", pg_url) | {"PREFECT_WORKER_QUERY_SECONDS": "2"} for i in range(2)]
    deployed = cli(hosts[0], "deploy", "--server", real_server, "--pool", "reviews")
    assert deployed.returncode == 0, deployed.stderr[-3000:]
    videos = distinct_copies(demo_video, tmp_path / "videos", 4)
    first = start_worker(hosts[0], real_server, "reviews", tmp_path / "first.log", "--results", str(results))
    workers = [first]

    def logs() -> str:
        return outputs(workers)

    def store_status() -> dict[str, str]:
        with Store() as store:
            return {str(r.provenance.get("flow_run_id")): r.status for r in store.runs("plan")}

    try:
        reviewed = [create_run(real_server, "plan/plan", {"video": str(v), "review": "ui"}) for v in videos[:3]]
        wait_until(
            "3 runs suspended at their first review",
            lambda: all(state_of(real_server, r) == ("PAUSED", "Suspended") for r in reviewed), 900, logs,
        )  # fmt: skip
        waiting = store_status()
        assert [waiting.get(r) for r in reviewed] == ["waiting"] * 3, waiting  # not running, not crashed
        with Store() as store:
            store.mark_crashed()  # what any process opening the store does: a waiting run has no owner to lose
            ids = {str(r.provenance["flow_run_id"]): r.id for r in store.runs("plan")}
        assert [store_status()[r] for r in reviewed] == ["waiting"] * 3

        fourth = create_run(real_server, "plan/plan", {"video": str(videos[3]), "review": "auto"})
        started = wait_until(
            "a 4th run starts on the 2-slot worker", lambda: state_of(real_server, fourth)[0] != "SCHEDULED", 60, logs
        )
        wait_until("the 4th run completes", lambda: state_of(real_server, fourth)[0] == "COMPLETED", 600, logs)

        first.stop()  # the first host goes; another one answers the reviews' runs
        workers.append(
            start_worker(hosts[1], real_server, "reviews", tmp_path / "second.log", "--results", str(results))
        )
        answered: dict[str, int] = {r: 0 for r in reviewed}

        def all_done() -> bool:
            for r in reviewed:
                if state_of(real_server, r) == ("PAUSED", "Suspended"):
                    resume(real_server, r)
                    answered[r] += 1
            return all(state_of(real_server, r)[0] == "COMPLETED" for r in reviewed)

        resumed_in = wait_until("the 3 reviewed runs complete once answered", all_done, 900, logs)
    finally:
        for w in workers:
            w.stop()
    print(f"4th run started {started:.1f} s after it was made while 3 runs waited; the 3 completed {resumed_in:.0f} s "
          f"after the first answers; answers per run {answered}")  # fmt: skip
    assert started < 15, started
    assert first.proc.returncode is not None  # stopped before the answers: the second host's worker went on
    assert workers[1].output().count("video2bt: transcribe cached") >= 3, workers[1].output()[-3000:]
    assert set(answered.values()) == {2}, answered  # interpret, then synthesize: each review suspended once
    with Store() as store:
        for r in reviewed:
            run = store.run(ids[r])  # the same store record, waiting and then completed
            assert run.status == "completed", run
            states = {a.stage: a.json() for a in store.artifacts(run.id) if a.name == "stage_state"}
            assert states["transcribe"]["state"] == "Cached", states  # ran on the first host, cached on the second
            reviews = store.reviews(run.id)
            assert [(rv.stage, rv.approved, rv.reviewer) for _, rv in reviews] == [
                ("interpret", True, "tester"), ("synthesize", True, "tester"),
            ]  # fmt: skip
