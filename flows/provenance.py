"""Provenance of a run: which code, specs and models produced its artifacts."""

from __future__ import annotations

import hashlib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from specs import shipped_files


def file_sha256(path: str | Path, chunk: int = 1 << 20) -> str:
    """sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            digest.update(block)
    return digest.hexdigest()


def specs_sha256() -> str:
    """One hash over every shipped spec file, so a changed spec is visible in a run's provenance."""
    digest = hashlib.sha256()
    for path in shipped_files():
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def provenance(**extra: Any) -> dict[str, Any]:
    """Versions of video2bt and its main dependencies, the specs hash, plus ``extra`` (models, backends …)."""
    versions: dict[str, str | None] = {}
    for name in ("video2bt", "prefect", "mujoco", "py-trees", "faster-whisper", "litellm", "torch"):
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            versions[name] = None
    return {"versions": versions, "specs_sha256": specs_sha256(), **extra}
