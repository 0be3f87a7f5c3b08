"""How every stage becomes a Prefect task.

Rules (the reasons are in DESIGN.md):
- cached on inputs + task source + the sources of the packages the stage calls (``code=``), with
  persisted results, so a rerun of a finished stage is free and a change to a stage's code, or to the
  library code behind it, invalidates only the stages that use it;
- arguments are schema values, paths, strings and numbers — never a DB connection or a simulator
  object (Prefect cannot hash those and caching silently stops);
- tasks return schema values; the flow process alone writes them to DuckDB.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar

from prefect import Task, task
from prefect.cache_policies import INPUTS, TASK_SOURCE

STAGE_CACHE = INPUTS + TASK_SOURCE
"""The cache policy of every stage task."""

P = ParamSpec("P")
R = TypeVar("R")


def stage_task(
    name: str,
    *,
    code: tuple[str, ...] = ("schemas", "specs"),
    retries: int = 0,
    retry_delay_seconds: float = 0,
    timeout_seconds: float | None = None,
) -> Callable[[Callable[P, R]], Task[P, R]]:
    """Decorator: a cached, persisted Prefect task for one pipeline stage.

    ``code``: the packages whose sources the result depends on (their edits invalidate the cache).
    """
    from tasks.code_version import CodeVersion

    def wrap(fn: Callable[P, R]) -> Task[P, R]:
        options: dict[str, Any] = {
            "name": name,
            "cache_policy": STAGE_CACHE + CodeVersion(packages=code),
            "persist_result": True,
            "retries": retries,
            "retry_delay_seconds": retry_delay_seconds,
        }
        if timeout_seconds is not None:
            options["timeout_seconds"] = timeout_seconds
        return task(**options)(fn)

    return wrap
