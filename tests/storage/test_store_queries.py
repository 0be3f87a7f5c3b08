"""The store's reads and run bookkeeping, each on its own: run prefixes, input values, a missing artifact, the
heartbeat and finishing a run.

Found missing by ``make mutants`` (``storage/store.py``): these were exercised only by the flow tests, so the
store's own fast tests let a wrong status filter, a heartbeat that never says "stop" or an ambiguous prefix
answered with one of its runs through.
"""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest

from storage import Store, StoreError, inputs_sha256
from storage.records import RUN_STATUSES
from storage.store import _now, default_lock_timeout_s
from tests.storage.conftest import StoreAt


def test_a_run_is_found_by_a_unique_prefix_and_an_ambiguous_or_unknown_one_is_refused(tmp_path: Path) -> None:
    with Store(tmp_path / "p.duckdb") as store:
        ids = [store.start_run("plan", {}, run_id=f"abc{i}") for i in range(7)]
        other = store.start_run("plan", {}, run_id="abd0")
        assert store.run("abd").id == other
        assert store.run("abc3").id == "abc3"
        newest_first = [r.id for r in store.runs() if r.id in ids]
        with pytest.raises(StoreError) as err:
            store.run("abc")
        assert str(err.value) == f"run prefix 'abc' is ambiguous: {newest_first[:5]}; give more characters"
        store.start_run("plan", {}, run_id="abd1")
        with pytest.raises(StoreError, match="run prefix 'abd' is ambiguous"):
            store.run("abd")  # two runs are ambiguous too
        with pytest.raises(StoreError) as err:
            store.run("zz")
        assert str(err.value) == f"no run 'zz' in {store.path}; `video2bt runs` lists them"
        for run_id in [*ids, other, "abd1"]:
            store.finish_run(run_id, "completed")


def test_input_values_are_one_inputs_values_over_a_flows_runs_of_one_status(tmp_path: Path) -> None:
    with Store(tmp_path / "i.duckdb") as store:
        for flow, video, status in [
            ("plan", "a", "completed"),
            ("plan", "a", "completed"),
            ("plan", "b", "failed"),
            ("plan", None, "completed"),
            ("execute", "c", "completed"),
        ]:
            run = store.start_run(flow, {"video_sha256": video} if video else {"other": 1})
            store.finish_run(run, status)
        assert store.input_values("plan", "video_sha256") == {"a"}
        assert store.input_values("plan", "video_sha256", "failed") == {"b"}
        assert store.input_values("execute", "video_sha256") == {"c"}
        assert store.input_values("plan", "other") == {"1"}


def test_a_missing_artifact_names_what_its_stage_has(tmp_path: Path) -> None:
    with Store(tmp_path / "a.duckdb") as store:
        run, other = store.start_run("plan", {}), store.start_run("plan", {})
        store.save_stage(run, "interpret", {"task_plan": {"n": 1}, "rejected": []})
        store.save_stage(run, "synthesize", {"bt_plan": {}})
        store.save_stage(other, "interpret", {"from_another_run": 1})
        with pytest.raises(StoreError) as err:
            store.artifact(run, "interpret", "checks")
        assert (
            str(err.value)
            == f"run {run} has no artifact interpret/checks; stage 'interpret' has ['task_plan', 'rejected']"
        )
        assert [a.name for a in store.artifacts(run)] == ["task_plan", "rejected", "bt_plan"]
        for run_id in (run, other):
            store.finish_run(run_id, "completed")


def test_the_heartbeat_beats_only_for_a_running_run_of_this_process(tmp_path: Path) -> None:
    path = tmp_path / "h.duckdb"
    with Store(path) as store:
        run = store.start_run("plan", {})
        assert store.heartbeat(run) is True
        assert store.heartbeat("no-such-run") is False
        store.finish_run(run, "completed")
        assert store.heartbeat(run) is False  # finished: the heartbeat thread stops
    path.unlink()
    assert store.heartbeat(run) is False  # the file is gone


def test_someone_elses_running_run_gets_no_heartbeat(tmp_path: Path) -> None:
    with Store(tmp_path / "o.duckdb") as store:
        run = store.start_run("plan", {})
        with store.transaction() as cur:
            cur.execute("UPDATE runs SET owner_pid = owner_pid + 1 WHERE id = ?", [run])
        assert store.heartbeat(run) is False
        store.finish_run(run, "cancelled")


def test_finishing_a_run_records_its_status_and_error_and_stops_its_heartbeat(tmp_path: Path) -> None:
    with Store(tmp_path / "f.duckdb") as store:
        run = store.start_run("plan", {"x": 1})
        beat = store._heartbeats[run]
        store.finish_run(run, "failed", "boom")
        assert beat._stop.is_set() and run not in store._heartbeats
        record = store.run(run)
        assert (record.status, record.error) == ("failed", "boom") and record.finished is not None
        assert record.inputs == {"x": 1}
        # a run finishes in a final status: not still running, not waiting at a review
        valid = [s for s in RUN_STATUSES if s not in ("running", "waiting")]
        for status in ("running", "waiting", "exploded"):
            with pytest.raises(StoreError) as err:
                store.finish_run(run, status)
            assert str(err.value) == f"unknown run status {status!r}; valid: {valid}"
        assert store.run(run).status == "failed"


def test_a_run_keeps_its_inputs_and_provenance_and_a_rerun_of_its_id_replaces_its_heartbeat(tmp_path: Path) -> None:
    with Store(tmp_path / "s.duckdb") as store:
        inputs = {"video": tmp_path / "v.mp4", "seed": 3}
        run = store.start_run("plan", inputs, provenance={"git": "abc", "at": tmp_path})
        record = store.run(run)
        assert record.inputs == {"video": str(tmp_path / "v.mp4"), "seed": 3}  # what JSON cannot hold, as text
        assert record.inputs_sha256 == inputs_sha256(inputs)
        assert record.provenance == {"git": "abc", "at": str(tmp_path)}
        assert store.run(store.start_run("plan", {})).provenance == {}
        first = store._heartbeats[run]
        assert store.start_run("plan", inputs, run_id=run) == run
        assert first._stop.is_set() and store._heartbeats[run] is not first
        assert [r.id for r in store.runs("plan")] == [r.id for r in store.runs() if r.flow == "plan"]
        store.start_run("execute", {})
        assert {r.flow for r in store.runs("execute")} == {"execute"} and len(store.runs()) == 3
        for r in store.runs():
            store.finish_run(r.id, "completed")


def test_the_lock_timeout_comes_from_the_environment_and_times_are_utc(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VIDEO2BT_LOCK_TIMEOUT", "2.5")
    assert default_lock_timeout_s() == 2.5
    assert Store(tmp_path / "t.duckdb").lock_timeout_s == 2.5
    monkeypatch.delenv("VIDEO2BT_LOCK_TIMEOUT")
    assert default_lock_timeout_s() == 10.0
    assert _now().utcoffset() == timedelta(0)


def test_mark_crashed_records_every_run_whose_owner_is_gone_and_leaves_live_ones(tmp_path: Path) -> None:
    with Store(tmp_path / "c.duckdb") as store:
        live = store.start_run("plan", {})  # listed first: a live run must not end the scan
        old, away = store.start_run("plan", {}), store.start_run("plan", {})
        store._heartbeats.pop(old).stop()
        store._heartbeats.pop(away).stop()
        beat = datetime.now(UTC) - timedelta(hours=1)
        with store.transaction() as cur:
            cur.execute("UPDATE runs SET owner_pid = NULL, owner_host = NULL, heartbeat = ? WHERE id = ?", [beat, old])
            cur.execute("UPDATE runs SET owner_host = 'another-host', heartbeat = ? WHERE id = ?", [beat, away])
        assert sorted(store.mark_crashed()) == sorted([old, away])
        assert store.mark_crashed() == []  # recorded: nothing is running there any more
        for run_id in (old, away):
            record = store.run(run_id)
            assert record.status == "crashed" and record.finished == beat  # it finished at its last heartbeat
            assert record.error is not None and record.error.startswith("crashed: its process")
        assert store.run(live).status == "running"
        store.finish_run(live, "completed")


def test_runs_are_filtered_by_flow_and_recorded_status_and_the_newest_are_kept(store_at: StoreAt) -> None:
    with Store(store_at("f")) as store:
        made = []
        for i, (flow, status) in enumerate([("plan", "completed"), ("plan", "failed"), ("assemble", "failed")] * 2):
            run = store.start_run(flow, {"i": i})
            store.finish_run(run, status)
            made.append((run, flow, status))
        newest_failed = [r for r, _, s in reversed(made) if s == "failed"]
        assert [r.id for r in store.runs(status="failed")] == newest_failed
        assert [r.id for r in store.runs(status="failed", limit=3)] == newest_failed[:3]
        assert [r.id for r in store.runs("plan", status="failed")] == [
            r for r, f, s in reversed(made) if (f, s) == ("plan", "failed")
        ]
        assert len(store.runs("plan")) == 4 and len(store.runs(limit=2)) == 2 and store.runs(status="waiting") == []
