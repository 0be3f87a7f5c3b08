"""One Prefect server for batch work (several ephemeral servers at once fail on small machines), and
servers that die with the process that started them.

A server this process starts (:func:`ensure_server`) gets ``PR_SET_PDEATHSIG`` on Linux, and Prefect's
own ephemeral server (a ``uvicorn`` child started when ``PREFECT_API_URL`` is unset) gets a watchdog the
moment it is spawned (:func:`guard_ephemeral_servers_from_spawn`, set up by the CLI before Prefect loads):
after a ``kill -9`` of ``video2bt plan``, even while its server still starts up, no server is left.
"""

from __future__ import annotations

import ctypes
import importlib.abc
import importlib.util
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass
from importlib.machinery import ModuleSpec
from pathlib import Path
from types import ModuleType

from flows.server_errors import ServerError
from storage.liveness import process_start


@dataclass
class PrefectServer:
    """A ``prefect server start`` child process bound to 127.0.0.1."""

    url: str
    process: subprocess.Popen[bytes] | None

    def stop(self) -> None:
        """Stop the server (its whole process group) if this process started it."""
        if self.process is not None and self.process.poll() is None:
            _signal_group(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                _signal_group(self.process.pid, signal.SIGKILL)
                self.process.wait()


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


def ensure_server(
    port: int | None = None,
    log: Path | None = None,
    timeout_s: float = 120,
    *,
    host: str = "127.0.0.1",
    database: str | None = None,
) -> PrefectServer:
    """Use ``$PREFECT_API_URL`` when it answers (and takes this client's credentials); otherwise start
    ``prefect server start`` on ``host`` (127.0.0.1; another host needs credentials: :mod:`flows.team_server`),
    on Prefect's SQLite file or on the PostgreSQL ``database``."""
    from flows.team_server import SERVER_AUTH, check_credentials, check_database, server_env

    existing = os.environ.get("PREFECT_API_URL")
    if existing:
        if not healthy(existing):
            raise ServerError(f"PREFECT_API_URL={existing} does not answer; start that server or unset the variable")
        check_credentials(existing)
        return PrefectServer(url=existing, process=None)
    settings = server_env(host, database)  # before anything starts: a bad host or URL is one line
    if database:
        check_database(database)
    port = port or free_port()
    local = "127.0.0.1" if host in ("0.0.0.0", "::", "") else host  # where this process asks for its health
    url = f"http://{local}:{port}/api"
    public = os.environ.get("PREFECT_UI_API_URL") or (url if local == host else f"http://{socket.getfqdn()}:{port}/api")
    out = open(log, "ab") if log else subprocess.DEVNULL  # noqa: SIM115 - handed to the child
    env = {
        **os.environ,
        **settings,
        "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
        "PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT": "false",
        # the UI must call this server, not the default port (behind a TLS proxy: its https URL)
        "PREFECT_UI_API_URL": public,
        "PREFECT_SERVER_UI_API_URL": public,
    }
    # its own process group (stop() ends all of it), and on Linux the kernel ends it when this process dies
    proc = subprocess.Popen(
        [sys.executable, "-m", "prefect", "server", "start", "--host", host, "--port", str(port)],
        stdout=out, stderr=subprocess.STDOUT, env=env, start_new_session=True, preexec_fn=_death_signal(),
    )  # fmt: skip
    if _death_signal() is None:
        watch(proc.pid)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise ServerError(f"prefect server exited with code {proc.returncode}" + (f"; see {log}" if log else ""))
        if healthy(url):
            os.environ["PREFECT_API_URL"] = url
            if os.environ.get(SERVER_AUTH):  # this process is the server's first client
                os.environ.setdefault("PREFECT_API_AUTH_STRING", os.environ[SERVER_AUTH])
            return PrefectServer(url=url, process=proc)
        time.sleep(0.5)
    _signal_group(proc.pid, signal.SIGKILL)
    raise ServerError(f"prefect server did not answer on {url} within {timeout_s:.0f} s")


def _signal_group(pid: int, sig: signal.Signals) -> None:
    """Signal the process group ``pid`` leads (falls back to the process alone)."""
    try:
        os.killpg(pid, sig)
    except ProcessLookupError:
        return
    except PermissionError:
        os.kill(pid, sig)


def _death_signal() -> Callable[[], None] | None:
    """A ``preexec_fn`` that makes the child get SIGTERM when this process dies (Linux), else None."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl  # loaded here: a preexec_fn must not load libraries
    except (OSError, AttributeError):
        return None

    def preexec() -> None:
        prctl(1, int(signal.SIGTERM), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG

    return preexec


_WATCHDOG = r"""
import os, select, signal, sys, time
pid, start, parent = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
def same():
    try:
        os.kill(pid, 0)
        if start == "-":
            return True
        boot = open("/proc/sys/kernel/random/boot_id").read().strip()
        stat = open(f"/proc/{pid}/stat").read()
        return f"{boot}:{stat[stat.rfind(')') + 2:].split()[19]}" == start
    except OSError:
        return False
def descendants(root):
    kids = {}
    for entry in os.listdir("/proc") if os.path.isdir("/proc") else ():
        try:
            stat = open(f"/proc/{entry}/stat").read()
            kids.setdefault(int(stat[stat.rfind(')') + 2:].split()[1]), []).append(int(entry))
        except (OSError, ValueError, IndexError):
            pass
    out, todo = [], [root]
    while todo:
        for kid in kids.get(todo.pop(), []):
            out.append(kid)
            todo.append(kid)
    return out
while same():
    ready, _, _ = select.select([0], [], [], 2.0)
    if (ready and not os.read(0, 1)) or os.getppid() != parent:
        break
else:
    sys.exit(0)
victims = [pid] + descendants(pid)
for sig in (signal.SIGTERM, signal.SIGKILL):
    for victim in victims:
        try:
            os.kill(victim, sig)
        except OSError:
            pass
    end = time.monotonic() + 5
    while time.monotonic() < end and same():
        time.sleep(0.1)
    if not same():
        break
"""

_WATCHED: dict[int, subprocess.Popen[bytes]] = {}


def watch(pid: int) -> None:
    """Start a watchdog that ends process ``pid`` (and its children) when this process dies, however it dies.

    The watchdog waits on a pipe only this process writes to: the pipe closes when this process exits (or is
    killed), and then the watchdog ends ``pid`` unless that pid now belongs to another process.
    """
    if pid in _WATCHED and _WATCHED[pid].poll() is None:
        return
    read, write = os.pipe()  # the write end stays here, not inheritable: its closing is the signal
    try:
        _WATCHED[pid] = subprocess.Popen(
            [sys.executable, "-c", _WATCHDOG, str(pid), process_start(pid) or "-", str(os.getpid())],
            stdin=read, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
    finally:
        os.close(read)
    _KEEP.append(write)


_KEEP: list[int] = []  # write ends of the watchdogs' pipes, open for this process's life


SERVER_MODULE = "prefect.server.api.server"
"""Where Prefect's ephemeral server class lives; Prefect imports it only when it starts such a server."""


def guard_ephemeral_servers_from_spawn() -> None:
    """Make every ephemeral server Prefect starts in this process die with it, from the moment it is spawned
    (a ``kill -9`` while the server still starts up leaves nothing behind). Prefect's server module is heavy,
    so it is not imported here: the guard is put on its server class when Prefect itself imports it."""
    module = sys.modules.get(SERVER_MODULE)
    if module is not None:
        _guard_spawns(module)
    elif not any(isinstance(f, _GuardOnImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _GuardOnImport())


def _guard_spawns(module: ModuleType) -> None:
    cls = getattr(module, "SubprocessASGIServer", None)
    spawn = getattr(cls, "_run_uvicorn_command", None)
    if cls is None or spawn is None or getattr(spawn, "_video2bt_guarded", False):
        return

    def guarded(self: object) -> subprocess.Popen[bytes]:
        proc: subprocess.Popen[bytes] = spawn(self)
        watch(proc.pid)
        return proc

    guarded._video2bt_guarded = True  # type: ignore[attr-defined]
    cls._run_uvicorn_command = guarded


class _GuardOnImport(importlib.abc.MetaPathFinder):
    """Finds Prefect's server module as the other finders do, and guards its class once the module has run."""

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> ModuleSpec | None:
        if fullname != SERVER_MODULE:
            return None
        sys.meta_path.remove(self)  # once: the real finders locate it
        spec = importlib.util.find_spec(fullname)
        loader = spec.loader if spec is not None else None
        if spec is None or loader is None or not hasattr(loader, "exec_module"):
            return spec
        run = loader.exec_module

        def exec_module(module: ModuleType) -> None:
            run(module)
            _guard_spawns(module)

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def guard_ephemeral_server() -> None:
    """Make Prefect's ephemeral server of this process (if it runs one) die with this process."""
    try:
        from prefect.server.api.server import SubprocessASGIServer
    except ImportError:  # pragma: no cover - a Prefect without the class starts no such child
        return
    for server in list(SubprocessASGIServer._instances.values()):
        proc = getattr(server, "server_process", None)
        if proc is not None and proc.poll() is None:
            watch(proc.pid)
