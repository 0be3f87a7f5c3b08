"""The DuckDB artifact store and the per-user data folder."""

from storage.paths import cache_dir, data_dir, db_path
from storage.store import (
    ArtifactRecord,
    RunRecord,
    Store,
    StoreError,
    StoreLockedError,
    StoreVersionError,
    inputs_sha256,
    sha256_of,
)

__all__ = [
    "ArtifactRecord",
    "RunRecord",
    "Store",
    "StoreError",
    "StoreLockedError",
    "StoreVersionError",
    "cache_dir",
    "data_dir",
    "db_path",
    "inputs_sha256",
    "sha256_of",
]
