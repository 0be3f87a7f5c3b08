"""Prefect's own log lines of a ``video2bt`` command go to the run's log file, not to the terminal.

A failing flow makes Prefect log the task's and the flow's tracebacks; the user is owed one line
(``video2bt: error: …``), and the tracebacks belong in a file that line can point to. Prefect's console
handler is given :data:`STREAM` instead of stderr (``PREFECT_LOGGING_HANDLERS_CONSOLE_STREAM``, set by
:func:`flows.prefect_env.configure` before Prefect is imported). Lines written before a run is known are
held (up to :data:`PENDING_LIMIT` characters) and go to the run's file once it is (:func:`attach`), or to a
file of their own when the command ends without a run (:func:`spill`).

Only the process that asked for it is captured: children that inherit the setting (Prefect's server, a
served flow's run) write to their own stderr as before. This module must stay light: Prefect's logging setup
imports it while Prefect itself is being imported.
"""

from __future__ import annotations

import io
import os
import sys
import threading
import time
from pathlib import Path
from typing import TextIO

OWNER_ENV = "VIDEO2BT_LOG_OWNER"
"""The pid of the process whose Prefect logs are captured (children inherit the setting, not the capture)."""
STREAM_SETTING = "PREFECT_LOGGING_HANDLERS_CONSOLE_STREAM"
STREAM_TARGET = "ext://flows.run_log.STREAM"
PENDING_LIMIT = 2_000_000
"""Characters kept before a run is known; past it the oldest go (a runaway logger must not fill memory)."""


def log_dir() -> Path:
    """Where run logs live: ``logs/`` beside the artifact store's file (``--db`` elsewhere moves them along); with
    a PostgreSQL store, ``logs/`` in this host's data dir."""
    from storage.paths import db_path

    return db_path().resolve().parent / "logs"


def run_log_path(run_id: str) -> Path:
    """The log file of one run (a rerun appends to it)."""
    return log_dir() / f"{run_id}.log"


class RunLogStream(io.TextIOBase):
    """A text stream for Prefect's console handler: the run's log file, and stderr too when verbose."""

    def __init__(self) -> None:
        super().__init__()
        self.verbose = False
        self.path: Path | None = None
        self._file: TextIO | None = None
        self._pending: list[str] = []
        self._pending_chars = 0
        self._lock = threading.Lock()

    def captures(self) -> bool:
        """Whether this process is the one whose logs are captured."""
        return os.environ.get(OWNER_ENV) == str(os.getpid())

    def write(self, text: str) -> int:
        """Keep ``text`` for the log file (and show it when verbose, or when this process is not captured)."""
        if not self.captures() or self.verbose:
            sys.stderr.write(text)
            if not self.captures():
                return len(text)
        with self._lock:
            if self.path is not None:
                self._open().write(text)
                self._open().flush()
            else:
                self._pending.append(text)
                self._pending_chars += len(text)
                while self._pending_chars > PENDING_LIMIT and len(self._pending) > 1:
                    self._pending_chars -= len(self._pending.pop(0))
        return len(text)

    def flush(self) -> None:
        """Flush the file and stderr."""
        with self._lock:
            if self._file is not None:
                self._file.flush()
        sys.stderr.flush()

    def isatty(self) -> bool:
        """Never a terminal: the console handler writes plain text (no colour codes in the file)."""
        return False

    def writable(self) -> bool:
        """A stream to write to."""
        return True

    def attach(self, path: Path) -> None:
        """Write from now on to ``path`` (appending; created with the first line), starting with the lines
        held so far."""
        with self._lock:
            if self.path == path:
                return
            if self._file is not None:
                self._file.close()
                self._file = None
            self.path = path
            if self._pending:
                self._open().write("".join(self._pending))
                self._open().flush()
                self._pending, self._pending_chars = [], 0

    def _open(self) -> TextIO:
        """The log file, opened on first use (a run that logs nothing leaves no empty file)."""
        if self._file is None:
            assert self.path is not None
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = self.path.open("a", encoding="utf-8")
        return self._file

    def spill(self) -> Path | None:
        """The file the captured lines are in: the run's, else a new one for lines held without a run;
        None when nothing was captured."""
        if self.path is None and self._pending:
            self.attach(log_dir() / f"video2bt-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log")
        return self.path if self.path is not None and self.path.is_file() and self.path.stat().st_size else None


STREAM = RunLogStream()
"""The stream Prefect's console handler writes to in a ``video2bt`` command."""


def capture(verbose: bool = False) -> None:
    """Capture this process's Prefect log lines (call before Prefect is imported; a user's own
    ``PREFECT_LOGGING_HANDLERS_CONSOLE_STREAM`` wins). ``verbose``: show them on stderr as well."""
    os.environ[OWNER_ENV] = str(os.getpid())
    os.environ.setdefault(STREAM_SETTING, STREAM_TARGET)
    STREAM.verbose = verbose


def attach(run_id: str) -> None:
    """Send this process's Prefect log lines to the log file of ``run_id`` (no-op unless captured)."""
    if STREAM.captures():
        STREAM.attach(run_log_path(run_id))
