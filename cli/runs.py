"""``video2bt runs`` and ``video2bt show RUN``: read-only views of the artifact store (no server)."""

from __future__ import annotations

import argparse
import json
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``runs`` and ``show``."""
    runs = sub.add_parser("runs", help="list recorded runs")
    runs.add_argument("--flow", help="only runs of this flow")
    runs.add_argument("--json", action="store_true", help="print JSON")
    runs.set_defaults(handler=_runs)
    show = sub.add_parser("show", help="show one run: inputs, status, artifacts, reviews, metrics")
    show.add_argument("run", help="run id (a unique prefix is enough)")
    show.add_argument("--json", action="store_true", help="print JSON")
    show.set_defaults(handler=_show)


def _open() -> Any:
    from storage import Store, StoreError, store_exists, store_location

    location = store_location()
    if not store_exists(location):
        raise StoreError(f"no artifact store at {_label(location)}: nothing has run yet (or pass --db PATH)")
    # read-only, one short open per read ($VIDEO2BT_LOCK_TIMEOUT: how long to wait for a writer's transaction)
    return Store(location, read_only=True)


def _label(location: Any) -> str:
    from storage import is_postgres_url, mask_url

    return mask_url(location) if is_postgres_url(location) else str(location)


def _runs(args: argparse.Namespace) -> int:
    from storage import store_exists, store_location

    location = store_location()
    if not store_exists(location):
        print("[]" if args.json else f"no runs yet ({_label(location)})")
        return 0
    with _open() as store:
        runs = store.runs(args.flow)
    if args.json:
        print(json.dumps([_run_json(r) for r in runs], indent=2))
        return 0
    if not runs:
        print("no runs yet")
    for r in runs:
        took = f"{(r.finished - r.started).total_seconds():7.1f}s" if r.finished else "      - "
        print(f"{r.id[:12]}  {r.flow:<10} {r.status:<10} {r.started:%Y-%m-%d %H:%M:%S} {took}  {r.error or ''}")
    return 0


def _show(args: argparse.Namespace) -> int:
    with _open() as store, store.session():  # one open for the whole view
        run = store.run(args.run)
        artifacts = store.artifacts(run.id)
        reviews = store.reviews(run.id)
        metrics = store.metrics(run.id)
    if args.json:
        out = _run_json(run) | {
            "artifacts": [
                {
                    "stage": a.stage,
                    "name": a.name,
                    "kind": a.kind,
                    "sha256": a.sha256,
                    "bytes": len(a.blob or a.payload or ""),
                }
                for a in artifacts
            ],
            "reviews": [{"round": n, **rv.model_dump(mode="json")} for n, rv in reviews],
            "metrics": {k: {"value": v, "unit": u} for k, (v, u) in metrics.items()},
        }
        print(json.dumps(out, indent=2))
        return 0
    print(f"run {run.id}  flow {run.flow}  status {run.status}")
    print(f"  started {run.started:%Y-%m-%d %H:%M:%S}  finished {run.finished or '-'}")
    if run.error:
        print(f"  error: {run.error}")
    print(f"  inputs: {json.dumps(run.inputs)}")
    if run.parent:
        print(f"  rerun of {run.parent}")
    print("  artifacts:")
    for a in artifacts:
        print(f"    {a.stage:<12} {a.name:<24} {a.kind:<5} {a.sha256[:12]}")
    for n, rv in reviews:
        verdict = "approved" if rv.approved else f"feedback: {rv.feedback}"
        print(f"  review {rv.stage} round {n} by {rv.reviewer}: {verdict}")
    for k, (v, u) in metrics.items():
        print(f"  metric {k} = {v:g} {u}")
    return 0


def _run_json(r: Any) -> dict[str, Any]:
    return {
        "id": r.id, "flow": r.flow, "status": r.status, "inputs": r.inputs, "inputs_sha256": r.inputs_sha256,
        "started": r.started.isoformat(), "finished": r.finished.isoformat() if r.finished else None,
        "error": r.error, "parent": r.parent, "provenance": r.provenance, "host": r.host,
    }  # fmt: skip
