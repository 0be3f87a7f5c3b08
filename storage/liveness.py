"""Who owns a running run, and whether that process is still alive.

A run records its owner (pid, host and, on Linux, the boot id and the process's start time, so that a
recycled pid is not taken for the owner) and a heartbeat that the owner refreshes while it works. A run
still "running" whose owner is gone is crashed:

- on the owner's own host, the pid decides: no such process, or another process under that pid;
- on another host (a shared data dir), only the heartbeat can tell: older than :func:`stale_after_s`;
- a run recorded before owners were (store schema < 3) had a writer that held the file for the whole run,
  so whoever can open the file knows that writer is gone.
"""

from __future__ import annotations

import os
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path


def heartbeat_s() -> float:
    """Seconds between a running run's heartbeats (``$VIDEO2BT_HEARTBEAT_S``, default 30)."""
    return float(os.environ.get("VIDEO2BT_HEARTBEAT_S", "30"))


def stale_after_s() -> float:
    """A heartbeat older than this marks another host's run crashed (``$VIDEO2BT_HEARTBEAT_STALE_S``,
    default 10 min, never under three heartbeats)."""
    return max(float(os.environ.get("VIDEO2BT_HEARTBEAT_STALE_S", "600")), 3 * heartbeat_s())


@dataclass(frozen=True)
class Owner:
    """The process that runs a run."""

    pid: int
    host: str
    start: str | None  # "<boot id>:<start time in clock ticks>" on Linux, else None


def process_start(pid: int) -> str | None:
    """A token that changes when ``pid`` is reused or the machine reboots (Linux); None where unknown."""
    try:
        boot = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # the command name (field 2) may hold spaces and parentheses: count fields after its last ')'
    fields = stat[stat.rfind(")") + 2 :].split()
    return f"{boot}:{fields[19]}" if len(fields) > 19 else None


def this_process() -> Owner:
    """The owner record of the calling process."""
    return Owner(pid=os.getpid(), host=socket.gethostname(), start=process_start(os.getpid()))


def pid_alive(pid: int) -> bool:
    """True when a process with this pid exists on this host (one of another user's counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def gone_reason(
    pid: int | None, host: str | None, start: str | None, heartbeat: datetime | None, now: datetime
) -> str | None:
    """Why the owner of a running run is gone, or None while it may still be working."""
    if pid is None or host is None:
        return "its process (an older video2bt) is gone"
    if host == socket.gethostname():
        if not pid_alive(pid):
            return f"its process {pid} on {host} is gone"
        current = process_start(pid)
        if start is not None and current is not None and current != start:
            return f"its process {pid} on {host} is gone (the pid now belongs to another process)"
        return None
    if heartbeat is not None and (now - heartbeat).total_seconds() > stale_after_s():
        return f"its process {pid} on {host} sent no heartbeat since {heartbeat:%Y-%m-%d %H:%M:%S %Z}"
    return None


class Heartbeat:
    """A daemon thread that calls ``beat`` every ``interval_s`` until stopped or ``beat`` returns False."""

    def __init__(self, beat: Callable[[], bool], interval_s: float | None = None, name: str = "video2bt-heartbeat"):
        self._beat = beat
        self._interval = interval_s if interval_s is not None else heartbeat_s()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        from storage.errors import StoreError

        while not self._stop.wait(self._interval):
            try:
                if not self._beat():
                    return
            except StoreError:
                continue  # the file was busy or failed once: the next beat tries again

    def stop(self) -> None:
        """Stop beating (idempotent; does not wait for a beat in progress)."""
        self._stop.set()
