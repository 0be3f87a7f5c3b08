"""``video2bt server [--port P] [--host H] [--database URL]``: a Prefect server (API + UI) for reviews in the
browser — on 127.0.0.1 for one user, or for a team on PostgreSQL and another host, behind basic auth.

The UI must be told where its API is (``PREFECT_UI_API_URL``), else on any port but 4200 it calls 4200 and
shows "Unable to connect"; :func:`flows.server.ensure_server` sets it for the port it starts on.
"""

from __future__ import annotations

import argparse
import socket
import sys

from cli.until_stopped import until_stopped

DEFAULT_PORT = 4200
"""Prefect's own default port."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``server``."""
    parser = sub.add_parser(
        "server", help="start a Prefect server + UI on 127.0.0.1 for reviews (until Ctrl-C); prints what to set"
    )
    parser.add_argument("--port", type=int, default=None, help=f"TCP port (default {DEFAULT_PORT})")
    parser.add_argument(
        "--host", default="127.0.0.1",
        help="address to listen on (default 127.0.0.1); any other needs PREFECT_SERVER_API_AUTH_STRING=user:password",
    )  # fmt: skip
    parser.add_argument(
        "--database", metavar="URL", default=None,
        help="the server's PostgreSQL database, postgresql://user:password@host:port/db (default: Prefect's SQLite)",
    )  # fmt: skip
    parser.set_defaults(handler=_server)


def _server(args: argparse.Namespace) -> int:
    import os

    from flows.server import ServerError, ensure_server, healthy
    from flows.team_server import CLIENT_AUTH, LOOPBACK, SERVER_AUTH, check_credentials, check_database, server_env
    from storage import mask_url
    from storage.paths import data_dir

    existing = os.environ.get("PREFECT_API_URL")
    if existing and args.port is None and args.database is None and healthy(existing):
        check_credentials(existing)
        print(f"a Prefect server already answers at {existing}; its UI: {existing.removesuffix('/api')}", flush=True)
        return 0
    port = DEFAULT_PORT if args.port is None else args.port
    if not 0 < port < 65536:
        raise ServerError(f"--port {port} is no TCP port; valid: 1 … 65535")
    server_env(args.host, args.database)  # a host beyond loopback without credentials: refused before anything
    if args.database:
        check_database(args.database)
    if not _free(port, args.host):
        raise ServerError(f"port {port} on {args.host} is in use; choose another with --port")
    os.environ.pop("PREFECT_API_URL", None)  # start our own, whatever the shell pointed at
    log = data_dir() / "prefect-server.log"
    on = f" on PostgreSQL {mask_url(args.database)}" if args.database else ""
    print(f"video2bt: starting a Prefect server on {args.host}:{port}{on} (log: {log}) …", file=sys.stderr, flush=True)
    server = ensure_server(port=port, log=log, host=args.host, database=args.database)
    ui = server.url.removesuffix("/api")
    print(f"Prefect UI: {ui}", flush=True)
    print(f"in another shell: export PREFECT_API_URL={server.url}", flush=True)
    if args.host not in LOOPBACK:
        print(
            f"   (other hosts: the URL they reach, e.g. https://<your TLS proxy>/api, port {port} behind it)",
            flush=True,
        )
    if os.environ.get(SERVER_AUTH):
        print(f"   and export {CLIENT_AUTH}=<the same user:password as {SERVER_AUTH}>", flush=True)
    print("   then e.g. video2bt plan VIDEO --review ui (the flow prints the run's page when it pauses)", flush=True)
    print("Ctrl-C stops it.", flush=True)

    def check() -> None:
        if server.process is not None and server.process.poll() is not None:
            raise ServerError(f"the Prefect server exited with code {server.process.returncode}; see {log}")

    try:
        until_stopped(check)
    finally:
        server.stop()
    return 0


def _free(port: int, host: str = "127.0.0.1") -> bool:
    """True when nothing listens on ``host``:``port``."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True
