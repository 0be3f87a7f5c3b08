"""A worker killed mid-plan (``kill -9``, its host gone): the store records the run crashed, the inbox's next pass
plans the video again in the same store record, on the other worker, with the stages done before cached."""

from __future__ import annotations

import os
import signal
from collections import Counter
from pathlib import Path
from uuid import UUID

import pytest
from prefect.client.orchestration import get_client
from prefect.settings import PREFECT_API_URL, temporary_settings

from demo.copies import distinct_copies
from storage import Store
from tests.flows.team_processes import inbox_on_two_hosts, outputs, wait_until

pytestmark = pytest.mark.slow


def test_a_worker_killed_mid_plan_leaves_its_run_to_the_other(
    real_server: str, pg_url: str, demo_video: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIDEO2BT_DB", pg_url)
    inbox, workers = inbox_on_two_hosts(real_server, pg_url, tmp_path, "killed")

    def logs() -> str:
        return outputs(workers)

    def transcribed() -> bool:
        with Store() as store:
            return any(r.status == "running" and store.artifacts(r.id, "transcribe") for r in store.runs("plan"))

    try:
        (video,) = distinct_copies(demo_video, tmp_path / "made", 1)
        video.rename(inbox / video.name)
        wait_until("the video's transcript is stored", transcribed, 600, logs)
        with Store() as store:
            (run,) = store.runs("plan")
        pid = int(str(run.provenance["worker"]).rsplit("-", 1)[1])
        (killed,) = [w for w in workers if w.proc.pid == pid]
        (other,) = [w for w in workers if w is not killed]
        os.kill(pid, signal.SIGKILL)  # the host goes: its watchdog takes the Prefect worker and the flow run along

        def completed() -> bool:
            with Store() as store:
                return store.run(run.id).status == "completed"

        wait_until("the run completed by the other worker", completed, 600, logs)
    finally:
        for w in workers:
            w.stop()
    with Store() as store:
        runs = store.runs("plan")
        assert [r.id for r in runs] == [run.id]  # the same record, crashed and then taken up again
        states = {a.stage: a.json()["state"] for a in store.artifacts(run.id) if a.name == "stage_state"}
        names = Counter((a.stage, a.name) for a in store.artifacts(run.id))
    assert states["transcribe"] == "Cached", states  # done by the killed worker, found in the shared results
    assert set(names.values()) == {1}  # nothing stored twice
    assert "transcribe cached" in other.output(), other.output()[-3000:]
    # the killed flow run is not left Running in the server's UI: the store's news reached Prefect
    with temporary_settings(updates={PREFECT_API_URL: real_server}), get_client(sync_client=True) as client:
        lost = client.read_flow_run(UUID(str(run.provenance["flow_run_id"]))).state
    assert lost is not None and lost.type.value == "CRASHED", lost
    assert lost.message and "its process is gone" in lost.message
