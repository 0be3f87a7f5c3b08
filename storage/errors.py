"""The artifact store's errors, and the one place that turns a DuckDB error into one of them.

Every DuckDB failure (a damaged file, a file of another program, a full disk) reaches the user as a
:class:`StoreError`: one line that names the file and says what to do, never a raw ``_duckdb.Error``.
"""

from __future__ import annotations

from pathlib import Path

import duckdb

from schemas.errors import ExitCode, Video2BTError


class StoreError(Video2BTError):
    """The artifact store cannot do what was asked."""

    exit_code = ExitCode.STORE


class StoreLockedError(StoreError):
    """Another process holds the DuckDB file."""

    exit_code = ExitCode.STORE_LOCKED


class StoreUnreachableError(StoreError):
    """The PostgreSQL server of a shared store does not answer, or refuses the login."""

    exit_code = ExitCode.STORE_UNREACHABLE


class StoreVersionError(StoreError):
    """The store has a newer schema version than this video2bt knows: it was written by a newer one."""

    exit_code = ExitCode.STORE_VERSION


_DAMAGED = ("not a valid duckdb database", "corrupt", "checksum", "invalid database", "serializ", "deserializ")


def is_lock_error(exc: duckdb.Error) -> bool:
    """True for DuckDB's "another process holds the file" error (the one error worth retrying)."""
    return isinstance(exc, duckdb.IOException) and "lock" in str(exc).lower()


def store_error(path: Path, exc: duckdb.Error) -> StoreError:
    """The :class:`StoreError` for a DuckDB error on ``path``: one line, the file, what to do."""
    text = str(exc).strip()
    first = text.splitlines()[0] if text else type(exc).__name__
    lowered = text.lower()
    if isinstance(exc, duckdb.InternalException | duckdb.SerializationException) or any(
        word in lowered for word in _DAMAGED
    ):
        return StoreError(
            f"the artifact store {path} is damaged ({first}); move it aside (e.g. `mv {path} {path}.damaged`) "
            "to start a new one, restore a copy, or pass --db PATH to use another file"
        )
    if isinstance(exc, duckdb.CatalogException | duckdb.BinderException):
        return StoreError(
            f"{path} is not a video2bt artifact store, or another program changed its tables ({first}); "
            "pass --db PATH (or set VIDEO2BT_DB) to use a video2bt store"
        )
    if "permission" in lowered or "read-only file system" in lowered:
        return StoreError(f"cannot use the artifact store {path} ({first}); check its permissions or pass --db PATH")
    if "no space" in lowered or "disk full" in lowered:
        return StoreError(f"the artifact store {path} cannot be written: the disk is full ({first}); free space")
    return StoreError(
        f"the artifact store {path} failed ({type(exc).__name__}: {first}); try again, and if it keeps failing move "
        "the file aside or pass --db PATH"
    )
