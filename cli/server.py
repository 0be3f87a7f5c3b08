"""``video2bt server [--port P]``: a Prefect server (API + UI) on 127.0.0.1 for reviews in the browser.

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
    parser.set_defaults(handler=_server)


def _server(args: argparse.Namespace) -> int:
    import os

    from flows.server import ServerError, ensure_server, healthy
    from storage.paths import data_dir

    existing = os.environ.get("PREFECT_API_URL")
    if existing and args.port is None and healthy(existing):
        print(f"a Prefect server already answers at {existing}; its UI: {existing.removesuffix('/api')}", flush=True)
        return 0
    port = DEFAULT_PORT if args.port is None else args.port
    if not 0 < port < 65536:
        raise ServerError(f"--port {port} is no TCP port; valid: 1 … 65535")
    if not _free(port):
        raise ServerError(f"port {port} on 127.0.0.1 is in use; choose another with --port")
    os.environ.pop("PREFECT_API_URL", None)  # start our own, whatever the shell pointed at
    log = data_dir() / "prefect-server.log"
    print(f"video2bt: starting a Prefect server on 127.0.0.1:{port} (log: {log}) …", file=sys.stderr, flush=True)
    server = ensure_server(port=port, log=log)
    ui = server.url.removesuffix("/api")
    print(f"Prefect UI: {ui}", flush=True)
    print(f"in another shell: export PREFECT_API_URL={server.url}", flush=True)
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


def _free(port: int) -> bool:
    """True when nothing listens on 127.0.0.1:``port``."""
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True
