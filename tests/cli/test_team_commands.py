"""``video2bt deploy`` and ``video2bt worker`` meet a bad server, a bad limit or a schedule without an inbox with one
line and the exit code of what is wrong, before anything reaches Prefect."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from flows.server import free_port

REPO = Path(__file__).resolve().parents[2]


def _cli(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PREFECT_API")}
    env |= {"PREFECT_HOME": str(tmp_path / "prefect"), "VIDEO2BT_HOME": str(tmp_path / "home")}
    return subprocess.run(
        [sys.executable, "-m", "cli.main", *args], cwd=REPO, env=env, capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize("command", ["deploy", "worker"])
def test_a_server_that_is_no_url_or_does_not_answer_is_one_line(tmp_path: Path, command: str) -> None:
    bad = _cli(tmp_path, command, "--server", "prefect.team:4200", "--pool", "p")
    assert bad.returncode == 7, bad.stderr  # ExitCode.SERVER
    (line,) = bad.stderr.strip().splitlines()
    assert line == "video2bt: error: --server prefect.team:4200 is no URL; valid: http(s)://HOST:PORT/api", line
    api = f"http://127.0.0.1:{free_port()}/api"  # nothing listens there
    gone = _cli(tmp_path, command, "--server", api, "--pool", "p")
    assert gone.returncode == 7, gone.stderr
    (line,) = gone.stderr.strip().splitlines()
    assert line.startswith(f"video2bt: error: the Prefect server at {api} does not answer"), line


def test_a_schedule_without_an_inbox_is_refused(tmp_path: Path) -> None:
    done = _cli(tmp_path, "deploy", "--server", "http://127.0.0.1:1/api", "--pool", "p", "--cron", "* * * * *")
    assert done.returncode == 6, done.stderr  # ExitCode.PIPELINE, before the server is asked
    assert "give --inbox DIR as well" in done.stderr and done.stderr.count("\n") == 1
