"""The artifact store: migrations, all-or-nothing stages, a second process, reads (``store_at``: on a DuckDB file
and on PostgreSQL; the tests of DuckDB's file lock and of a file's bytes on DuckDB only)."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import textwrap
import time
from datetime import UTC, datetime
from pathlib import Path

import duckdb
import pytest

from schemas import ExecutionReport, Review, Subtask, TaskPlan
from storage import Store, StoreError, StoreLockedError, StoreVersionError
from storage.migrations import LATEST, MIGRATIONS
from tests.storage.conftest import StoreAt


def _plan() -> TaskPlan:
    return TaskPlan(subtasks=(Subtask(skill="insert", part="gear1", target="shaft1"),), language="en")


def test_migrations_are_applied_once_and_idempotent(store_at: StoreAt) -> None:
    db = store_at("a")
    with Store(db) as store:
        assert store.schema_version() == LATEST
        assert store.migrate() == LATEST
    with Store(db) as store:
        rows = store._rows("SELECT version FROM schema_version ORDER BY version", [])
        assert [r["version"] for r in rows] == [v for v, _d, _s in MIGRATIONS]


def test_an_old_file_is_migrated_forward(tmp_path: Path) -> None:
    db = tmp_path / "old.duckdb"
    con = duckdb.connect(str(db))
    con.execute("CREATE TABLE schema_version (version INTEGER PRIMARY KEY, applied TIMESTAMPTZ)")
    con.execute(MIGRATIONS[0][2])
    con.execute("INSERT INTO schema_version VALUES (1, now())")
    con.execute("INSERT INTO runs VALUES ('r1', 'plan', 'abc', '{}', 'completed', now(), now(), NULL)")
    con.close()
    with Store(db) as store:
        assert store.schema_version() == LATEST
        run = store.run("r1")
        assert run.status == "completed" and run.parent is None


def test_stage_round_trip_and_nothing_stored_twice(store_at: StoreAt) -> None:
    with Store(store_at("s")) as store:
        run = store.start_run("plan", {"video": "abc"})
        shas = store.save_stage(run, "interpret", {"task_plan": _plan(), "frame": b"\x00\x01", "meta": {"n": 1}})
        again = store.save_stage(run, "interpret", {"task_plan": _plan()})
        assert again["task_plan"] == shas["task_plan"]
        arts = store.artifacts(run)
        assert [(a.name, a.kind) for a in arts] == [("task_plan", "json"), ("frame", "blob"), ("meta", "json")]
        assert TaskPlan.model_validate_json(store.artifact(run, "interpret", "task_plan").payload or "") == _plan()
        assert store.artifact(run, "interpret", "frame").blob == b"\x00\x01"
        with pytest.raises(StoreError, match="has no artifact interpret/nope; stage 'interpret' has"):
            store.artifact(run, "interpret", "nope")


def test_a_failing_stage_leaves_no_partial_artifacts(store_at: StoreAt) -> None:
    with Store(store_at("t")) as store:
        run = store.start_run("plan", {})
        with pytest.raises(RuntimeError), store.transaction() as cur:
            cur.execute(
                "INSERT INTO artifacts (run_id, stage, name, kind, payload, sha256, created) "
                "VALUES (?, 's', 'a', 'json', '1', 'x', now())",
                [run],
            )
            raise RuntimeError("stage crashed halfway")
        assert store.artifacts(run) == []


def test_a_killed_process_mid_transaction_leaves_no_partial_stage(store_at: StoreAt) -> None:
    db = store_at("k")
    with Store(db) as store:
        run = store.start_run("plan", {})
    script = textwrap.dedent(
        f"""
        import os, signal
        from storage import Store
        store = Store({str(db)!r})
        with store.transaction() as cur:
            for i in range(50):
                cur.execute("INSERT INTO artifacts (run_id, stage, name, kind, payload, sha256, created) "
                            "VALUES (?, 'synthesize', ?, 'json', '1', 'x', now())", [{run!r}, f"a{{i}}"])
            os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    with Store(db) as store:
        assert store.artifacts(run) == []
        assert store.run(run).status == "running"


def test_second_process_retries_then_fails_clearly(tmp_path: Path) -> None:
    db = tmp_path / "l.duckdb"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            # a session holds the file (the store itself holds it only for each call)
            f"from storage import Store; import time; s = Store({str(db)!r})\n"
            "with s.session(): print('ready', flush=True); time.sleep(30)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "ready"
        start = time.monotonic()
        with pytest.raises(StoreLockedError, match="in use by another video2bt process") as err:
            Store(db, lock_timeout_s=1.0)
        assert time.monotonic() - start >= 0.9  # it retried before giving up
        assert "--db" in str(err.value)
        env = {**os.environ, "VIDEO2BT_DB": str(db)}
        cli = subprocess.run(
            [sys.executable, "-m", "cli.main", "runs"], capture_output=True, text=True, env=env, timeout=90
        )
        assert cli.returncode == StoreLockedError.exit_code and "Traceback" not in cli.stderr
    finally:
        holder.kill()
        holder.wait()
    with Store(db, lock_timeout_s=5) as store:  # free again
        assert store.runs() == []


def test_lock_released_while_waiting_is_picked_up(tmp_path: Path) -> None:
    db = tmp_path / "w.duckdb"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            f"from storage import Store; import time; s = Store({str(db)!r})\n"
            "with s.session(): print('ready', flush=True); time.sleep(1.5)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert holder.stdout is not None and holder.stdout.readline().strip() == "ready"
    with Store(db, lock_timeout_s=30) as store:
        assert store.schema_version() == LATEST
    holder.wait()


def test_reviews_executions_metrics(store_at: StoreAt) -> None:
    with Store(store_at("r")) as store:
        run = store.start_run("execute", {"plan": "x"})
        review = Review(
            stage="interpret", approved=False, feedback="drop the last step", reviewer="ana", time=datetime.now(UTC)
        )
        store.save_review(run, review, 0)
        store.save_review(run, review, 0)  # same round: stored once
        assert store.reviews(run) == [(0, review)]
        report = ExecutionReport(
            success=True, subtasks=5, completed=5, disturbances=1, recovered=1, sim_time_s=40, wall_time_s=4, ticks=400
        )
        store.save_execution(run, "trial-0", report)
        assert store.executions(run) == [report]
        store.save_metrics(run, {"TS": (1.0, "fraction")})
        store.save_metrics(run, {"TS": (0.5, "fraction")})
        assert store.metrics(run) == {"TS": (0.5, "fraction")}
        store.finish_run(run, "failed", "boom")
        assert store.run(run[:6]).error == "boom"
        with pytest.raises(StoreError, match="unknown run status"):
            store.finish_run(run, "exploded")


def test_read_only_open_of_a_missing_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(StoreError, match="nothing has run yet"):
        Store(tmp_path / "none.duckdb", read_only=True)


def _newer_store(path: Path) -> tuple[str, int]:
    """A store of this version whose recorded schema version is then bumped past LATEST, as a newer
    video2bt would leave it; returns (sha256 of the file, mtime) to prove later that it was not touched."""
    with Store(path) as store:
        store.start_run("plan", {"video": "abc"})
    con = duckdb.connect(str(path))
    con.execute("INSERT INTO schema_version VALUES (?, now())", [LATEST + 1])
    con.close()
    return hashlib.sha256(path.read_bytes()).hexdigest(), path.stat().st_mtime_ns


@pytest.mark.parametrize("read_only", [False, True])
def test_a_store_of_a_newer_schema_is_refused_and_left_unchanged(tmp_path: Path, read_only: bool) -> None:
    db = tmp_path / "newer.duckdb"
    before = _newer_store(db)
    with pytest.raises(StoreVersionError) as err:
        Store(db, read_only=read_only)
    message = str(err.value)
    assert str(db) in message and f"schema version {LATEST + 1}" in message and f"up to {LATEST}" in message
    assert "Upgrade video2bt" in message and "--db" in message and "\n" not in message
    assert err.value.exit_code == StoreVersionError.exit_code != StoreError.exit_code
    assert (hashlib.sha256(db.read_bytes()).hexdigest(), db.stat().st_mtime_ns) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["newer.duckdb"]  # no WAL left behind
    con = duckdb.connect(str(db), read_only=True)  # and the refused open released the file
    assert con.execute("SELECT max(version) FROM schema_version").fetchone() == (LATEST + 1,)
    assert con.execute("SELECT count(*) FROM runs").fetchone() == (1,)
    con.close()


def test_the_cli_reports_a_newer_store_in_one_line(tmp_path: Path) -> None:
    db = tmp_path / "newer.duckdb"
    before = _newer_store(db)
    env = {**os.environ, "VIDEO2BT_DB": str(db)}
    for command in (["runs"], ["show", "abc"]):
        cli = subprocess.run(
            [sys.executable, "-m", "cli.main", *command], capture_output=True, text=True, env=env, timeout=90
        )
        assert cli.returncode == StoreVersionError.exit_code, cli.stderr
        assert cli.stderr.startswith("video2bt: error: the artifact store") and cli.stderr.count("\n") == 1
    assert (hashlib.sha256(db.read_bytes()).hexdigest(), db.stat().st_mtime_ns) == before


def test_a_store_of_the_current_schema_opens_both_ways(store_at: StoreAt) -> None:
    db = store_at("current")
    with Store(db) as store:
        store.start_run("plan", {"video": "abc"})
    with Store(db, read_only=True) as store:
        store.require_current()
        assert store.schema_version() == LATEST and len(store.runs()) == 1
