"""Opening the DuckDB file: retry while another process holds it, and one operation at a time per process.

DuckDB lets one process hold a file read-write; any other open, even read-only, fails while it does.
So every process opens the file for one operation (a stage's transaction, a read) and closes it again,
and a process that finds it held waits with jittered backoff. Inside one process the threads take
turns (:func:`process_lock`): two threads updating the same run would otherwise conflict, and a
read-only and a read-write connection to one file cannot coexist in one process.
"""

from __future__ import annotations

import random
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import duckdb

from storage.errors import StoreError, StoreLockedError, is_lock_error, store_error

_LOCKS: dict[Path, threading.RLock] = {}
_LOCKS_GUARD = threading.Lock()


def process_lock(path: Path) -> threading.RLock:
    """The lock this process's threads take around each use of the file at ``path``."""
    key = path.resolve()
    with _LOCKS_GUARD:
        return _LOCKS.setdefault(key, threading.RLock())


@dataclass
class LockWaits:
    """What this store's opens cost: all of their time, and the time spent waiting for another process."""

    opens: int = 0
    open_s: float = 0.0  # every open, including DuckDB's own cost of opening the file (~10-50 ms)
    waited: int = 0  # opens that found the file held by another process at least once
    wait_s: float = 0.0  # time those opens spent until they got the file
    max_wait_s: float = 0.0

    def add(self, seconds: float, retried: bool) -> None:
        """Count one open that took ``seconds`` (``retried``: it found the file held first)."""
        self.opens += 1
        self.open_s += seconds
        if retried:
            self.waited += 1
            self.wait_s += seconds
            self.max_wait_s = max(self.max_wait_s, seconds)


def connect(path: Path, *, read_only: bool, timeout_s: float, waits: LockWaits) -> duckdb.DuckDBPyConnection:
    """A connection to ``path``, retried with jittered backoff while another process holds the file."""
    if read_only and not path.exists():
        raise StoreError(f"no artifact store at {path}: nothing has run yet (or pass --db PATH)")
    if path.is_dir():
        raise StoreError(f"the artifact store {path} is a folder; pass --db PATH with a file name")
    path.parent.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    deadline = start + timeout_s
    delay = 0.02
    retried = False
    while True:
        try:
            con = duckdb.connect(str(path), read_only=read_only)
        except duckdb.Error as exc:
            if not is_lock_error(exc):
                raise store_error(path, exc) from None
            if time.monotonic() >= deadline:
                raise StoreLockedError(
                    f"the artifact store {path} is in use by another video2bt process "
                    f"(waited {timeout_s:.0f} s); wait for it to finish, or use --db to pick another file"
                ) from None
            retried = True
            time.sleep(delay * (0.5 + random.random()))
            delay = min(delay * 2, 0.5)
            continue
        waits.add(time.monotonic() - start, retried)
        return con
