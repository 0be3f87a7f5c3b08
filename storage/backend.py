"""What the store needs of a database: a connection per call, its errors as store errors, a little dialect.

Two backends serve the same :class:`storage.store.Store`: a DuckDB file (:mod:`storage.backend_duckdb`, the
embedded default: one machine, no server) and a PostgreSQL database (:mod:`storage.backend_postgres`, shared
by many hosts). The store's SQL is written once, with ``?`` parameters; a backend translates what differs.
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any, Protocol

from storage.connection import LockWaits
from storage.errors import StoreError
from storage.location import is_postgres_url


class Cursor(Protocol):
    """The part of a DB-API cursor the store uses."""

    @property
    def description(self) -> Any: ...

    def fetchone(self) -> Any: ...

    def fetchall(self) -> list[Any]: ...


class Connection(Protocol):
    """A connection that runs one statement (``?`` parameters) and returns its cursor."""

    def execute(self, query: str, parameters: Any = ..., /) -> Any: ...


class Backend(Protocol):
    """One kind of database under the store."""

    label: str
    """How messages name the store: the file's path, or the URL with its password masked."""
    kind: str
    """``duckdb`` or ``postgresql``."""

    def lock(self) -> AbstractContextManager[Any]:
        """Held by this process's threads around each use (DuckDB: one connection per file at a time)."""
        ...

    def open(self, *, read_only: bool, timeout_s: float, waits: LockWaits) -> Connection:
        """A connection for one call or session."""
        ...

    def release(self, con: Connection) -> None:
        """Done with ``con`` (closed, or kept for this thread's next call)."""
        ...

    def error(self, exc: Exception) -> StoreError | None:
        """The store error for a driver's exception, or None when it is no database error."""
        ...

    def exists(self) -> bool:
        """True when a store may be there to read (a file exists; a server database has the store's tables)."""
        ...

    def ddl(self, sql: str) -> str:
        """A migration's SQL in this database's type names."""
        ...

    def json_text(self, column: str) -> str:
        """SQL for one top-level key of a JSON column as text; the key is its one ``?`` parameter."""
        ...

    def lock_migrations(self, con: Connection) -> None:
        """Inside the migration's transaction: wait until no other process migrates this store."""
        ...

    def close(self) -> None:
        """Close whatever connections this backend keeps."""
        ...


def backend_for(location: str | Path) -> Backend:
    """The backend of a store location: a PostgreSQL URL, else a DuckDB file."""
    if is_postgres_url(location):
        from storage.backend_postgres import PostgresBackend

        return PostgresBackend(str(location))
    from storage.backend_duckdb import DuckDBBackend

    return DuckDBBackend(Path(location))


def rows_of(cursor: Cursor) -> list[dict[str, Any]]:
    """A result's rows as dicts by column name."""
    names = [d[0] for d in cursor.description or []]
    return [dict(zip(names, row, strict=True)) for row in cursor.fetchall()]


def store_exists(location: str | Path) -> bool:
    """True when there is a store at ``location`` to read (without creating one)."""
    backend = backend_for(location)
    try:
        return backend.exists()
    finally:
        backend.close()
