"""``video2bt server --port P``: a real Prefect server on 127.0.0.1 whose UI calls that port's API."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from flows.server import free_port

REPO = Path(__file__).resolve().parents[2]


def _env(tmp_path: Path) -> dict[str, str]:
    env = {**os.environ, "PREFECT_HOME": str(tmp_path / "prefect"), "VIDEO2BT_HOME": str(tmp_path / "home")}
    env.pop("PREFECT_API_URL", None)
    return env


@pytest.mark.slow
def test_server_starts_on_the_port_with_the_ui_pointed_at_it_and_stops_on_ctrl_c(tmp_path: Path) -> None:
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "server", "--port", str(port)],
        cwd=REPO, env=_env(tmp_path), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert proc.stdout is not None and proc.stderr is not None
        lines = []
        end = time.monotonic() + 180
        while time.monotonic() < end:
            line = proc.stdout.readline()
            if not line:
                break
            lines.append(line)
            if line.startswith("Ctrl-C"):
                break
        text = "".join(lines)
        assert f"Prefect UI: http://127.0.0.1:{port}" in text, text + (proc.stderr.read() if proc.poll() else "")
        assert f"export PREFECT_API_URL=http://127.0.0.1:{port}/api" in text
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/ui-settings", timeout=10) as resp:
            settings = json.loads(resp.read())
        assert settings["api_url"] == f"http://127.0.0.1:{port}/api"  # not Prefect's default 4200
    finally:
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=60)
    assert code == 0
    with pytest.raises(ConnectionRefusedError):  # the server is gone with the command
        socket.create_connection(("127.0.0.1", port), timeout=5).close()


def test_a_port_in_use_is_one_line_naming_it(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.run(
            [sys.executable, "-m", "cli.main", "server", "--port", str(port)],
            cwd=REPO, env=_env(tmp_path), capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    assert proc.returncode == 7  # ExitCode.SERVER
    assert proc.stderr.strip().splitlines() == [
        f"video2bt: error: port {port} on 127.0.0.1 is in use; choose another with --port"
    ]
