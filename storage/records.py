"""What the store hands back (rows of ``runs`` and ``artifacts``) and how stored values are hashed."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from pydantic import BaseModel

from storage.errors import StoreError
from storage.liveness import gone_reason

ArtifactValue = BaseModel | bytes | Mapping[str, Any] | list[Any] | str | int | float | bool | None
"""What a stage may store: a schema value or plain JSON (stored as JSON), or bytes (stored as a BLOB)."""

RUN_STATUSES = ("running", "completed", "failed", "cancelled", "crashed", "waiting")
"""``crashed``: the process that ran it died (kill -9, power loss) while it was running. ``waiting``: a review
suspended it (a deployment run); no process runs it until the review is answered and a worker takes it up."""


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
    host: str | None = None
    """The host whose process ran (or runs) it: runs of a shared store come from many."""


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


def artifact_record(row: dict[str, Any]) -> ArtifactRecord:
    """An ``artifacts`` row as a record."""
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


def run_record(row: dict[str, Any], now: datetime) -> RunRecord:
    """A ``runs`` row as a record. A running run whose owner is gone reads as crashed even before a writer
    records it (a read-only view cannot write); it finished at its last heartbeat."""
    status, error, finished = row["status"], row["error"], row["finished"]
    if status == "running":
        # a store of schema < 3 (read-only, not migrated) has no owner columns: .get gives None
        reason = gone_reason(
            row.get("owner_pid"), row.get("owner_host"), row.get("owner_start"), row.get("heartbeat"), now
        )
        if reason is not None:
            status, finished = "crashed", row.get("heartbeat") or now
            error = (
                f"crashed: {reason}; `video2bt rerun {row['id'][:12]}` runs it again (finished stages come back cached)"
            )
    return RunRecord(
        id=row["id"],
        flow=row["flow"],
        inputs_sha256=row["inputs_sha256"],
        inputs=json.loads(row["inputs"] or "{}"),
        status=status,
        started=row["started"],
        finished=finished,
        error=error,
        parent=row.get("parent"),
        provenance=json.loads(row.get("provenance") or "{}"),
        host=row.get("owner_host"),
    )
