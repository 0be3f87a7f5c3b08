"""``video2bt deploy`` and ``video2bt worker``: batch planning on a team's Prefect server, its work spread over
the workers of a process work pool (one per host)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``deploy`` and ``worker``."""
    deploy = sub.add_parser(
        "deploy", help="register the plan flow (and an inbox) as deployments on a process work pool of a server"
    )
    deploy.add_argument("--server", required=True, metavar="URL", help="the Prefect API, e.g. http://host:4200/api")
    deploy.add_argument("--pool", required=True, help="the work pool (made, of type process, if the server has none)")
    deploy.add_argument(
        "--inbox", type=Path, help="a folder every worker's host sees at this path: each new video gets one plan run"
    )
    deploy.add_argument("--cron", help='the inbox\'s schedule as a cron expression, e.g. "*/10 * * * *"')
    deploy.add_argument("--interval", type=float, help="the inbox's schedule in seconds (default 60; not with --cron)")
    deploy.add_argument("--pipeline", default="default", help="pipeline spec of the inbox's plans (default: default)")
    deploy.add_argument(
        "--results-block", metavar="TYPE/NAME",
        help="keep every run's stage results in this storage block of the server (e.g. s3-bucket/team-results, "
        "made once as the README shows), so any host finds them cached; workers need no --results then",
    )  # fmt: skip
    deploy.set_defaults(handler=_deploy)
    worker = sub.add_parser("worker", help="run a worker of a work pool on this host (until Ctrl-C or SIGTERM)")
    worker.add_argument("--server", required=True, metavar="URL", help="the Prefect API, e.g. http://host:4200/api")
    worker.add_argument("--pool", required=True, help="the work pool (see video2bt deploy)")
    worker.add_argument("--limit", type=int, default=2, help="flow runs at once on this host (default 2)")
    worker.add_argument(
        "--results", type=Path, metavar="DIR",
        help="stage results in a folder every host reaches, so another host finds them cached "
        "(default: PREFECT_LOCAL_STORAGE_PATH, else this host's Prefect home)",
    )  # fmt: skip
    worker.set_defaults(handler=_worker)


def _deploy(args: argparse.Namespace) -> int:
    from flows.team_server import use_server

    if (args.cron or args.interval) and args.inbox is None:
        from flows.pipelines import PipelineError

        raise PipelineError("--cron and --interval schedule the inbox: give --inbox DIR as well")
    use_server(args.server)  # before Prefect is imported: it reads PREFECT_API_URL once
    from flows.deploy import deploy

    done = deploy(
        args.server, args.pool, inbox=args.inbox, cron=args.cron, interval_s=args.interval, pipeline=args.pipeline,
        results_block=args.results_block,
    )  # fmt: skip
    made = "made" if done.pool_created else "found"
    print(f"work pool {done.pool!r} ({made}); deployments: {', '.join(done.deployments)}", flush=True)
    if done.results_block:
        print(f"stage results of their runs: block {done.results_block}", flush=True)
    print(f"on each host: video2bt worker --server {args.server} --pool {done.pool} --limit 2", flush=True)
    return 0


def _worker(args: argparse.Namespace) -> int:
    from flows.team_server import use_server

    use_server(args.server)
    from flows.worker import run_worker

    return run_worker(args.server, args.pool, args.limit, args.results)
