"""A cache policy over the library code a stage calls, so editing ``planning/`` re-runs ``interpret``.

Prefect's TASK_SOURCE hashes only the task function's own lines; a stage's result also depends on
the packages it calls. :class:`CodeVersion` hashes every ``.py`` file of those packages.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass, field
from importlib.util import find_spec
from pathlib import Path
from typing import Any

from prefect.cache_policies import CachePolicy


@functools.cache
def package_sha256(package: str) -> str:
    """sha256 over the sources of a package of this project (file names and bytes, sorted)."""
    spec = find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        return "missing"
    digest = hashlib.sha256()
    for root in spec.submodule_search_locations:
        for path in sorted(Path(root).rglob("*.py")):
            digest.update(str(path.relative_to(root)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


@dataclass
class CodeVersion(CachePolicy):
    """Cache key part: the sources of ``packages`` (e.g. ``("planning", "specs", "schemas")``)."""

    packages: tuple[str, ...] = field(default_factory=tuple)

    def compute_key(self, task_ctx: Any, inputs: Any, flow_parameters: Any, **kwargs: Any) -> str | None:
        return hashlib.sha256("".join(package_sha256(p) for p in self.packages).encode()).hexdigest()
