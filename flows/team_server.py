"""A Prefect server for a team: on PostgreSQL, behind Prefect's basic auth, and the clients' side of that auth.

``video2bt server --database postgresql://… --host H`` runs Prefect's server on a PostgreSQL database
(``PREFECT_API_DATABASE_CONNECTION_URL=postgresql+asyncpg://…``). A server that listens beyond this machine
refuses to start without ``PREFECT_SERVER_API_AUTH_STRING`` (``user:password``); clients send
``PREFECT_API_AUTH_STRING``. Neither string nor the database's password is ever printed: every message
names them by their variable and masks the URL.
"""

from __future__ import annotations

import base64
import os
import urllib.error
import urllib.request
from urllib.parse import urlsplit

from flows.server_errors import ServerAuthError, ServerError
from storage import is_postgres_url, mask_url

LOOPBACK = frozenset({"127.0.0.1", "localhost", "::1"})
"""Hosts that no other machine reaches: the only ones a server may listen on without credentials."""
SERVER_AUTH = "PREFECT_SERVER_API_AUTH_STRING"
CLIENT_AUTH = "PREFECT_API_AUTH_STRING"


def server_env(host: str, database: str | None) -> dict[str, str]:
    """The settings a server on ``host`` (with its database at ``database``, else Prefect's SQLite) needs;
    refuses a non-loopback host without credentials."""
    if host not in LOOPBACK and not os.environ.get(SERVER_AUTH):
        raise ServerError(
            f"--host {host} lets other machines reach the server: set {SERVER_AUTH}=user:password first "
            f"(clients set {CLIENT_AUTH} to the same), and put TLS in front (README: Team set-up); "
            f"valid without credentials: --host {' or '.join(sorted(LOOPBACK))}"
        )
    return {"PREFECT_API_DATABASE_CONNECTION_URL": asyncpg_url(database)} if database else {}


def asyncpg_url(database: str) -> str:
    """A ``postgresql://`` (or ``postgres://``, ``postgresql+asyncpg://``) URL as Prefect's server takes it."""
    scheme, sep, rest = database.partition("://")
    if not sep or scheme.lower() not in ("postgresql", "postgres", "postgresql+asyncpg"):
        raise ServerError(
            f"--database {mask_url(database)} is no PostgreSQL URL; valid: postgresql://user:password@host:port/db "
            "(or leave it out: Prefect's own SQLite file)"
        )
    return f"postgresql+asyncpg://{rest}"


def check_database(database: str) -> None:
    """Fail in one line (URL masked) when the server's database does not answer or refuses the login."""
    from storage.backend_postgres import PostgresBackend

    plain = database.replace("postgresql+asyncpg://", "postgresql://", 1)
    if not is_postgres_url(plain):
        asyncpg_url(database)  # raises the one-line error
    PostgresBackend(plain).ping("the Prefect server's database", "fix --database")


def check_credentials(api_url: str, timeout_s: float = 10.0) -> None:
    """One authenticated request (``GET /admin/version``): :class:`ServerAuthError` when the server refuses it."""
    request = urllib.request.Request(f"{api_url.rstrip('/')}/admin/version", headers=auth_header())
    try:
        with urllib.request.urlopen(request, timeout=timeout_s):
            return
    except urllib.error.HTTPError as exc:
        if exc.code in (401, 403):
            raise refused(api_url) from None
        raise ServerError(
            f"the Prefect server at {mask_url(api_url)} answered HTTP {exc.code}; check PREFECT_API_URL"
        ) from None
    except OSError as exc:
        raise ServerError(
            f"the Prefect server at {mask_url(api_url)} does not answer ({exc}); start it or fix PREFECT_API_URL"
        ) from None


def use_server(server: str) -> None:
    """Point this process's Prefect client (and its children) at ``server``, its ``…/api`` URL, after checking
    that it answers and takes this client's credentials: one line each, never Prefect's traceback. Call it
    before Prefect is imported where possible (Prefect reads its settings once)."""
    if not server.startswith(("http://", "https://")):
        raise ServerError(f"--server {mask_url(server)} is no URL; valid: http(s)://HOST:PORT/api")
    check_credentials(server)
    os.environ["PREFECT_API_URL"] = server.rstrip("/")


def auth_header() -> dict[str, str]:
    """The ``Authorization`` header Prefect's client sends (from ``PREFECT_API_AUTH_STRING``), or none."""
    secret = os.environ.get(CLIENT_AUTH)
    return {"Authorization": "Basic " + base64.b64encode(secret.encode()).decode()} if secret else {}


def refused(api_url: str) -> ServerAuthError:
    """The one line for a server that refused this client: which variable to set (never its value)."""
    why = "does not match the server's" if os.environ.get(CLIENT_AUTH) else "is not set"
    return ServerAuthError(
        f"the Prefect server at {mask_url(api_url)} refused this client (HTTP 401): {CLIENT_AUTH} {why}; "
        f"set it to the server's {SERVER_AUTH} (user:password)"
    )


def as_server_error(exc: BaseException) -> ServerError | None:
    """The one-line error for a Prefect client call that the configured server refused (HTTP 401/403) or that
    found no server there, looked for along ``exc``'s chain; None for anything else."""
    configured = os.environ.get("PREFECT_API_URL", "")
    seen: BaseException | None = exc
    while seen is not None:
        response = getattr(seen, "response", None)
        if getattr(response, "status_code", None) in (401, 403):
            url = str(getattr(getattr(response, "request", None), "url", "") or configured)
            parts = urlsplit(url)
            return refused(f"{parts.scheme}://{parts.netloc}/api" if parts.netloc else url)
        if configured and (type(seen).__name__ == "ConnectError" or str(seen).startswith("Failed to reach API at")):
            return ServerError(
                f"the Prefect server at {mask_url(configured)} (PREFECT_API_URL) does not answer; start it, or unset "
                "PREFECT_API_URL to run on a private server of this command"
            )
        seen = seen.__cause__ or seen.__context__
    return None
