"""One Prefect server for batch work (several ephemeral servers at once fail on small machines)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from schemas.errors import ExitCode, Video2BTError


class ServerError(Video2BTError):
    """The Prefect server could not be reached or started."""

    exit_code = ExitCode.SERVER


@dataclass
class PrefectServer:
    """A ``prefect server start`` child process bound to 127.0.0.1."""

    url: str
    process: subprocess.Popen[bytes] | None

    def stop(self) -> None:
        """Stop the server if this process started it."""
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()


def healthy(api_url: str, timeout_s: float = 2.0) -> bool:
    """True when ``<api_url>/health`` answers."""
    try:
        with urllib.request.urlopen(f"{api_url.rstrip('/')}/health", timeout=timeout_s) as resp:
            return bool(resp.status == 200)
    except OSError:
        return False


def free_port() -> int:
    """A free TCP port on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def ensure_server(port: int | None = None, log: Path | None = None, timeout_s: float = 120) -> PrefectServer:
    """Use ``$PREFECT_API_URL`` when it answers; otherwise start ``prefect server start`` on 127.0.0.1."""
    existing = os.environ.get("PREFECT_API_URL")
    if existing:
        if not healthy(existing):
            raise ServerError(f"PREFECT_API_URL={existing} does not answer; start that server or unset the variable")
        return PrefectServer(url=existing, process=None)
    port = port or free_port()
    url = f"http://127.0.0.1:{port}/api"
    out = open(log, "ab") if log else subprocess.DEVNULL  # noqa: SIM115 - handed to the child
    env = {
        **os.environ,
        "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
        "PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT": "false",
        # the UI must call this server, not the default port
        "PREFECT_UI_API_URL": url,
        "PREFECT_SERVER_UI_API_URL": url,
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "prefect", "server", "start", "--host", "127.0.0.1", "--port", str(port)],
        stdout=out, stderr=subprocess.STDOUT, env=env,
    )  # fmt: skip
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise ServerError(f"prefect server exited with code {proc.returncode}" + (f"; see {log}" if log else ""))
        if healthy(url):
            os.environ["PREFECT_API_URL"] = url
            return PrefectServer(url=url, process=proc)
        time.sleep(0.5)
    proc.kill()
    raise ServerError(f"prefect server did not answer on {url} within {timeout_s:.0f} s")
