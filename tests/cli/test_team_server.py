"""``video2bt server`` for a team: Prefect's server on PostgreSQL, behind basic auth; no open door, no secret shown.

The auth test runs the server on 127.0.0.1 with ``PREFECT_SERVER_API_AUTH_STRING`` set (a server beyond
loopback is only refused here, before it binds anything).
"""

from __future__ import annotations

import base64
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
import urllib.error
import urllib.request
import wave
from pathlib import Path

import psycopg
import pytest

from flows.server import free_port
from storage.location import url_password

REPO = Path(__file__).resolve().parents[2]
SECRET = "team:Auth-5tring-never-shown"
FLOW = textwrap.dedent(
    """
    from prefect import flow
    @flow(name="team-hello")
    def hello() -> int:
        return 41 + 1
    print(hello())
    """
)


def _env(tmp_path: Path, **extra: str) -> dict[str, str]:
    env = {**os.environ, "PREFECT_HOME": str(tmp_path / "prefect"), "VIDEO2BT_HOME": str(tmp_path / "home")}
    for key in ("PREFECT_API_URL", "PREFECT_API_AUTH_STRING", "PREFECT_SERVER_API_AUTH_STRING"):
        env.pop(key, None)
    return env | extra


def _cli(env: dict[str, str], *args: str, timeout_s: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "cli.main", *args], cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout_s
    )


def _listening(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=2).close()
    except OSError:
        return False
    return True


def test_a_host_beyond_loopback_without_credentials_is_refused_before_anything_listens(tmp_path: Path) -> None:
    port = free_port()
    proc = _cli(_env(tmp_path), "server", "--host", "0.0.0.0", "--port", str(port))
    assert proc.returncode == 7, proc.stderr  # ExitCode.SERVER
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith("video2bt: error: --host 0.0.0.0 lets other machines reach the server: set ")
    assert "PREFECT_SERVER_API_AUTH_STRING=user:password" in line and "TLS" in line and "127.0.0.1" in line
    assert not _listening(port)


def test_an_unreachable_server_database_is_one_line_without_its_password(tmp_path: Path) -> None:
    port = free_port()
    url = f"postgresql://prefect:Db-Pa55-hidden@127.0.0.1:{free_port()}/prefect"
    proc = _cli(_env(tmp_path), "server", "--port", str(port), "--database", url)
    assert proc.returncode == 21, proc.stderr  # ExitCode.STORE_UNREACHABLE
    assert proc.stderr.count("\n") == 1 and "the Prefect server's database postgresql://prefect:***@" in proc.stderr
    assert "Db-Pa55-hidden" not in proc.stderr + proc.stdout and not _listening(port)
    bad = _cli(_env(tmp_path), "server", "--port", str(port), "--database", "mysql://u:Db-Pa55-hidden@h/db")
    assert bad.returncode == 7 and "is no PostgreSQL URL" in bad.stderr and "Db-Pa55-hidden" not in bad.stderr


def test_a_flow_command_whose_server_does_not_answer_is_one_line(tmp_path: Path) -> None:
    api = f"http://127.0.0.1:{free_port()}/api"  # nothing listens there
    proc = _cli(_env(tmp_path, PREFECT_API_URL=api), "plan", str(_tone(tmp_path / "t.wav")), "--review", "auto")
    assert proc.returncode == 7, proc.stderr  # ExitCode.SERVER, not "unexpected … please report it" (1)
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f"video2bt: error: the Prefect server at {api} (PREFECT_API_URL) does not answer"), line


def _get(url: str, auth: str | None) -> int:
    headers = {"Authorization": "Basic " + base64.b64encode(auth.encode()).decode()} if auth else {}
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers), timeout=10) as resp:
            return int(resp.status)
    except urllib.error.HTTPError as exc:
        return exc.code


def _tone(path: Path) -> Path:
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(16000)
        out.writeframes(b"\x00\x10" * 16000)
    return path


@pytest.mark.slow
def test_a_team_server_on_postgresql_takes_only_clients_with_its_auth_string(tmp_path: Path, pg_url: str) -> None:
    db_password = url_password(pg_url)
    assert db_password
    port = free_port()
    api = f"http://127.0.0.1:{port}/api"
    env = _env(tmp_path, PREFECT_SERVER_API_AUTH_STRING=SECRET)
    server = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "server", "--port", str(port), "--database", pg_url],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    out: list[str] = []
    try:
        assert server.stdout is not None
        end = time.monotonic() + 240
        while time.monotonic() < end and not (out and out[-1].startswith("Ctrl-C")):
            line = server.stdout.readline()
            if not line:
                break
            out.append(line)
        assert out and out[-1].startswith("Ctrl-C"), "".join(out)
        assert "export PREFECT_API_AUTH_STRING=<the same user:password" in "".join(out)

        # the API refuses a request without the string or with another one, and takes the right one
        assert _get(f"{api}/admin/version", None) == 401
        assert _get(f"{api}/admin/version", "team:wrong") == 401
        assert _get(f"{api}/admin/version", SECRET) == 200

        # a flow run by a client with the string is recorded in the server's PostgreSQL database
        client = _env(tmp_path, PREFECT_API_URL=api, PREFECT_API_AUTH_STRING=SECRET)
        client["PREFECT_HOME"] = str(tmp_path / "client")
        ran = subprocess.run([sys.executable, "-c", FLOW], env=client, capture_output=True, text=True, timeout=180)
        assert ran.returncode == 0 and ran.stdout.strip().endswith("42"), ran.stderr[-2000:]
        with psycopg.connect(pg_url) as con:
            names = con.execute(
                "SELECT f.name FROM flow_run r JOIN flow f ON f.id = r.flow_id WHERE r.state_type = 'COMPLETED'"
            ).fetchall()
        assert ("team-hello",) in names

        # video2bt as a client: without the string, or with a wrong one, one line and its own exit code
        audio = _tone(tmp_path / "tone.wav")
        for auth, why in ((None, "is not set"), ("team:wrong-guess", "does not match the server's")):
            bad = _env(tmp_path / "bad", PREFECT_API_URL=api) | ({"PREFECT_API_AUTH_STRING": auth} if auth else {})
            worker = ["worker", "--server", api, "--pool", "team"]  # Prefect's own worker: a 33-line traceback
            deploy = ["deploy", "--server", api, "--pool", "team"]
            for command in (["server"], ["plan", str(audio), "--review", "auto"], worker, deploy):
                proc = _cli(bad, *command, timeout_s=180)
                assert proc.returncode == 22, (command, proc.stderr[-2000:])  # ExitCode.SERVER_AUTH
                (line,) = proc.stderr.strip().splitlines()
                assert line.startswith(f"video2bt: error: the Prefect server at {api} refused this client (HTTP 401)")
                assert f"PREFECT_API_AUTH_STRING {why}" in line and "wrong-guess" not in line, line
        good = _cli(_env(tmp_path / "good", PREFECT_API_URL=api, PREFECT_API_AUTH_STRING=SECRET), "server")
        assert good.returncode == 0 and "already answers" in good.stdout, good.stderr
    finally:
        server.send_signal(signal.SIGINT)
        code = server.wait(timeout=60)
        rest, err = server.communicate()
    assert code == 0, err
    shown = "".join(out) + rest + err
    log = (tmp_path / "home" / "prefect-server.log").read_text(errors="replace")
    for secret in (SECRET.split(":", 1)[1], db_password):
        assert secret not in shown and secret not in log  # in no line the command printed, nor in the server's log
    assert "postgresql://postgres:***@127.0.0.1" in err
