"""The Prefect server's errors: it could not be reached or started, or it refused this client."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class ServerError(Video2BTError):
    """The Prefect server could not be reached or started."""

    exit_code = ExitCode.SERVER


class ServerAuthError(ServerError):
    """The Prefect server refused this client's credentials (none, or not the server's)."""

    exit_code = ExitCode.SERVER_AUTH
