"""Batch planning on a team's set-up: ``video2bt deploy`` puts the plan flow and an inbox on a process work
pool of a real Prefect server; two ``video2bt worker`` processes with their own data dir and Prefect home (two
hosts) share the runs; the store is one PostgreSQL database."""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

import httpx
import pytest

from demo.copies import distinct_copies
from storage import Store
from tests.flows.plan_processes import descriptor_pipeline
from tests.flows.team_processes import create_run, flow_runs, inbox_on_two_hosts, outputs, state_of, wait_until

pytestmark = pytest.mark.slow

VIDEOS = int(os.environ.get("VIDEO2BT_TEAM_VIDEOS", "12"))
"""How many videos go into the inbox (issue #29's 12: about 4 minutes on 2 cores; fewer for a quick look)."""


FINAL = ("COMPLETED", "FAILED", "CRASHED", "CANCELLED")


def _pass(api: str, deployment_id: str) -> None:
    """One more pass of the inbox, beside its schedule (as a second scheduler or a person pressing Run would)."""
    answer = httpx.post(f"{api}/deployments/{deployment_id}/create_flow_run", json={}, timeout=30)
    answer.raise_for_status()


def test_inbox_videos_are_each_planned_once_by_two_workers(
    real_server: str, pg_url: str, demo_video: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIDEO2BT_DB", pg_url)
    inbox, workers = inbox_on_two_hosts(real_server, pg_url, tmp_path, "team")

    def logs() -> str:
        return outputs(workers)

    def completed() -> list[str]:
        with Store() as store:
            return [r.inputs["video_sha256"] for r in store.runs("plan") if r.status == "completed"]

    try:
        made = distinct_copies(demo_video, tmp_path / "made", VIDEOS)
        for video in made:
            video.rename(inbox / video.name)  # whole files only: a pass must not see one half written
        found = httpx.get(f"{real_server}/deployments/name/inbox/inbox", timeout=30)
        assert found.status_code == 200, found.text
        inbox_id = found.json()["id"]
        _pass(real_server, inbox_id)
        _pass(real_server, inbox_id)  # two passes at once see the same new videos
        took = wait_until(f"{VIDEOS} videos planned", lambda: len(completed()) >= VIDEOS, 900, logs)
        # a whole run (plan → match → execute) as a deployment too, on whichever worker is free
        video = sorted(inbox.glob("*.mp4"))[0]
        assembled = create_run(
            real_server, "assemble/assemble", {"video": str(video), "pipeline": descriptor_pipeline(tmp_path)}
        )
        wait_until("the assemble run ended", lambda: state_of(real_server, assembled)[0] in FINAL, 900, logs)
        passes_before = len(flow_runs(real_server, "inbox/inbox"))
        wait_until("two more inbox passes", lambda: len(flow_runs(real_server, "inbox/inbox")) >= passes_before + 2,
                   120, logs)  # fmt: skip
    finally:
        stopped = [w.stop() for w in workers]
    print(f"{VIDEOS} videos planned in {took:.0f} s by 2 workers; workers stopped in {stopped}")
    assert state_of(real_server, assembled) == ("COMPLETED", "Completed"), logs()
    with Store() as store:
        (whole,) = store.runs("assemble")
        executed = {a.name for a in store.artifacts(whole.id, "execute")}
        runs = store.runs("plan")
        names = Counter((a.run_id, a.stage, a.name) for r in runs for a in store.artifacts(r.id))
    by_video = Counter(r.inputs["video_sha256"] for r in runs)
    assert len(by_video) == VIDEOS and set(by_video.values()) == {1}, by_video  # each video planned exactly once
    assert {r.status for r in runs} == {"completed"}
    assert set(names.values()) == {1}  # every artifact stored once
    plan_runs = flow_runs(real_server, "plan/plan")
    assert len(plan_runs) == VIDEOS, [r["name"] for r in plan_runs]  # one Prefect flow run per video, too
    ran_by = Counter(str(r.provenance.get("worker", "")).rsplit("-", 1)[-1] for r in runs)
    assert len(ran_by) == 2, ran_by  # both workers planned some
    assert max(stopped) < 15, stopped  # SIGTERM ends a worker promptly (Prefect's alone took over 30 s)
    assert not any(p.name.endswith(".tmp") for p in inbox.iterdir())
    assert whole.status == "completed" and whole.provenance.get("worker"), whole
    assert "report" in executed, executed
