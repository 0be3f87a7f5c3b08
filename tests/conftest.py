"""Test-wide environment: a private data dir and Prefect home, offline models, headless rendering.

Set before anything imports prefect, litellm or mujoco.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("VIDEO2BT_SHARED", REPO.parent / "shared"))

_home = Path(tempfile.mkdtemp(prefix="video2bt-tests-"))
os.environ["VIDEO2BT_HOME"] = str(_home)
os.environ.pop("VIDEO2BT_DB", None)
os.environ.pop("VIDEO2BT_SPECS", None)  # a developer's own specs folder must not leak into the tests
os.environ["PREFECT_HOME"] = str(_home / "prefect")
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("HF_HUB_OFFLINE", "1")

from flows.prefect_env import configure  # noqa: E402
from schemas import Domain, Scene  # noqa: E402
from specs import load_domain, load_scene  # noqa: E402

configure()


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """../shared (narrations, menagerie); tests that need it skip only when it is absent."""
    if not SHARED.is_dir():
        pytest.skip(f"shared data folder {SHARED} is absent")
    return SHARED


@pytest.fixture(scope="session")
def domain() -> Domain:
    """The shipped default domain (the gearset's), loaded once; a test module may define its own."""
    return load_domain()


@pytest.fixture(scope="session")
def scene() -> Scene:
    """The shipped default scene, loaded once (frozen: tests share it)."""
    return load_scene()


@pytest.fixture(scope="session")
def prefect_server() -> Iterator[None]:
    """One Prefect test server for the whole session (starting several at once fails on 2 cores)."""
    from prefect.testing.utilities import prefect_test_harness

    with prefect_test_harness(server_startup_timeout=120):
        yield


@pytest.fixture(scope="module")
def real_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A real `prefect server start` on a free 127.0.0.1 port for one test module (its API URL)."""
    from flows.server import ensure_server, free_port

    home = tmp_path_factory.mktemp("prefect-server")
    saved = {k: os.environ.get(k) for k in ("PREFECT_API_URL", "PREFECT_HOME")}
    os.environ.pop("PREFECT_API_URL", None)
    os.environ["PREFECT_HOME"] = str(home)
    srv = ensure_server(port=free_port(), log=home / "server.log", timeout_s=180)
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    try:
        yield srv.url
    finally:
        srv.stop()


@pytest.fixture(scope="session")
def pg_cluster() -> Iterator[object]:
    """A PostgreSQL cluster of our own on 127.0.0.1 for the session (:mod:`storage.pg_cluster`). Missing
    PostgreSQL fails the tests that need it under CI (``.ci/run`` installs it) and skips them elsewhere."""
    from storage.pg_cluster import find_bin, start_cluster

    if find_bin() is None:
        message = "PostgreSQL is not installed (Debian: apt-get install postgresql; .ci/run installs it)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    cluster = start_cluster()
    try:
        yield cluster
    finally:
        cluster.stop()


@pytest.fixture
def pg_url(pg_cluster: object) -> str:
    """The URL (with the superuser's password) of a new, empty database of the session's cluster."""
    import uuid

    from storage.pg_cluster import Cluster

    assert isinstance(pg_cluster, Cluster)
    return pg_cluster.create_database(f"t_{uuid.uuid4().hex[:16]}")
