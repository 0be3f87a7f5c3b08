"""Where video2bt keeps its data: one per-user folder, overridable by environment."""

from __future__ import annotations

import os
from pathlib import Path


def data_dir() -> Path:
    """``$VIDEO2BT_HOME``, else ``$XDG_DATA_HOME/video2bt``, else ``~/.local/share/video2bt`` (created)."""
    explicit = os.environ.get("VIDEO2BT_HOME")
    if explicit:
        root = Path(explicit)
    else:
        xdg = os.environ.get("XDG_DATA_HOME")
        root = (Path(xdg) if xdg else Path.home() / ".local" / "share") / "video2bt"
    root.mkdir(parents=True, exist_ok=True)
    return root


def db_path() -> Path:
    """The DuckDB artifact store: ``$VIDEO2BT_DB`` or ``<data_dir>/video2bt.duckdb``; with a PostgreSQL URL in
    ``$VIDEO2BT_DB`` (:func:`storage.location.store_location`) the data dir's file, which that store does not use."""
    explicit = os.environ.get("VIDEO2BT_DB")
    if explicit and "://" not in explicit:
        return Path(explicit)
    return data_dir() / "video2bt.duckdb"


def cache_dir(name: str) -> Path:
    """A named cache folder under the data dir (model weights, renders …), created."""
    path = data_dir() / "cache" / name
    path.mkdir(parents=True, exist_ok=True)
    return path
