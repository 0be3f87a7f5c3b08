"""Many processes on one store: each holds the file only for one call, so writers interleave and readers read."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from storage import Store
from storage.connection import LockWaits
from tests.storage.conftest import StoreAt

WRITER = textwrap.dedent(
    """
    import json, sys, time
    from storage import Store
    store = Store(sys.argv[1], lock_timeout_s=60)
    run = store.start_run("plan", {"writer": sys.argv[2]})
    for i in range(int(sys.argv[3])):
        store.save_stage(run, f"stage{i}", {"value": {"i": i}, "blob": bytes(2000)})
        time.sleep(0.01)  # a stage's work between its writes
    store.finish_run(run, "completed")
    waits = store.lock_waits
    print(json.dumps({"run": run, "opens": waits.opens, "waited": waits.waited, "max_wait_s": waits.max_wait_s}))
    """
)


def test_the_file_is_free_between_calls(tmp_path: Path) -> None:
    db = tmp_path / "free.duckdb"
    with Store(db) as store:
        run = store.start_run("plan", {})
        store.save_stage(run, "transcribe", {"t": {"text": "hi"}})
        # this process keeps its store (and its running run) while another process reads and writes
        other = subprocess.run(
            [sys.executable, "-c", f"from storage import Store; s = Store({str(db)!r}, lock_timeout_s=0); "
             "print(len(s.runs())); s.start_run('plan', {})"],
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert other.returncode == 0 and other.stdout.strip() == "1", other.stderr
        assert len(store.runs()) == 2
        store.finish_run(run, "completed")


def test_writers_in_several_processes_interleave_and_a_reader_keeps_reading(store_at: StoreAt) -> None:
    db = store_at("shared")
    Store(db).close()
    command = [sys.executable, "-c", WRITER, str(db)]
    writers = [
        subprocess.Popen([*command, str(n), "25"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for n in range(3)
    ]
    reads, reader = 0, LockWaits()
    while any(w.poll() is None for w in writers):
        store = Store(db, read_only=True, lock_timeout_s=30)
        store.runs()
        reads += 1
        reader.opens += store.lock_waits.opens
        reader.max_wait_s = max(reader.max_wait_s, store.lock_waits.max_wait_s)
    results = []
    for w in writers:
        out, err = w.communicate(timeout=120)
        assert w.returncode == 0, err[-2000:]
        results.append(json.loads(out))
    with Store(db, read_only=True) as store:
        runs = store.runs()
        assert len(runs) == 3 and {r.status for r in runs} == {"completed"}
        for r in results:
            assert len({a.stage for a in store.artifacts(r["run"])}) == 25  # every stage of every writer landed
    assert reads > 0
    assert max(r["max_wait_s"] for r in results) < 10 and reader.max_wait_s < 10


def test_a_session_holds_the_file_until_it_ends(tmp_path: Path) -> None:
    db = tmp_path / "held.duckdb"
    store = Store(db)
    probe = f"from storage import Store; Store({str(db)!r}, read_only=True, lock_timeout_s=0)"
    with store.session():
        held = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    free = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert "in use by another video2bt process" in held.stderr
    assert free.returncode == 0, free.stderr


def test_a_wait_for_another_process_is_measured(tmp_path: Path) -> None:
    db = tmp_path / "wait.duckdb"
    Store(db).close()
    holder = subprocess.Popen(
        [sys.executable, "-c", f"from storage import Store; import time; s = Store({str(db)!r})\n"
         "with s.session(): print('ready', flush=True); time.sleep(1.0)"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert holder.stdout is not None and holder.stdout.readline().strip() == "ready"
    start = time.monotonic()
    store = Store(db, lock_timeout_s=30)
    holder.wait(timeout=30)
    assert store.lock_waits.waited == 1 and 0.3 < store.lock_waits.max_wait_s <= time.monotonic() - start
