"""The DuckDB artifact store and the per-user data folder."""

from storage.errors import StoreError, StoreLockedError, StoreVersionError
from storage.paths import cache_dir, data_dir, db_path
from storage.records import ArtifactRecord, RunRecord, inputs_sha256, sha256_of
from storage.store import Store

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
