"""The artifact store: runs, artifacts, reviews, executions, metrics — in a DuckDB file (the default) or in a
PostgreSQL database that many hosts share (:mod:`storage.backend`); the same records, keys and upserts in both.

Many processes share one file: each opens it for one operation — a stage's transaction, a read — and
closes it again (:mod:`storage.connection`), so plans run side by side and ``runs`` works while a flow
runs or waits hours for a review. A process that finds the file held retries with jittered backoff and
then fails with :class:`StoreLockedError`. Each stage's artifacts land in one transaction — all or
nothing. A running run records its owner process and a heartbeat (:mod:`storage.liveness`); a run
whose owner died is shown as crashed, and recorded so by the next process that opens the file to write.
"""

from __future__ import annotations

import json
import os
import threading
import uuid
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from schemas import ExecutionReport, Review
from storage.backend import Connection, backend_for, rows_of
from storage.connection import LockWaits
from storage.errors import StoreError, StoreLockedError, StoreVersionError
from storage.liveness import Heartbeat, this_process
from storage.location import is_postgres_url, store_location
from storage.migrations import LATEST
from storage.records import (
    RUN_STATUSES,
    ArtifactRecord,
    ArtifactValue,
    RunRecord,
    artifact_record,
    inputs_sha256,
    run_record,
    sha256_of,
)
from storage.schema import migrate, newer_schema, schema_version

__all__ = [
    "RUN_STATUSES",
    "ArtifactRecord",
    "ArtifactValue",
    "RunRecord",
    "Store",
    "StoreError",
    "StoreLockedError",
    "StoreVersionError",
    "inputs_sha256",
    "sha256_of",
]


def default_lock_timeout_s() -> float:
    """How long an open waits for another process by default (``$VIDEO2BT_LOCK_TIMEOUT``, 10 s)."""
    return float(os.environ.get("VIDEO2BT_LOCK_TIMEOUT", "10"))


class Store:
    """The artifact store at ``path``: a DuckDB file, or a ``postgresql://`` URL of a store shared by many hosts.
    Each call opens a connection (DuckDB: the file), does its work and closes it again; :meth:`session` keeps one
    connection for a batch of calls. Use as a context manager."""

    def __init__(self, path: str | Path | None = None, *, read_only: bool = False, lock_timeout_s: float | None = None):
        location = path if path is not None else store_location()
        self._backend = backend_for(location)
        self.path = None if is_postgres_url(location) else Path(location)
        """The DuckDB file, or None for a PostgreSQL store."""
        self.location = self._backend.label
        """What messages name: the file, or the URL with its password masked."""
        self.read_only = read_only
        self.lock_timeout_s = default_lock_timeout_s() if lock_timeout_s is None else lock_timeout_s
        self.lock_waits = LockWaits()
        self._local = threading.local()  # this thread's open connection, while a call or session runs
        self._heartbeats: dict[str, Heartbeat] = {}
        try:
            with self._session():
                self.require_current()  # before anything could write to a store of a newer video2bt
                if not read_only:
                    self.migrate()
                    self.mark_crashed()
        except BaseException:
            self._backend.close()
            raise

    # -- connection -------------------------------------------------------------------------------

    @contextmanager
    def _session(self) -> Iterator[Connection]:
        """This thread's connection: the open one, or one opened now and released at the end. Any database
        error inside becomes a :class:`StoreError` naming the store."""
        with self._backend.lock():
            con = getattr(self._local, "con", None)
            if con is not None:
                yield con
                return
            con = self._backend.open(read_only=self.read_only, timeout_s=self.lock_timeout_s, waits=self.lock_waits)
            self._local.con = con
            try:
                yield con
            except Exception as exc:
                mapped = self._backend.error(exc)
                if mapped is None:
                    raise
                raise mapped from None
            finally:
                self._local.con = None
                self._backend.release(con)

    @contextmanager
    def session(self) -> Iterator[Store]:
        """Keep one connection open for several calls (a page of reads); other processes wait meanwhile, so
        keep it short — never across a stage or a review."""
        with self._session():
            yield self

    def close(self) -> None:
        """Stop this store's heartbeats and close its connections (idempotent; a DuckDB file is not held
        between calls anyway)."""
        for beat in self._heartbeats.values():
            beat.stop()
        self._heartbeats.clear()
        self._backend.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def transaction(self) -> Iterator[Connection]:
        """A transaction (one open of the store): committed on success, rolled back on any error."""
        with self._session() as con:
            con.execute("BEGIN TRANSACTION")
            try:
                yield con
            except BaseException:
                con.execute("ROLLBACK")
                raise
            con.execute("COMMIT")

    # -- migrations -------------------------------------------------------------------------------

    def migrate(self) -> int:
        """Apply pending migrations (idempotent, one process at a time); returns the schema version."""
        with self.transaction() as cur:
            migrate(cur, self._backend)
        return self.schema_version()

    def schema_version(self) -> int:
        """The highest applied migration (0 for an empty store)."""
        with self._session() as cur:
            return schema_version(cur)

    def require_current(self) -> None:
        """Fail clearly (:class:`StoreVersionError`) when a newer video2bt wrote the store;
        every open calls it, read-only or not, before anything is written."""
        version = self.schema_version()
        if version > LATEST:
            raise newer_schema(self.location, version)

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
        """Record a run as running, owned by this process (a rerun of an existing id sets it running again);
        returns its id. Its heartbeat runs until :meth:`finish_run` or :meth:`close`."""
        run_id = run_id or uuid.uuid4().hex
        owner = this_process()
        with self.transaction() as cur:
            cur.execute(
                """INSERT INTO runs (id, flow, inputs_sha256, inputs, status, started, parent, provenance,
                       owner_pid, owner_host, owner_start, heartbeat)
                   VALUES (?, ?, ?, ?, 'running', ?, ?, ?, ?, ?, ?, ?)
                   ON CONFLICT (id) DO UPDATE SET status = 'running', started = excluded.started,
                       finished = NULL, error = NULL, owner_pid = excluded.owner_pid,
                       owner_host = excluded.owner_host, owner_start = excluded.owner_start,
                       heartbeat = excluded.heartbeat""",
                [
                    run_id,
                    flow,
                    inputs_sha256(inputs),
                    json.dumps(dict(inputs), sort_keys=True, default=str),
                    _now(),
                    parent,
                    json.dumps(dict(provenance or {}), sort_keys=True, default=str),
                    owner.pid,
                    owner.host,
                    owner.start,
                    _now(),
                ],
            )
        earlier = self._heartbeats.pop(run_id, None)
        if earlier is not None:
            earlier.stop()
        self._heartbeats[run_id] = Heartbeat(lambda: self.heartbeat(run_id))
        return run_id

    def heartbeat(self, run_id: str) -> bool:
        """Refresh the heartbeat of a run this process owns; False once it is no longer running here
        (or the file is gone), so the heartbeat thread stops."""
        if self.path is not None and not self.path.exists():
            return False
        owner = this_process()
        with self.transaction() as cur:
            row = cur.execute(
                "UPDATE runs SET heartbeat = ? WHERE id = ? AND status = 'running' "
                "AND owner_pid = ? AND owner_host = ? RETURNING id",
                [_now(), run_id, owner.pid, owner.host],
            ).fetchone()
        return bool(row and row[0])

    def finish_run(self, run_id: str, status: str, error: str | None = None) -> None:
        """Mark a run completed / failed / cancelled (or crashed); its heartbeat stops."""
        if status not in RUN_STATUSES or status in ("running", "waiting"):
            valid = [s for s in RUN_STATUSES if s not in ("running", "waiting")]
            raise StoreError(f"unknown run status {status!r}; valid: {valid}")
        beat = self._heartbeats.pop(run_id, None)
        if beat is not None:
            beat.stop()
        with self.transaction() as cur:
            cur.execute(
                "UPDATE runs SET status = ?, finished = ?, error = ? WHERE id = ?", [status, _now(), error, run_id]
            )

    def wait_for_review(self, run_id: str) -> None:
        """Mark a run ``waiting``: its process ends at a review and no heartbeat is due (never crashed for it);
        :meth:`start_run` with its id sets it running again."""
        beat = self._heartbeats.pop(run_id, None)
        if beat is not None:
            beat.stop()
        with self.transaction() as cur:
            cur.execute("UPDATE runs SET status = 'waiting', finished = NULL, error = NULL WHERE id = ?", [run_id])

    def end_waiting(self, run_id: str, status: str, error: str) -> bool:
        """Finish a run that waits at a review and will not be resumed (its review timed out, or it was cancelled):
        ``failed`` or ``cancelled`` with ``error``. False when it no longer waits (it was resumed meanwhile)."""
        if status not in ("failed", "cancelled"):
            raise StoreError(f"a waiting run ends {status!r}; valid: ['failed', 'cancelled']")
        with self.transaction() as cur:
            row = cur.execute(
                "UPDATE runs SET status = ?, finished = ?, error = ? WHERE id = ? AND status = 'waiting' RETURNING id",
                [status, _now(), error, run_id],
            ).fetchone()
        return bool(row)

    def mark_crashed(self) -> list[str]:
        """Record as crashed every running run whose owner process is gone; returns their ids."""
        crashed = []
        with self.transaction() as cur:
            # in id order: two hosts marking the same runs at once take their row locks alike (no deadlock)
            for row in rows_of(cur.execute("SELECT * FROM runs WHERE status = 'running' ORDER BY id")):
                crashed_row = run_record(row, _now())
                if crashed_row.status != "crashed":
                    continue
                cur.execute(
                    "UPDATE runs SET status = 'crashed', finished = ?, error = ? WHERE id = ? AND status = 'running'",
                    [crashed_row.finished or _now(), crashed_row.error, row["id"]],
                )
                crashed.append(str(row["id"]))
        return crashed

    def runs(self, flow: str | None = None, *, status: str | None = None, limit: int | None = None) -> list[RunRecord]:
        """All runs (of ``flow``; recorded with ``status``), newest first; the newest ``limit`` of them when given."""
        where = [(c, v) for c, v in (("flow", flow), ("status", status)) if v is not None]
        sql = "SELECT * FROM runs" + (" WHERE " + " AND ".join(f"{c} = ?" for c, _ in where) if where else "")
        sql += " ORDER BY started DESC" + (f" LIMIT {int(limit)}" if limit is not None else "")
        return [self._run(row) for row in self._rows(sql, [v for _, v in where])]

    def run(self, run_id: str) -> RunRecord:
        """The run with this id (a unique prefix is enough)."""
        rows = self._rows("SELECT * FROM runs WHERE id LIKE ? ORDER BY started DESC", [run_id + "%"])
        if not rows:
            raise StoreError(f"no run {run_id!r} in {self.location}; `video2bt runs` lists them")
        if len(rows) > 1:
            ids = [r["id"] for r in rows[:5]]
            raise StoreError(f"run prefix {run_id!r} is ambiguous: {ids}; give more characters")
        return self._run(rows[0])

    def input_values(self, flow: str, key: str, status: str = "completed") -> set[str]:
        """Values of one input (e.g. ``video_sha256``) over the runs of a flow with this status."""
        rows = self._rows(
            f"SELECT DISTINCT {self._backend.json_text('inputs')} AS v FROM runs WHERE flow = ? AND status = ?",
            [key, flow, status],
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
        return [artifact_record(r) for r in self._rows(sql, [run_id, stage] if stage else [run_id])]

    def artifact(self, run_id: str, stage: str, name: str) -> ArtifactRecord:
        """One artifact; StoreError names what the stage does have."""
        rows = self._rows("SELECT * FROM artifacts WHERE run_id = ? AND stage = ? AND name = ?", [run_id, stage, name])
        if not rows:
            have = [a.name for a in self.artifacts(run_id, stage)]
            raise StoreError(f"run {run_id} has no artifact {stage}/{name}; stage {stage!r} has {have}")
        return artifact_record(rows[0])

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
        with self._session() as cur:
            return rows_of(cur.execute(sql, params))

    @staticmethod
    def _run(row: dict[str, Any]) -> RunRecord:
        return run_record(row, _now())


def _now() -> datetime:
    return datetime.now(UTC)
