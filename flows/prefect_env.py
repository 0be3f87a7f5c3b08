"""A hermetic Prefect home under the data dir, so a first run needs no setup and no server.

Call :func:`configure` before the first ``import prefect`` (the CLI does it in ``main``). Values the
user already set in the environment win.
"""

from __future__ import annotations

import os
from pathlib import Path

from storage.paths import data_dir


def configure(home: Path | None = None, *, capture_logs: bool = False, verbose: bool = False) -> Path:
    """Point Prefect at ``<data_dir>/prefect`` (or ``home``) unless the user configured it; returns the home.

    ``capture_logs``: Prefect's log lines of this process go to the run's log file (:mod:`flows.run_log`),
    and to stderr as well only when ``verbose``.
    """
    prefect_home = Path(os.environ.get("PREFECT_HOME") or home or data_dir() / "prefect")
    prefect_home.mkdir(parents=True, exist_ok=True)
    defaults = {
        "PREFECT_HOME": str(prefect_home),
        "PREFECT_LOCAL_STORAGE_PATH": str(prefect_home / "storage"),
        "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
        "PREFECT_SERVER_UI_SHOW_PROMOTIONAL_CONTENT": "false",
        "PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS": "120",
        "PREFECT_LOGGING_LEVEL": "WARNING",
        "PREFECT_SERVER_API_HOST": "127.0.0.1",
        "LITELLM_LOCAL_MODEL_COST_MAP": "True",
    }
    for key, value in defaults.items():
        os.environ.setdefault(key, value)
    from flows.server import guard_ephemeral_servers_from_spawn

    guard_ephemeral_servers_from_spawn()  # a private server must not outlive this process, even mid-start-up
    if capture_logs:
        from flows.run_log import capture

        capture(verbose)
    return prefect_home
