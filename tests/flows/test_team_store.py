"""``video2bt plan`` on a shared PostgreSQL store: the same records as on the DuckDB file, and the URL's
password in no line printed, no file written, no row stored."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import psycopg
import pytest
from psycopg import sql

from storage.location import url_password

pytestmark = pytest.mark.slow


def _cli(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "cli.main", *args], env=env, capture_output=True, text=True, timeout=600
    )


def _stored_text(url: str) -> str:
    """Every row of every table of the store, as text."""
    with psycopg.connect(url) as con:
        tables = [t for (t,) in con.execute("SELECT tablename FROM pg_tables WHERE schemaname = 'public'").fetchall()]
        rows = [
            str(row)
            for table in tables
            for row in con.execute(sql.SQL("SELECT t::text FROM {} AS t").format(sql.Identifier(table))).fetchall()
        ]
    return "\n".join(rows)


def test_plan_and_rerun_on_a_postgresql_store_keep_its_password_to_themselves(
    tmp_path: Path, pg_url: str, shared_dir: Path
) -> None:
    password = url_password(pg_url)
    assert password
    home = tmp_path / "home"
    env = {k: v for k, v in os.environ.items() if k not in ("PREFECT_API_URL", "VIDEO2BT_DB")}
    env |= {"VIDEO2BT_HOME": str(home), "PREFECT_HOME": str(home / "prefect"), "VIDEO2BT_DB": pg_url}
    plan = _cli(env, "plan", str(shared_dir / "narrations" / "demo_01.wav"), "--review", "auto", "--json")
    assert plan.returncode == 0, plan.stderr[-3000:]
    runs = _cli(env, "runs", "--json")
    assert runs.returncode == 0, runs.stderr
    (run,) = json.loads(runs.stdout)
    assert (run["flow"], run["status"], run["host"]) == ("plan", "completed", socket.gethostname())
    again = _cli(env, "rerun", run["id"][:12])
    assert again.returncode == 0 and "cached: transcribe" in again.stdout, again.stderr[-3000:]
    shown = _cli(env, "show", run["id"][:12], "--json")
    assert {a["stage"] for a in json.loads(shown.stdout)["artifacts"]} >= {"transcribe", "interpret", "synthesize"}
    assert not (home / "video2bt.duckdb").exists()  # the file store was not used

    printed = "".join(p.stdout + p.stderr for p in (plan, runs, again, shown))
    assert password not in printed
    assert password not in _stored_text(pg_url)  # runs, provenance, artifacts, metrics, reviews
    leaked = [p for p in home.rglob("*") if p.is_file() and password.encode() in p.read_bytes()]
    assert not leaked, leaked  # run logs, Prefect's home (its database, results, logs), caches
