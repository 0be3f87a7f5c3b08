"""Store tests run on both backends: a DuckDB file and a PostgreSQL database of the session's cluster."""

from __future__ import annotations

import uuid
from collections.abc import Callable
from pathlib import Path

import pytest

StoreAt = Callable[[str], "str | Path"]
"""A fresh store location per name (the same name again: the same location)."""


@pytest.fixture(params=["duckdb", "postgresql"])
def store_at(request: pytest.FixtureRequest, tmp_path: Path) -> StoreAt:
    """``store_at("name")``: a DuckDB file in the test's folder, or a new database of the PostgreSQL cluster."""
    made: dict[str, str | Path] = {}
    if request.param == "duckdb":
        return lambda name: made.setdefault(name, tmp_path / f"{name}.duckdb")
    cluster = request.getfixturevalue("pg_cluster")

    def database(name: str) -> str | Path:
        if name not in made:
            made[name] = cluster.create_database(f"{name.lower()}_{uuid.uuid4().hex[:12]}")
        return made[name]

    return database
