"""The artifact store (a DuckDB file, or a shared PostgreSQL database) and the per-user data folder."""

from storage.backend import store_exists
from storage.errors import StoreError, StoreLockedError, StoreUnreachableError, StoreVersionError
from storage.location import is_postgres_url, mask_url, store_location
from storage.paths import cache_dir, data_dir, db_path
from storage.records import ArtifactRecord, RunRecord, inputs_sha256, sha256_of
from storage.store import Store

__all__ = [
    "ArtifactRecord",
    "RunRecord",
    "Store",
    "StoreError",
    "StoreLockedError",
    "StoreUnreachableError",
    "StoreVersionError",
    "cache_dir",
    "data_dir",
    "db_path",
    "inputs_sha256",
    "is_postgres_url",
    "mask_url",
    "sha256_of",
    "store_exists",
    "store_location",
]
