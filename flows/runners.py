"""Where parallel work runs: threads or processes on this machine, or a Dask cluster when given its address.

Only stage tasks run there; their results come back to the flow process, which alone writes DuckDB.
"""

from __future__ import annotations

from typing import Any, Literal

from schemas.errors import ExitCode, Video2BTError

RunnerKind = Literal["threads", "processes", "dask"]


class RunnerError(Video2BTError):
    """A task runner cannot be made from the options given."""

    exit_code = ExitCode.RUNNER


def task_runner(kind: RunnerKind = "threads", *, workers: int = 2, dask_address: str | None = None) -> Any:
    """A Prefect task runner: ``threads`` / ``processes`` (``workers`` of them), or ``dask`` at ``dask_address``.

    ``dask`` without an address starts a local cluster of ``workers`` processes for the flow's lifetime.

    Dask workers that may spill to disk put a ``storage/`` folder first on their ``sys.path``, which hides
    this project's ``storage`` package; so the local cluster runs without a memory limit (no spilling), and
    a remote cluster's workers must too (``dask worker --memory-limit 0``).
    """
    if dask_address or kind == "dask":
        from prefect_dask import DaskTaskRunner

        if dask_address:
            return DaskTaskRunner(address=dask_address)
        return DaskTaskRunner(
            cluster_kwargs={"n_workers": workers, "threads_per_worker": 1, "processes": True, "memory_limit": 0}
        )
    if kind == "threads":
        from prefect.task_runners import ThreadPoolTaskRunner

        return ThreadPoolTaskRunner(max_workers=workers)
    if kind == "processes":
        from prefect.task_runners import ProcessPoolTaskRunner

        return ProcessPoolTaskRunner(max_workers=workers)
    raise RunnerError(f"unknown task runner {kind!r}; valid: threads, processes, dask")
