"""A throwaway PostgreSQL cluster on 127.0.0.1 in a folder of its own (tests, benchmarks, trying a team store).

``initdb`` + ``pg_ctl`` from the machine's PostgreSQL (``$VIDEO2BT_PG_BIN``, else ``pg_ctl`` on ``PATH``, else
Debian's ``/usr/lib/postgresql/<version>/bin``), its own port and socket folder, nothing else of the machine's.
TCP clients need the superuser's password (scram-sha-256); only the cluster's own socket trusts them. initdb
refuses to run as root, so as root the cluster runs as the ``postgres`` user that Debian's package creates.
"""

from __future__ import annotations

import os
import pwd
import secrets
import shutil
import socket
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from storage.errors import StoreError

PG_BIN_ENV = "VIDEO2BT_PG_BIN"
SUPERUSER = "postgres"


def find_bin() -> Path | None:
    """The folder of ``initdb`` and ``pg_ctl``, or None when PostgreSQL is not installed."""
    explicit = os.environ.get(PG_BIN_ENV)
    if explicit:
        return Path(explicit) if (Path(explicit) / "pg_ctl").exists() else None
    on_path = shutil.which("pg_ctl")
    if on_path and shutil.which("initdb"):
        return Path(on_path).resolve().parent
    versions = sorted(Path("/usr/lib/postgresql").glob("*/bin/pg_ctl"), key=lambda p: _version(p.parent.parent.name))
    return versions[-1].parent if versions else None


def _version(name: str) -> tuple[int, ...]:
    return tuple(int(n) for n in name.split(".") if n.isdigit())


@dataclass
class Cluster:
    """A running cluster: ``url(db)`` connects over TCP with the superuser's password."""

    root: Path
    port: int
    password: str
    bin_dir: Path
    _as_user: Callable[[], None] | None

    def url(self, database: str = "postgres") -> str:
        """A ``postgresql://`` URL of one database of this cluster."""
        return f"postgresql://{SUPERUSER}:{self.password}@127.0.0.1:{self.port}/{database}"

    def create_database(self, name: str) -> str:
        """Create an empty database; returns its URL."""
        import psycopg

        with psycopg.connect(self.url(), autocommit=True) as con:
            con.execute(f'CREATE DATABASE "{name}"')
        return self.url(name)

    def stop(self) -> None:
        """Stop the server and remove its folder."""
        self._pg_ctl("stop", "-m", "fast")
        shutil.rmtree(self.root, ignore_errors=True)

    def _pg_ctl(self, *args: str) -> None:
        subprocess.run(
            [str(self.bin_dir / "pg_ctl"), "-D", str(self.root / "data"), *args],
            check=True, capture_output=True, timeout=120, preexec_fn=self._as_user, cwd=self.root,
        )  # fmt: skip


def start_cluster(bin_dir: Path | None = None, port: int | None = None, *, durable: bool = False) -> Cluster:
    """initdb a cluster in a new temporary folder and start it on 127.0.0.1 (``port``, else a free one);
    ``durable``: commits reach the disk (fsync, as a real server's), else not (tests: faster, nothing to keep)."""
    bin_dir = bin_dir or find_bin()
    if bin_dir is None:
        raise StoreError(
            f"no PostgreSQL here (no pg_ctl on PATH, in ${PG_BIN_ENV} or /usr/lib/postgresql/*/bin); "
            "install it (Debian: apt-get install postgresql)"
        )
    root = Path(tempfile.mkdtemp(prefix="video2bt-pg-"))
    as_user = _drop_root(root)
    password = secrets.token_urlsafe(18)
    (root / "pw").write_text(password)
    port = port or _free_port()
    try:
        subprocess.run(
            [str(bin_dir / "initdb"), "-D", str(root / "data"), "-U", SUPERUSER, "--pwfile", str(root / "pw"),
             "--auth-local=trust", "--auth-host=scram-sha-256", "-E", "UTF8", "--no-sync"],
            check=True, capture_output=True, text=True, timeout=300, preexec_fn=as_user, cwd=root,
        )  # fmt: skip
        (root / "pw").unlink()
        options = f"-c listen_addresses=127.0.0.1 -p {port} -c unix_socket_directories={root}"
        options += "" if durable else " -c fsync=off"
        subprocess.run(
            [str(bin_dir / "pg_ctl"), "-D", str(root / "data"), "-o", options, "-l", str(root / "log"), "-w", "start"],
            check=True, capture_output=True, text=True, timeout=300, preexec_fn=as_user, cwd=root,
        )  # fmt: skip
    except subprocess.CalledProcessError as exc:
        log = (root / "log").read_text()[-2000:] if (root / "log").exists() else ""
        shutil.rmtree(root, ignore_errors=True)
        raise StoreError(f"the PostgreSQL test cluster did not start: {(exc.stderr or '').strip()} {log}") from None
    return Cluster(root=root, port=port, password=password, bin_dir=bin_dir, _as_user=as_user)


def _drop_root(root: Path) -> Callable[[], None] | None:
    """As root: give ``root`` to the postgres user and return a ``preexec_fn`` that becomes it; else None."""
    if os.geteuid() != 0:
        return None
    try:
        user = pwd.getpwnam(SUPERUSER)
    except KeyError:
        raise StoreError(
            "initdb refuses to run as root and there is no 'postgres' user to run it as; "
            "run as another user or install Debian's postgresql package (it creates the user)"
        ) from None
    os.chown(root, user.pw_uid, user.pw_gid)
    uid, gid = user.pw_uid, user.pw_gid

    def become() -> None:  # cwd is the cluster's folder: the caller's may be closed to that user (/root)
        os.setgroups([])
        os.setgid(gid)
        os.setuid(uid)

    return become


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])
