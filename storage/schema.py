"""The store's schema version: reading it, refusing a newer one, applying the pending migrations."""

from __future__ import annotations

from datetime import UTC, datetime

from storage.backend import Backend, Connection
from storage.errors import StoreError, StoreVersionError
from storage.migrations import LATEST, MIGRATIONS

_TABLES = "SELECT table_name FROM information_schema.tables WHERE table_schema = current_schema()"


def schema_version(con: Connection) -> int:
    """The highest applied migration (0 for an empty store)."""
    tables = {str(t) for (t,) in con.execute(_TABLES).fetchall()}
    if "schema_version" not in tables:
        return 0
    row = con.execute("SELECT coalesce(max(version), 0) FROM schema_version").fetchone()
    return int(row[0]) if row else 0


def newer_schema(label: str, version: int) -> StoreVersionError:
    """The one-line refusal of a store written by a newer video2bt."""
    return StoreVersionError(
        f"the artifact store {label} has schema version {version}, but this video2bt supports "
        f"versions up to {LATEST}: a newer video2bt wrote it. Upgrade video2bt to use this store, or "
        "pass --db PATH (or set VIDEO2BT_DB) to use another one; the store was not changed"
    )


def migrate(con: Connection, backend: Backend) -> None:
    """Inside a transaction: apply pending migrations, after any other process's migration of the same store.
    A database of another program (tables, but no schema version) is refused, not filled with the store's tables."""
    backend.lock_migrations(con)
    tables = {str(t) for (t,) in con.execute(_TABLES).fetchall()}
    if tables and "schema_version" not in tables:
        raise StoreError(
            f"{backend.label} is not a video2bt artifact store (it has the tables {sorted(tables)[:5]} of another "
            "program); pass --db PATH (or set VIDEO2BT_DB) to use a video2bt store"
        )
    con.execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY, applied TIMESTAMPTZ)")
    row = con.execute("SELECT coalesce(max(version), 0) FROM schema_version").fetchone()
    current = int(row[0]) if row else 0
    if current > LATEST:  # a newer video2bt migrated it since this one looked
        raise newer_schema(backend.label, current)
    for version, _description, sql in MIGRATIONS:
        if version > current:
            con.execute(backend.ddl(sql))
            con.execute("INSERT INTO schema_version VALUES (?, ?)", [version, datetime.now(UTC)])
