"""A running run whose process died is crashed the next time anything opens the store."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path

import duckdb
import pytest

from storage import Store
from storage.liveness import gone_reason, process_start, this_process
from storage.migrations import MIGRATIONS
from tests.storage.conftest import StoreAt


def _killed_owner(db: str | Path) -> tuple[str, int]:
    """A run started by a process that is then killed with SIGKILL: (run id, its pid)."""
    script = textwrap.dedent(
        f"""
        import os, signal
        from storage import Store
        store = Store({str(db)!r})
        run = store.start_run("plan", {{"video": "v.mp4"}})
        print(run, os.getpid(), flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    run, pid = proc.stdout.split()
    return run, int(pid)


def test_a_killed_owner_reads_as_crashed_and_the_next_writer_records_it(store_at: StoreAt) -> None:
    db = store_at("k")
    run, pid = _killed_owner(db)
    with Store(db, read_only=True) as store:
        seen = store.run(run)
        assert seen.status == "crashed"
        assert f"process {pid} on {socket.gethostname()} is gone" in (seen.error or "")
        assert f"video2bt rerun {run[:12]}" in (seen.error or "")
        assert store._rows("SELECT status FROM runs", []) == [{"status": "running"}]  # read-only: not written
    with Store(db) as store:  # any writer's open records it
        assert store._rows("SELECT status FROM runs", []) == [{"status": "crashed"}]
        assert store.run(run).finished is not None
        again = store.start_run("plan", {"video": "v.mp4"}, run_id=run)  # a rerun owns it now
        assert store.run(again).status == "running" and store.run(again).error is None
        store.finish_run(again, "completed")
    with Store(db) as store:
        assert store.run(run).status == "completed"


def test_a_live_owner_keeps_its_run_running(store_at: StoreAt) -> None:
    db = store_at("live")
    with Store(db) as store:
        run = store.start_run("plan", {})
        with Store(db) as other:  # another open (a writer) must not take a live run for a crashed one
            assert other.mark_crashed() == []
            assert other.run(run).status == "running"


def test_a_recycled_pid_is_not_the_owner(store_at: StoreAt) -> None:
    db = store_at("pid")
    if process_start(os.getpid()) is None:
        pytest.skip("no /proc: process start times are unknown here")
    with Store(db) as store:
        run = store.start_run("plan", {})
        store.close()  # no heartbeat
        with store.transaction() as cur:  # the same pid, but a process started at another time
            cur.execute("UPDATE runs SET owner_start = 'another-boot:1' WHERE id = ?", [run])
        Store(db).close()  # the next open records it
        assert store._rows("SELECT status FROM runs", []) == [{"status": "crashed"}]
        assert "the pid now belongs to another process" in (store.run(run).error or "")


def test_another_hosts_run_is_judged_by_its_heartbeat(tmp_path: Path) -> None:
    now = datetime.now(UTC)
    assert gone_reason(1, "elsewhere", None, now - timedelta(seconds=30), now) is None
    reason = gone_reason(1, "elsewhere", None, now - timedelta(hours=1), now)
    assert reason is not None and "no heartbeat since" in reason
    me = this_process()
    assert gone_reason(me.pid, me.host, me.start, now - timedelta(days=3), now) is None  # here, the pid decides


def test_the_heartbeat_advances_while_the_owner_lives_and_stops_with_the_run(
    store_at: StoreAt, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIDEO2BT_HEARTBEAT_S", "0.2")
    db = store_at("hb")
    with Store(db) as store:
        run = store.start_run("plan", {})

        def beat() -> datetime:
            return store._rows("SELECT heartbeat FROM runs WHERE id = ?", [run])[0]["heartbeat"]

        first = beat()
        time.sleep(1.0)
        assert beat() > first
        store.finish_run(run, "completed")
        time.sleep(0.3)
        stopped = beat()
        time.sleep(0.6)
        assert beat() == stopped


def test_a_running_run_of_an_older_store_is_crashed(tmp_path: Path) -> None:
    db = tmp_path / "v2.duckdb"
    con = duckdb.connect(str(db))
    con.execute("CREATE TABLE schema_version (version INTEGER PRIMARY KEY, applied TIMESTAMPTZ)")
    for version, _d, sql in MIGRATIONS[:2]:
        con.execute(sql)
        con.execute("INSERT INTO schema_version VALUES (?, now())", [version])
    con.execute(
        "INSERT INTO runs (id, flow, inputs_sha256, inputs, status, started) VALUES "
        "('old', 'plan', 'x', '{}', 'running', now()), ('done', 'plan', 'y', '{}', 'completed', now())"
    )
    con.close()
    with Store(db, read_only=True) as store:  # an old store stays readable, without migrating it
        assert store.schema_version() == 2
        assert {r.id: r.status for r in store.runs()} == {"old": "crashed", "done": "completed"}
    with Store(db) as store:
        assert store.schema_version() == MIGRATIONS[-1][0]
        assert store._rows("SELECT id, status FROM runs ORDER BY id", []) == [
            {"id": "done", "status": "completed"},
            {"id": "old", "status": "crashed"},
        ]


def test_another_hosts_run_is_crashed_once_its_heartbeat_is_stale_and_not_before(store_at: StoreAt) -> None:
    db = store_at("hosts")
    with Store(db) as store:
        fresh, stale = store.start_run("plan", {"v": 1}), store.start_run("plan", {"v": 2})
        store.close()  # no heartbeats of this process: the rows now say what the other host last wrote
        with store.transaction() as cur:
            cur.execute(
                "UPDATE runs SET owner_host = 'worker-7', owner_pid = 1, heartbeat = ? WHERE id = ?",
                [datetime.now(UTC) - timedelta(seconds=30), fresh],
            )
            cur.execute(
                "UPDATE runs SET owner_host = 'worker-7', owner_pid = 1, heartbeat = ? WHERE id = ?",
                [datetime.now(UTC) - timedelta(hours=1), stale],
            )
    with Store(db) as store:  # a writer on this host opens the shared store
        assert store.run(fresh).status == "running" and store.run(fresh).host == "worker-7"
        crashed = store.run(stale)
        assert crashed.status == "crashed" and "process 1 on worker-7 sent no heartbeat since" in (crashed.error or "")
        assert store._rows("SELECT status FROM runs WHERE id = ?", [stale]) == [{"status": "crashed"}]
