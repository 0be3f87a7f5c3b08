"""``video2bt deploy``: the ``plan`` and ``assemble`` flows (and an inbox) as deployments on a process work pool.

The deployments name their flows by module path (``flows.pipelines:plan_flow``), not by a file or a copy of the
code: every host that runs a worker has video2bt installed, and imports the flow from its own installation.
The pool is made (``process`` type, Prefect's default job template) when the server has none of that name.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from flows.fan_out import PLAN_DEPLOYMENT
from flows.pipelines import PipelineError

POOL_TYPE = "process"

ASSEMBLE_DEPLOYMENT = "assemble/assemble"
"""The ``assemble`` flow's deployment: a whole run (plan → match → execute) of one video on any worker."""


@dataclass(frozen=True)
class Deployed:
    """What ``deploy`` registered: the pool, whether it was made now, and the deployments' names."""

    pool: str
    pool_created: bool
    deployments: tuple[str, ...]
    results_block: str | None = None


def ensure_pool(pool: str) -> bool:
    """Make the process work pool ``pool`` unless it exists; True when it was made now. A pool of another type
    is refused (its workers would not run these flows as processes)."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.actions import WorkPoolCreate
    from prefect.exceptions import ObjectAlreadyExists, ObjectNotFound
    from prefect.workers.process import ProcessWorker

    with get_client(sync_client=True) as client:
        try:
            found = client.read_work_pool(pool)
        except ObjectNotFound:
            template = ProcessWorker.get_default_base_job_template()
            try:
                client.create_work_pool(WorkPoolCreate(name=pool, type=POOL_TYPE, base_job_template=template))
            except ObjectAlreadyExists:  # another host's deploy made it just now
                return False
            return True
    if found.type != POOL_TYPE:
        raise PipelineError(f"work pool {pool!r} is of type {found.type!r}; valid: a {POOL_TYPE!r} pool")
    return False


def deploy(
    server: str,
    pool: str,
    *,
    inbox: Path | None = None,
    cron: str | None = None,
    interval_s: float | None = None,
    pipeline: str = "default",
    results_block: str | None = None,
) -> Deployed:
    """Register ``plan/plan``, ``assemble/assemble`` (and, with ``inbox``, ``inbox/inbox`` on ``cron`` or every
    ``interval_s``) on ``pool`` of ``server``. Registering again updates them (same names). ``results_block``
    (``<block type>/<name>``, a storage block on the server): where their runs keep stage results (see
    :func:`flows.results.check_results_block`)."""
    if inbox is not None and not inbox.is_dir():
        raise PipelineError(f"--inbox {inbox} is not a folder")
    if cron and interval_s:
        raise PipelineError("give --cron or --interval, not both")
    from prefect.settings import PREFECT_API_URL, temporary_settings

    from flows.team_server import use_server

    use_server(server)
    with temporary_settings(updates={PREFECT_API_URL: server.rstrip("/")}):  # Prefect may have read it already
        env = {}
        if results_block is not None:
            from flows.results import check_results_block

            env = {"PREFECT_RESULTS_DEFAULT_STORAGE_BLOCK": check_results_block(results_block)}
        done = _register(pool, inbox, cron, interval_s, pipeline, env)
        return replace(done, results_block=results_block)


def _register(
    pool: str, inbox: Path | None, cron: str | None, interval_s: float | None, pipeline: str, env: dict[str, str]
) -> Deployed:
    from prefect import deploy as prefect_deploy
    from prefect.deployments.runner import EntrypointType

    from flows.fan_out import fan_out_inbox
    from flows.pipelines import assemble_flow, plan_flow

    created = ensure_pool(pool)
    plan_name = PLAN_DEPLOYMENT.split("/", 1)[1]
    deployments: list[Any] = [
        plan_flow.to_deployment(
            name=plan_name, entrypoint_type=EntrypointType.MODULE_PATH, description="plan one video (video2bt)"
        ),
        assemble_flow.to_deployment(
            name=ASSEMBLE_DEPLOYMENT.split("/", 1)[1],
            entrypoint_type=EntrypointType.MODULE_PATH,
            description="plan, match and execute one video on the pipeline's robot (video2bt)",
        ),
    ]
    if inbox is not None:
        schedule: dict[str, object] = {"cron": cron} if cron else {"interval": interval_s or 60.0}
        deployments.append(
            fan_out_inbox.to_deployment(
                name="inbox",
                entrypoint_type=EntrypointType.MODULE_PATH,
                parameters={"inbox": str(inbox.resolve()), "pipeline": pipeline},
                description=f"plan every new video in {inbox.resolve()}, one plan run each",
                **schedule,  # type: ignore[arg-type]
            )
        )
    for d in deployments:  # the flow-run processes a worker starts get these on top of the worker's own
        d.job_variables = {"env": env} if env else {}
    prefect_deploy(
        *deployments, work_pool_name=pool, build=False, push=False, print_next_steps_message=False,
        ignore_warnings=True,
    )  # fmt: skip
    names = (PLAN_DEPLOYMENT, ASSEMBLE_DEPLOYMENT, *(("inbox/inbox",) if inbox is not None else ()))
    return Deployed(pool=pool, pool_created=created, deployments=names)
