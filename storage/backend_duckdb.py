"""The embedded default: the store in one DuckDB file (:mod:`storage.connection` opens it per call)."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import duckdb

from storage.connection import LockWaits, connect, process_lock
from storage.errors import StoreError, store_error


class DuckDBBackend:
    """A DuckDB file, opened for each call and closed again, so other processes take their turns."""

    kind = "duckdb"

    def __init__(self, path: Path):
        self.path = path
        self.label = str(path)

    def lock(self) -> threading.RLock:
        return process_lock(self.path)

    def open(self, *, read_only: bool, timeout_s: float, waits: LockWaits) -> duckdb.DuckDBPyConnection:
        return connect(self.path, read_only=read_only, timeout_s=timeout_s, waits=waits)

    def release(self, con: Any) -> None:
        try:
            con.close()  # the last connection of the process checkpoints the file: it can fail like a write
        except duckdb.Error as exc:
            raise store_error(self.path, exc) from None

    def error(self, exc: Exception) -> StoreError | None:
        return store_error(self.path, exc) if isinstance(exc, duckdb.Error) else None

    def exists(self) -> bool:
        return self.path.exists()

    def ddl(self, sql: str) -> str:
        return sql

    def json_text(self, column: str) -> str:
        return f"json_extract_string({column}, ?)"

    def lock_migrations(self, con: Any) -> None:
        """Nothing to do: a DuckDB file has one writer at a time."""

    def close(self) -> None:
        """Nothing kept open between calls."""
