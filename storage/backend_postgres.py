"""A store shared by many hosts: one PostgreSQL database, reached through psycopg 3.

Each thread keeps one connection (autocommit; the store sends ``BEGIN``/``COMMIT`` itself) until the store
closes. PostgreSQL serialises what DuckDB's file lock serialised: row locks for the upserts, and an advisory
lock around migrations, so any number of hosts can start at once. The URL's password is masked in every
message this module makes, whatever the driver said.
"""

from __future__ import annotations

import re
import threading
import time
from contextlib import nullcontext
from typing import Any

import psycopg
from psycopg import errors as pg_errors
from psycopg.types.string import TextLoader

from storage.connection import LockWaits
from storage.errors import StoreError, StoreUnreachableError
from storage.location import mask_url, scrub

MIGRATION_LOCK = 0x76326274_73746F72
"""The advisory lock key taken around migrations ("v2btstor")."""

_TYPES = ((re.compile(r"\bBLOB\b"), "BYTEA"), (re.compile(r"\bDOUBLE\b(?! PRECISION)"), "DOUBLE PRECISION"))
"""DuckDB type names of the migrations → PostgreSQL's."""
_STORE_FIX = "pass --db (or set VIDEO2BT_DB) to use another store"
IDLE_CHECK_S = 30.0
"""A kept connection idle longer than this is checked before its next use (the server may have restarted, or a
firewall dropped it, while a flow waited for a review)."""


def _connection_lost(exc: psycopg.Error) -> bool:
    """True for a lost or refused connection (SQLSTATE class 08, a server shutting down, or none at all), not for
    the other operational errors (a deadlock, a cancelled statement), which the server answered."""
    if not isinstance(exc, psycopg.OperationalError):
        return False
    state = exc.sqlstate
    return state is None or state.startswith("08") or state in ("57P01", "57P02", "57P03")


class _Translating:
    """A psycopg connection that takes the store's ``?`` parameters."""

    def __init__(self, con: psycopg.Connection[Any]):
        self.con = con
        self.used = time.monotonic()

    def usable(self) -> bool:
        """Open, and (after a long idle time) answering."""
        if self.con.closed or self.con.broken:
            return False
        if time.monotonic() - self.used < IDLE_CHECK_S:
            return True
        try:
            self.con.execute("SELECT 1")
        except psycopg.Error:
            self.con.close()
            return False
        return True

    def execute(self, query: str, parameters: Any = None, /) -> psycopg.Cursor[Any]:
        sql = query.replace("%", "%%").replace("?", "%s") if parameters else query
        return self.con.execute(sql, parameters or None)


class PostgresBackend:
    """The store in a PostgreSQL database at ``url`` (``postgresql://user:password@host:port/database``)."""

    kind = "postgresql"

    def __init__(self, url: str):
        self.url = url
        self.label = mask_url(url)
        self._local = threading.local()
        self._open: list[_Translating] = []
        self._guard = threading.Lock()

    def lock(self) -> nullcontext[None]:
        return nullcontext()  # every thread has its own connection; the server orders the writes

    def open(self, *, read_only: bool, timeout_s: float, waits: LockWaits) -> _Translating:
        con: _Translating | None = getattr(self._local, "con", None)
        if con is not None and con.usable():
            return con
        start = time.monotonic()
        con = _Translating(self._connect(read_only=read_only, timeout_s=timeout_s))
        waits.add(time.monotonic() - start, False)
        self._local.con = con
        with self._guard:
            self._open.append(con)
        return con

    def _connect(
        self, *, read_only: bool, timeout_s: float, what: str = "the artifact store", fix: str = _STORE_FIX
    ) -> psycopg.Connection[Any]:
        try:
            raw = psycopg.connect(
                self.url,
                autocommit=True,
                connect_timeout=max(2, int(min(timeout_s, 30))),
                application_name="video2bt",
                options="-c default_transaction_read_only=on" if read_only else None,
            )
        except psycopg.Error as exc:
            raise self.unreachable(exc, what, fix) from None
        raw.adapters.register_loader("json", TextLoader)  # JSON comes back as text, as DuckDB gives it
        return raw

    def release(self, con: Any) -> None:
        con.used = time.monotonic()
        raw = con.con
        if not raw.closed and raw.info.transaction_status != psycopg.pq.TransactionStatus.IDLE:
            raw.close()  # a transaction left open by a failure: start the next call afresh
            self._local.con = None

    def error(self, exc: Exception) -> StoreError | None:
        if not isinstance(exc, psycopg.Error):
            return None
        if _connection_lost(exc):
            return self.unreachable(exc)
        first = self._first_line(exc)
        if isinstance(exc, pg_errors.UndefinedTable | pg_errors.UndefinedColumn):
            return StoreError(
                f"{self.label} is not a video2bt artifact store, or another program changed its tables ({first}); "
                "pass --db URL (or set VIDEO2BT_DB) to use a video2bt store"
            )
        if isinstance(exc, pg_errors.InsufficientPrivilege | pg_errors.ReadOnlySqlTransaction):
            return StoreError(f"cannot write the artifact store {self.label} ({first}); check the role's privileges")
        return StoreError(
            f"the artifact store {self.label} failed ({type(exc).__name__}: {first}); try again, and if it keeps "
            "failing check the PostgreSQL server's log"
        )

    def ping(self, what: str, fix: str) -> None:
        """Connect once and close again: :class:`StoreUnreachableError` naming ``what`` and ``fix`` on failure."""
        self._connect(read_only=True, timeout_s=10, what=what, fix=fix).close()

    def unreachable(
        self, exc: psycopg.Error, what: str = "the artifact store", fix: str = _STORE_FIX
    ) -> StoreUnreachableError:
        """The one-line error for a server that does not answer or refuses the login."""
        first = self._first_line(exc).removeprefix("connection failed: ")
        refused = "authentication failed" in first or "no pg_hba.conf entry" in first
        how = "refused the login" if refused else "cannot be reached"
        return StoreUnreachableError(
            f"{what} {self.label} {how} ({first}); "
            + ("check the user and password in the URL" if refused else "start that PostgreSQL server")
            + f", or {fix}"
        )

    def _first_line(self, exc: Exception) -> str:
        text = scrub(str(exc).strip(), self.url)
        return text.splitlines()[0] if text else type(exc).__name__

    def exists(self) -> bool:
        with self._connect(read_only=True, timeout_s=10) as raw:  # not this thread's: that may write
            try:
                row = raw.execute("SELECT to_regclass('schema_version') IS NOT NULL").fetchone()
            except psycopg.Error as exc:
                raise self.error(exc) or exc from None
        return bool(row and row[0])

    def ddl(self, sql: str) -> str:
        for pattern, name in _TYPES:
            sql = pattern.sub(name, sql)
        return sql

    def json_text(self, column: str) -> str:
        return f"({column} ->> ?)"

    def lock_migrations(self, con: Any) -> None:
        con.execute("SELECT pg_advisory_xact_lock(?)", [MIGRATION_LOCK])

    def close(self) -> None:
        with self._guard:
            kept, self._open = self._open, []
        for con in kept:
            try:
                con.con.close()
            except psycopg.Error:
                continue
        self._local = threading.local()
