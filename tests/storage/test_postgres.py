"""What only a shared PostgreSQL store has to show: hosts migrating at once, a newer schema refused, an
unreachable server or a wrong password in one line with its own exit code — and the password in no message."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import textwrap
import time

import psycopg
import pytest

from storage import Store, StoreError, StoreUnreachableError, StoreVersionError, mask_url
from storage.location import url_password
from storage.migrations import LATEST, MIGRATIONS

MIGRATE_AT = textwrap.dedent(
    """
    import sys, time
    from storage import Store
    url, at = sys.argv[1], float(sys.argv[2])
    time.sleep(max(0.0, at - time.time()))  # every process opens the fresh store at the same moment
    with Store(url, lock_timeout_s=60) as store:
        print(store.schema_version(), flush=True)
    """
)


def _cli(url: str, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "VIDEO2BT_DB": url}
    return subprocess.run(
        [sys.executable, "-m", "cli.main", *args], capture_output=True, text=True, env=env, timeout=90
    )


def test_processes_that_open_a_fresh_store_at_once_migrate_it_once(pg_url: str) -> None:
    at = time.time() + 4.0  # after every interpreter has started and imported the store
    procs = [
        subprocess.Popen([sys.executable, "-c", MIGRATE_AT, pg_url, str(at)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
        for _ in range(4)
    ]  # fmt: skip
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0] * 4, [err[-1500:] for _out, err in outs]
    assert [out.strip() for out, _err in outs] == [str(LATEST)] * 4
    with psycopg.connect(pg_url) as con:
        versions = [v for (v,) in con.execute("SELECT version FROM schema_version ORDER BY version").fetchall()]
    assert versions == [v for v, _d, _s in MIGRATIONS]  # each migration applied once


def _newer(url: str) -> int:
    with Store(url) as store:
        store.start_run("plan", {"video": "abc"})
    with psycopg.connect(url, autocommit=True) as con:
        con.execute("INSERT INTO schema_version VALUES (%s, now())", [LATEST + 1])
        return int(con.execute("SELECT count(*) FROM runs").fetchone()[0])  # type: ignore[index]


@pytest.mark.parametrize("read_only", [False, True])
def test_a_store_of_a_newer_schema_is_refused_in_one_line_and_left_unchanged(pg_url: str, read_only: bool) -> None:
    runs = _newer(pg_url)
    with pytest.raises(StoreVersionError) as err:
        Store(pg_url, read_only=read_only)
    message = str(err.value)
    assert f"schema version {LATEST + 1}" in message and f"up to {LATEST}" in message and "\n" not in message
    assert mask_url(pg_url) in message and (url_password(pg_url) or "-") not in message
    with psycopg.connect(pg_url) as con:
        assert con.execute("SELECT max(version), (SELECT count(*) FROM runs) FROM schema_version").fetchone() == (
            LATEST + 1,
            runs,
        )
    cli = _cli(pg_url, "runs", "--json")
    assert cli.returncode == StoreVersionError.exit_code and cli.stderr.count("\n") == 1, cli.stderr
    assert cli.stderr.startswith("video2bt: error: the artifact store postgresql://postgres:***@")


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])  # closed again: nothing listens there


def test_an_unreachable_server_is_one_line_naming_it_without_the_password() -> None:
    url = f"postgresql://video2bt:s3cret-Pa55@127.0.0.1:{_closed_port()}/team"
    for read_only in (False, True):
        with pytest.raises(StoreUnreachableError) as err:
            Store(url, read_only=read_only)
        message = str(err.value)
        assert message.startswith(f"the artifact store {mask_url(url)} cannot be reached (")
        assert "postgresql://video2bt:***@127.0.0.1" in message and "s3cret" not in message and "\n" not in message
        assert err.value.exit_code == StoreUnreachableError.exit_code != StoreError.exit_code
    for command in (["runs"], ["runs", "--json"], ["show", "abc"]):
        cli = _cli(url, *command)
        assert cli.returncode == StoreUnreachableError.exit_code, cli.stderr
        assert cli.stderr.count("\n") == 1 and "cannot be reached" in cli.stderr, cli.stderr
        assert "s3cret" not in cli.stderr + cli.stdout and "Traceback" not in cli.stderr


def test_a_wrong_password_is_a_refused_login_without_either_password(pg_url: str) -> None:
    password = url_password(pg_url)
    assert password
    wrong = pg_url.replace(f":{password}@", ":not-the-Pa55word@")
    with pytest.raises(StoreUnreachableError, match="refused the login") as err:
        Store(wrong)
    assert "not-the-Pa55word" not in str(err.value) and password not in str(err.value)
    cli = _cli(wrong, "runs")
    assert cli.returncode == StoreUnreachableError.exit_code and "refused the login" in cli.stderr
    assert "not-the-Pa55word" not in cli.stderr and password not in cli.stderr


def test_a_database_of_another_program_is_refused(pg_url: str) -> None:
    with psycopg.connect(pg_url, autocommit=True) as con:
        con.execute("CREATE TABLE measurements (x INTEGER)")
    with pytest.raises(StoreError, match="is not a video2bt artifact store") as err:
        Store(pg_url)
    assert (url_password(pg_url) or "-") not in str(err.value)


def test_a_store_kept_open_reconnects_after_its_connection_was_dropped(
    pg_url: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    import storage.backend_postgres

    monkeypatch.setattr(storage.backend_postgres, "IDLE_CHECK_S", 0.0)  # as after a long wait for a review
    with Store(pg_url) as store:
        run = store.start_run("plan", {})
        with psycopg.connect(pg_url, autocommit=True) as admin:  # as a server restart or a firewall would
            dropped = admin.execute(
                "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE application_name = 'video2bt'"
            ).fetchone()
        assert dropped and dropped[0] >= 1
        store.save_stage(run, "interpret", {"plan": {"n": 1}})
        store.finish_run(run, "completed")
        assert store.run(run).status == "completed"


def test_runs_json_lists_runs_with_their_host_and_an_empty_database_has_none(pg_url: str) -> None:
    empty = _cli(pg_url, "runs", "--json")
    assert empty.returncode == 0 and json.loads(empty.stdout) == [], empty.stderr
    with Store(pg_url) as store:
        run = store.start_run("plan", {"video_sha256": "abc"})
        store.save_stage(run, "interpret", {"plan": {"steps": 1}})
        store.finish_run(run, "completed")
        assert store.input_values("plan", "video_sha256") == {"abc"}
    listed = _cli(pg_url, "runs", "--json")
    assert listed.returncode == 0, listed.stderr
    (row,) = json.loads(listed.stdout)
    assert (row["id"], row["status"], row["host"]) == (run, "completed", socket.gethostname())
    shown = _cli(pg_url, "show", run[:8], "--json")
    assert shown.returncode == 0 and json.loads(shown.stdout)["artifacts"][0]["name"] == "plan", shown.stderr
