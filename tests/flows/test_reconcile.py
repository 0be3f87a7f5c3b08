"""The store and a real Prefect server agree on how runs ended (:mod:`flows.reconcile`): a run whose process died
is Crashed in Prefect too, a run waiting at a review whose flow run ended is ended in the store, saying why."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path
from uuid import UUID

import pytest
from prefect import flow
from prefect.client.orchestration import SyncPrefectClient, get_client
from prefect.settings import PREFECT_API_URL, temporary_settings
from prefect.states import Cancelled, Completed, Failed, Running, State, Suspended

from flows.reconcile import reconcile
from flows.worker import Reconciler
from storage import Store

pytestmark = pytest.mark.slow  # a real Prefect server


@flow(name="plan")
def _plan() -> None:
    """Only its name matters: the flow runs below are made on the server, never run."""


@pytest.fixture
def client(real_server: str) -> Iterator[SyncPrefectClient]:
    with temporary_settings(updates={PREFECT_API_URL: real_server}), get_client(sync_client=True) as c:
        yield c


def _flow_run(client: SyncPrefectClient, state: State) -> UUID:
    return client.create_flow_run(_plan, state=state).id


def _state(client: SyncPrefectClient, flow_run: UUID) -> str:
    found = client.read_flow_run(flow_run).state
    assert found is not None
    return found.type.value


def _killed_owner(db: Path, flow_run: UUID) -> str:
    """A store run of ``flow_run`` whose process is then killed (SIGKILL): its id."""
    script = textwrap.dedent(
        f"""
        import os, signal
        from storage import Store
        store = Store({str(db)!r})
        provenance = {{"flow_run_id": {str(flow_run)!r}}}
        print(store.start_run("plan", {{"video": "v.mp4"}}, provenance=provenance), flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    return proc.stdout.strip()


def _waiting(store: Store, flow_run: UUID) -> str:
    run = store.start_run("plan", {"video": str(flow_run)}, provenance={"flow_run_id": str(flow_run)})
    store.wait_for_review(run)
    return run


def test_a_run_whose_process_died_is_crashed_in_prefect_too(client: SyncPrefectClient, tmp_path: Path) -> None:
    db = tmp_path / "s.duckdb"
    lost, done = _flow_run(client, Running()), _flow_run(client, Running())
    crashed = _killed_owner(db, lost)
    finished = _killed_owner(db, done)
    client.set_flow_run_state(done, Completed(), force=True)  # Prefect already knows this one ended
    with Store(db) as store:
        first = reconcile(store)
        assert first.crashed_in_prefect == (crashed,) and first.ended_in_store == ()
        assert {r.id: r.status for r in store.runs()} == {crashed: "crashed", finished: "crashed"}
        assert reconcile(store).crashed_in_prefect == ()  # once is enough
    assert (_state(client, lost), _state(client, done)) == ("CRASHED", "COMPLETED")
    message = client.read_flow_run(lost).state.message  # type: ignore[union-attr]
    assert message and "its process is gone" in message and "is gone" in message.split("store:", 1)[1]


def test_a_run_waiting_at_a_review_ends_in_the_store_when_its_flow_run_ended(
    client: SyncPrefectClient, tmp_path: Path
) -> None:
    timed_out = _flow_run(client, Failed(message="The flow was paused and never resumed."))
    cancelled = _flow_run(client, Cancelled(message="cancelled from the UI"))
    suspended = _flow_run(client, Suspended(timeout_seconds=3600))
    with Store(tmp_path / "w.duckdb") as store:
        runs = {f: _waiting(store, f) for f in (timed_out, cancelled, suspended)}
        done = reconcile(store)
        assert sorted(done.ended_in_store) == sorted([runs[timed_out], runs[cancelled]])
        ended = {f: store.run(r) for f, r in runs.items()}
        assert reconcile(store).ended_in_store == ()
    assert ended[timed_out].status == "failed" and ended[timed_out].finished is not None
    assert "review was not answered before its timeout" in (ended[timed_out].error or "")
    assert ended[cancelled].status == "cancelled" and "cancelled from the UI" in (ended[cancelled].error or "")
    assert ended[suspended].status == "waiting"  # still waits for its reviewer


def test_a_resumed_run_is_not_ended_by_a_late_look(tmp_path: Path) -> None:
    with Store(tmp_path / "r.duckdb") as store:
        run = store.start_run("plan", {"video": "v"})
        store.wait_for_review(run)
        store.start_run("plan", {"video": "v"}, run_id=run)  # a worker took it up again
        assert store.end_waiting(run, "failed", "late") is False
        assert store.run(run).status == "running"
        store.finish_run(run, "completed")
        with pytest.raises(Exception, match=r"valid: \['failed', 'cancelled'\]"):
            store.end_waiting(run, "completed", "no")


def test_a_worker_says_once_that_it_cannot_reconcile(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("VIDEO2BT_DB", str(tmp_path / "no-such-folder" / "x" / "s.duckdb"))
    (tmp_path / "no-such-folder").write_text("a file where the store's folder should be")
    keeper = Reconciler(every_s=0.0)
    keeper.maybe()
    keeper.maybe()
    said = capsys.readouterr().out.splitlines()
    assert len(said) == 1 and said[0].startswith("video2bt: worker: could not reconcile the store"), said
