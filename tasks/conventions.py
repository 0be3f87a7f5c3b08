"""How every stage becomes a Prefect task.

Rules (the reasons are in DESIGN.md):
- cached on inputs + task source + the sources of every project module the stage's module imports
  (:mod:`tasks.code_sources`, computed, lazy imports included) + the contents of the files it reads
  (:mod:`tasks.spec_contents`: specs, prompts, a video's key-frame sidecar), with persisted results, so a
  rerun of a finished stage is free and an edit — to a stage's code, the library code behind it, or a spec
  it reads — invalidates exactly the stages that use it;
- a path whose content an argument hashes already (``video_sha256``) is ``uncached``: the key is the content,
  not where a host keeps the file, so hosts sharing one result storage share the stages of the same video;
- arguments are schema values, paths, strings and numbers — never a DB connection or a simulator
  object (Prefect cannot hash those and caching silently stops);
- tasks return schema values; the flow process alone writes them to DuckDB.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar

from prefect import Task, task
from prefect.cache_policies import INPUTS, TASK_SOURCE, CachePolicy

from tasks.code_sources import ModuleSources
from tasks.spec_contents import Source, SpecContents, sources_for

P = ParamSpec("P")
R = TypeVar("R")


def stage_cache(fn: Callable[..., Any], reads: tuple[Source, ...] = (), uncached: tuple[str, ...] = ()) -> CachePolicy:
    """The cache policy of the stage ``fn``: Prefect's own (its arguments, less those named in ``uncached``,
    and its lines) + its module sources + what it reads."""
    parameters = inspect.signature(fn).parameters
    inputs: CachePolicy = INPUTS
    for name in uncached:
        inputs = inputs - name
    return inputs + TASK_SOURCE + ModuleSources() + SpecContents(sources=sources_for(parameters, reads))


def stage_task(
    name: str,
    *,
    reads: tuple[Source, ...] = (),
    uncached: tuple[str, ...] = (),
    retries: int = 0,
    retry_delay_seconds: float = 0,
    timeout_seconds: float | None = None,
) -> Callable[[Callable[P, R]], Task[P, R]]:
    """Decorator: a cached, persisted Prefect task for one pipeline stage.

    ``reads``: the files the stage reads that its spec parameters (``scene``, ``domain`` … see
    :data:`tasks.spec_contents.SPEC_PARAMETERS`) do not name; their contents key the cache.
    ``uncached``: arguments that do not key the cache — how to reach a model (a local server's port changes
    every run), or a value a declared source keys instead (``backend``: :class:`tasks.spec_contents.Model`
    keys a remote model by its name, a local GGUF by its contents).
    """

    def wrap(fn: Callable[P, R]) -> Task[P, R]:
        options: dict[str, Any] = {
            "name": name,
            "cache_policy": stage_cache(fn, reads, uncached),
            "persist_result": True,
            "retries": retries,
            "retry_delay_seconds": retry_delay_seconds,
        }
        if timeout_seconds is not None:
            options["timeout_seconds"] = timeout_seconds
        return task(**options)(fn)

    return wrap
