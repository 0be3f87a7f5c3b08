"""``save_stage`` is an upsert keyed by (run, stage, name): changed content replaces the row (kind, payload, blob,
sha256, created); the same content leaves it as it was.

Kills the mutants that turn the upsert into ``DO NOTHING`` (a rerun's corrected artifact silently kept stale),
leave a column out of its ``SET``, or drop its ``WHERE`` (an unchanged artifact rewritten).
"""

from __future__ import annotations

import hashlib
import json

from storage import Store
from tests.storage.conftest import StoreAt


def test_changed_content_under_the_same_key_replaces_the_artifact(store_at: StoreAt) -> None:
    with Store(store_at("u")) as store:
        run = store.start_run("plan", {})
        first = store.save_stage(run, "synthesize", {"checks": {"ok": False}, "other": {"n": 1}})
        second = store.save_stage(run, "synthesize", {"checks": {"ok": True}})
        assert second["checks"] != first["checks"]
        art = store.artifact(run, "synthesize", "checks")
        assert art.json() == {"ok": True} and art.sha256 == second["checks"]
        assert art.sha256 == hashlib.sha256(json.dumps({"ok": True}).encode()).hexdigest()
        assert [a.name for a in store.artifacts(run, "synthesize")].count("checks") == 1  # replaced, not added
        assert store.artifact(run, "synthesize", "other").json() == {"n": 1}  # the stage's other artifact stays


def test_a_json_artifact_replaced_by_bytes_becomes_a_blob(store_at: StoreAt) -> None:
    with Store(store_at("b")) as store:
        run = store.start_run("plan", {})
        store.save_stage(run, "keyframes", {"frame_000": {"missing": True}})
        store.save_stage(run, "keyframes", {"frame_000": b"\x89PNG"})
        art = store.artifact(run, "keyframes", "frame_000")
        assert (art.kind, art.payload, art.blob) == ("blob", None, b"\x89PNG")
        assert art.sha256 == hashlib.sha256(b"\x89PNG").hexdigest()
        store.save_stage(run, "keyframes", {"frame_000": [1, 2]})
        back = store.artifact(run, "keyframes", "frame_000")
        assert (back.kind, back.json(), back.blob) == ("json", [1, 2], None)


def test_the_same_content_again_leaves_the_row_as_it_was(store_at: StoreAt) -> None:
    with Store(store_at("s")) as store:
        run = store.start_run("plan", {})
        store.save_stage(run, "interpret", {"task": {"a": 1}})
        before = store.artifact(run, "interpret", "task")
        store.save_stage(run, "interpret", {"task": {"a": 1}})
        assert store.artifact(run, "interpret", "task") == before  # created time kept: nothing was rewritten
        store.save_stage(run, "interpret", {"task": {"a": 2}})
        after = store.artifact(run, "interpret", "task")
        assert after.created > before.created and after.json() == {"a": 2}


def test_the_key_includes_run_and_stage(store_at: StoreAt) -> None:
    with Store(store_at("k")) as store:
        a, b = store.start_run("plan", {"v": 1}), store.start_run("plan", {"v": 2})
        store.save_stage(a, "interpret", {"x": {"v": "a"}})
        store.save_stage(b, "interpret", {"x": {"v": "b"}})
        store.save_stage(a, "refine", {"x": {"v": "r"}})
        assert store.artifact(a, "interpret", "x").json() == {"v": "a"}
        assert store.artifact(b, "interpret", "x").json() == {"v": "b"}
        assert store.artifact(a, "refine", "x").json() == {"v": "r"}
