"""The DuckDB artifact store: runs, artifacts, reviews, executions, metrics.

One process (the flow process) writes; a second process that finds the file locked retries with
jittered backoff and then fails with :class:`StoreLockedError`. Each stage's artifacts land in one
transaction — all or nothing.
"""

from __future__ import annotations

import hashlib
import json
import random
import threading
import time
import uuid
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
from pydantic import BaseModel

from schemas import ExecutionReport, Review
from schemas.errors import ExitCode, Video2BTError
from storage.migrations import LATEST, MIGRATIONS
from storage.paths import db_path

ArtifactValue = BaseModel | bytes | Mapping[str, Any] | list[Any] | str | int | float | bool | None
"""What a stage may store: a schema value or plain JSON (stored as JSON), or bytes (stored as a BLOB)."""

RUN_STATUSES = ("running", "completed", "failed", "cancelled")


class StoreError(Video2BTError):
    """The artifact store cannot do what was asked."""

    exit_code = ExitCode.STORE


class StoreLockedError(StoreError):
    """Another process holds the DuckDB file."""

    exit_code = ExitCode.STORE_LOCKED


class StoreVersionError(StoreError):
    """The file has a newer schema version than this video2bt knows: it was written by a newer one."""

    exit_code = ExitCode.STORE_VERSION


@dataclass(frozen=True)
class RunRecord:
    """One row of ``runs``."""

    id: str
    flow: str
    inputs_sha256: str
    inputs: dict[str, Any]
    status: str
    started: datetime
    finished: datetime | None
    error: str | None
    parent: str | None
    provenance: dict[str, Any]


@dataclass(frozen=True)
class ArtifactRecord:
    """One row of ``artifacts``; exactly one of ``payload`` (JSON text) and ``blob`` is set."""

    run_id: str
    stage: str
    name: str
    kind: str
    sha256: str
    created: datetime
    payload: str | None
    blob: bytes | None

    def json(self) -> Any:
        """The payload parsed from JSON."""
        if self.payload is None:
            raise StoreError(f"artifact {self.stage}/{self.name} of run {self.run_id} is a blob, not JSON")
        return json.loads(self.payload)


def sha256_of(value: ArtifactValue) -> tuple[str, str | None, bytes | None]:
    """(sha256, JSON text or None, bytes or None) of a value as it will be stored."""
    if isinstance(value, bytes):
        return hashlib.sha256(value).hexdigest(), None, value
    text = value.model_dump_json() if isinstance(value, BaseModel) else json.dumps(value, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest(), text, None


def inputs_sha256(inputs: Mapping[str, Any]) -> str:
    """A stable hash of a run's inputs (JSON, keys sorted)."""
    return hashlib.sha256(json.dumps(inputs, sort_keys=True, default=str).encode()).hexdigest()


class Store:
    """A connection to the artifact store. Use as a context manager; one cursor per thread."""

    def __init__(self, path: str | Path | None = None, *, read_only: bool = False, lock_timeout_s: float = 10.0):
        self.path = Path(path) if path is not None else db_path()
        self.read_only = read_only
        self._local = threading.local()
        self._con = self._connect(lock_timeout_s)
        try:
            self.require_current()  # before anything could write to a file of a newer video2bt
            if not read_only:
                self.migrate()
        except BaseException:
            self._con.close()
            raise

    # -- connection -------------------------------------------------------------------------------

    def _connect(self, timeout_s: float) -> duckdb.DuckDBPyConnection:
        if self.read_only and not self.path.exists():
            raise StoreError(f"no artifact store at {self.path}: nothing has run yet (or pass --db PATH)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        deadline = time.monotonic() + timeout_s
        delay = 0.05
        while True:
            try:
                return duckdb.connect(str(self.path), read_only=self.read_only)
            except duckdb.IOException as exc:
                if "lock" not in str(exc).lower():
                    raise StoreError(f"cannot open the artifact store {self.path}: {exc}") from None
                if time.monotonic() >= deadline:
                    raise StoreLockedError(
                        f"the artifact store {self.path} is in use by another video2bt process "
                        f"(waited {timeout_s:.0f} s); wait for it to finish, or use --db to pick another file"
                    ) from None
                time.sleep(delay * (0.5 + random.random()))
                delay = min(delay * 2, 1.0)

    def _cursor(self) -> duckdb.DuckDBPyConnection:
        cur = getattr(self._local, "cursor", None)
        if cur is None:
            cur = self._con.cursor()
            self._local.cursor = cur
        return cur

    def close(self) -> None:
        """Close the connection (idempotent)."""
        self._con.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def transaction(self) -> Iterator[duckdb.DuckDBPyConnection]:
        """A transaction on this thread's cursor: committed on success, rolled back on any error."""
        cur = self._cursor()
        cur.execute("BEGIN TRANSACTION")
        try:
            yield cur
        except BaseException:
            cur.execute("ROLLBACK")
            raise
        cur.execute("COMMIT")

    # -- migrations -------------------------------------------------------------------------------

    def migrate(self) -> int:
        """Apply pending migrations (idempotent); returns the schema version."""
        with self.transaction() as cur:
            cur.execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY, applied TIMESTAMPTZ)")
            row = cur.execute("SELECT coalesce(max(version), 0) FROM schema_version").fetchone()
            current = int(row[0]) if row else 0
            for version, _description, sql in MIGRATIONS:
                if version > current:
                    cur.execute(sql)
                    cur.execute("INSERT INTO schema_version VALUES (?, ?)", [version, _now()])
        return self.schema_version()

    def schema_version(self) -> int:
        """The highest applied migration (0 for an empty file)."""
        cur = self._cursor()
        exists = cur.execute(
            "SELECT count(*) FROM information_schema.tables WHERE table_name = 'schema_version'"
        ).fetchone()
        if not exists or not exists[0]:
            return 0
        row = cur.execute("SELECT coalesce(max(version), 0) FROM schema_version").fetchone()
        return int(row[0]) if row else 0

    def require_current(self) -> None:
        """Fail clearly (:class:`StoreVersionError`) when the file was written by a newer video2bt;
        every open calls it, read-only or not, before anything is written."""
        version = self.schema_version()
        if version > LATEST:
            raise StoreVersionError(
                f"the artifact store {self.path} has schema version {version}, but this video2bt supports "
                f"versions up to {LATEST}: a newer video2bt wrote it. Upgrade video2bt to use this store, or "
                "pass --db PATH (or set VIDEO2BT_DB) to use another one; the file was not changed"
            )

    # -- runs -------------------------------------------------------------------------------------

    def start_run(
        self,
        flow: str,
        inputs: Mapping[str, Any],
        *,
        run_id: str | None = None,
        parent: str | None = None,
        provenance: Mapping[str, Any] | None = None,
    ) -> str:
        """Record a run as running (a rerun of an existing id sets it running again); returns its id."""
        run_id = run_id or uuid.uuid4().hex
        with self.transaction() as cur:
            cur.execute(
                """INSERT INTO runs (id, flow, inputs_sha256, inputs, status, started, parent, provenance)
                   VALUES (?, ?, ?, ?, 'running', ?, ?, ?)
                   ON CONFLICT (id) DO UPDATE SET status = 'running', started = excluded.started,
                       finished = NULL, error = NULL""",
                [
                    run_id,
                    flow,
                    inputs_sha256(inputs),
                    json.dumps(dict(inputs), sort_keys=True, default=str),
                    _now(),
                    parent,
                    json.dumps(dict(provenance or {}), sort_keys=True, default=str),
                ],
            )
        return run_id

    def finish_run(self, run_id: str, status: str, error: str | None = None) -> None:
        """Mark a run completed / failed / cancelled."""
        if status not in RUN_STATUSES:
            raise StoreError(f"unknown run status {status!r}; valid: {list(RUN_STATUSES)}")
        with self.transaction() as cur:
            cur.execute(
                "UPDATE runs SET status = ?, finished = ?, error = ? WHERE id = ?", [status, _now(), error, run_id]
            )

    def runs(self, flow: str | None = None) -> list[RunRecord]:
        """All runs, newest first."""
        sql = "SELECT * FROM runs" + (" WHERE flow = ?" if flow else "") + " ORDER BY started DESC"
        return [self._run(row) for row in self._rows(sql, [flow] if flow else [])]

    def run(self, run_id: str) -> RunRecord:
        """The run with this id (a unique prefix is enough)."""
        rows = self._rows("SELECT * FROM runs WHERE id LIKE ? ORDER BY started DESC", [run_id + "%"])
        if not rows:
            raise StoreError(f"no run {run_id!r} in {self.path}; `video2bt runs` lists them")
        if len(rows) > 1:
            ids = [r["id"] for r in rows[:5]]
            raise StoreError(f"run prefix {run_id!r} is ambiguous: {ids}; give more characters")
        return self._run(rows[0])

    def input_values(self, flow: str, key: str, status: str = "completed") -> set[str]:
        """Values of one input (e.g. ``video_sha256``) over the runs of a flow with this status."""
        rows = self._rows(
            "SELECT DISTINCT json_extract_string(inputs, ?) AS v FROM runs WHERE flow = ? AND status = ?",
            [f"$.{key}", flow, status],
        )
        return {r["v"] for r in rows if r["v"] is not None}

    # -- artifacts --------------------------------------------------------------------------------

    def save_stage(self, run_id: str, stage: str, artifacts: Mapping[str, ArtifactValue]) -> dict[str, str]:
        """Store all artifacts of one stage in one transaction; returns name → sha256.

        An artifact already stored with the same sha256 is left as it is, so a rerun stores nothing twice.
        """
        prepared = {name: sha256_of(value) for name, value in artifacts.items()}  # serialise before writing
        with self.transaction() as cur:
            for name, (sha, text, blob) in prepared.items():
                cur.execute(
                    """INSERT INTO artifacts (run_id, stage, name, kind, payload, blob, sha256, created)
                       VALUES (?, ?, ?, ?, ?, ?, ?, ?)
                       ON CONFLICT (run_id, stage, name) DO UPDATE SET kind = excluded.kind,
                           payload = excluded.payload, blob = excluded.blob, sha256 = excluded.sha256,
                           created = excluded.created
                       WHERE artifacts.sha256 <> excluded.sha256""",
                    [run_id, stage, name, "blob" if blob is not None else "json", text, blob, sha, _now()],
                )
        return {name: sha for name, (sha, _t, _b) in prepared.items()}

    def artifacts(self, run_id: str, stage: str | None = None) -> list[ArtifactRecord]:
        """A run's artifacts (optionally one stage's), in storage order."""
        sql = "SELECT * FROM artifacts WHERE run_id = ?" + (" AND stage = ?" if stage else "") + " ORDER BY id"
        return [self._artifact(r) for r in self._rows(sql, [run_id, stage] if stage else [run_id])]

    def artifact(self, run_id: str, stage: str, name: str) -> ArtifactRecord:
        """One artifact; StoreError names what the stage does have."""
        rows = self._rows("SELECT * FROM artifacts WHERE run_id = ? AND stage = ? AND name = ?", [run_id, stage, name])
        if not rows:
            have = [a.name for a in self.artifacts(run_id, stage)]
            raise StoreError(f"run {run_id} has no artifact {stage}/{name}; stage {stage!r} has {have}")
        return self._artifact(rows[0])

    # -- reviews, executions, metrics -------------------------------------------------------------

    def save_review(self, run_id: str, review: Review, round_: int) -> None:
        """Record a review (one per stage and round)."""
        with self.transaction() as cur:
            cur.execute(
                """INSERT INTO reviews (run_id, stage, round, approved, feedback, reviewer, time)
                   VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT (run_id, stage, round) DO NOTHING""",
                [run_id, review.stage, round_, review.approved, review.feedback, review.reviewer, review.time],
            )

    def reviews(self, run_id: str) -> list[tuple[int, Review]]:
        """(round, review) of a run, in order."""
        rows = self._rows("SELECT * FROM reviews WHERE run_id = ? ORDER BY id", [run_id])
        return [
            (
                int(r["round"]),
                Review(
                    stage=r["stage"],
                    approved=r["approved"],
                    feedback=r["feedback"],
                    reviewer=r["reviewer"],
                    time=r["time"],
                ),
            )
            for r in rows
        ]

    def save_execution(self, run_id: str, name: str, report: ExecutionReport) -> None:
        """Record one execution report (one per run and name, e.g. a trial id)."""
        with self.transaction() as cur:
            cur.execute(
                """INSERT INTO executions (run_id, name, seed, disturbance, recovery, success, subtasks, completed,
                       disturbances, recovered, report, created)
                   VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (run_id, name) DO NOTHING""",
                [
                    run_id, name, report.seed, report.disturbance, report.recovery, report.success,
                    report.subtasks, report.completed, report.disturbances, report.recovered,
                    report.model_dump_json(), _now(),
                ],
            )  # fmt: skip

    def executions(self, run_id: str) -> list[ExecutionReport]:
        """A run's execution reports."""
        rows = self._rows("SELECT report FROM executions WHERE run_id = ? ORDER BY id", [run_id])
        return [ExecutionReport.model_validate_json(r["report"]) for r in rows]

    def save_metrics(self, run_id: str, metrics: Mapping[str, tuple[float, str]]) -> None:
        """Record metrics as name → (value, unit), replacing earlier values of the same name."""
        with self.transaction() as cur:
            for name, (value, unit) in metrics.items():
                cur.execute(
                    """INSERT INTO metrics VALUES (?, ?, ?, ?, ?) ON CONFLICT (run_id, name)
                       DO UPDATE SET value = excluded.value, unit = excluded.unit, created = excluded.created""",
                    [run_id, name, float(value), unit, _now()],
                )

    def metrics(self, run_id: str) -> dict[str, tuple[float, str]]:
        """A run's metrics as name → (value, unit)."""
        rows = self._rows("SELECT name, value, unit FROM metrics WHERE run_id = ? ORDER BY name", [run_id])
        return {r["name"]: (float(r["value"]), r["unit"]) for r in rows}

    # -- helpers ----------------------------------------------------------------------------------

    def _rows(self, sql: str, params: list[Any]) -> list[dict[str, Any]]:
        cur = self._cursor()
        result = cur.execute(sql, params)
        names = [d[0] for d in result.description or []]
        return [dict(zip(names, row, strict=True)) for row in result.fetchall()]

    @staticmethod
    def _run(row: dict[str, Any]) -> RunRecord:
        return RunRecord(
            id=row["id"],
            flow=row["flow"],
            inputs_sha256=row["inputs_sha256"],
            inputs=json.loads(row["inputs"] or "{}"),
            status=row["status"],
            started=row["started"],
            finished=row["finished"],
            error=row["error"],
            parent=row.get("parent"),
            provenance=json.loads(row.get("provenance") or "{}"),
        )

    @staticmethod
    def _artifact(row: dict[str, Any]) -> ArtifactRecord:
        return ArtifactRecord(
            run_id=row["run_id"],
            stage=row["stage"],
            name=row["name"],
            kind=row["kind"],
            sha256=row["sha256"],
            created=row["created"],
            payload=row["payload"],
            blob=bytes(row["blob"]) if row["blob"] is not None else None,
        )


def _now() -> datetime:
    return datetime.now(UTC)
