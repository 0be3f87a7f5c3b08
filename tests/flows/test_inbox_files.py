"""Which inbox files a serve pass plans: new content only; a failed plan waits until the file changes or a
rerun succeeds; an interrupted or crashed run is tried again."""

from __future__ import annotations

from pathlib import Path

import pytest

from flows.inbox import inbox_files, interrupted
from flows.provenance import file_sha256
from storage import Store


def test_a_failed_file_is_skipped_until_it_changes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    db = tmp_path / "s.duckdb"
    monkeypatch.setenv("VIDEO2BT_DB", str(db))
    inbox = tmp_path / "inbox"
    inbox.mkdir()
    files = {name: inbox / f"{name}.mp4" for name in ("done", "bad", "stopped", "crashed", "rerun", "new")}
    for name, path in files.items():
        path.write_text(f"content of {name}\n")
    (inbox / "notes.txt").write_text("not a video")
    outcomes = {
        "done": [("completed", None)],
        "bad": [("failed", "NotMediaError: bad.mp4: not an audio or video file")],
        "stopped": [("failed", "TerminationSignal: Execution was aborted by a termination signal.")],
        "crashed": [("failed", "CorruptMediaError: truncated"), ("crashed", None)],
        "rerun": [("failed", "SilentAudioError: silent")],
    }
    with Store(db) as store:
        for name, ends in outcomes.items():
            for status, error in ends:
                run = store.start_run("plan", {"video": str(files[name]), "video_sha256": file_sha256(files[name])})
                store.finish_run(run, status, error)
        rerun_id = store.runs("plan")[0].id  # the newest: the failed "rerun" file, then rerun successfully
        store.start_run("plan", store.run(rerun_id).inputs, run_id=rerun_id)
        store.finish_run(rerun_id, "completed")
    todo, skipped = inbox_files(inbox)
    assert [p.name for p, _ in todo] == ["crashed.mp4", "new.mp4", "stopped.mp4"]
    assert [s.path.name for s in skipped] == ["bad.mp4"]
    assert "video2bt rerun" in str(skipped[0]) and "NotMediaError" in str(skipped[0])
    files["bad"].write_text("content of bad, edited\n")  # a new sha256: planned again
    assert "bad.mp4" in [p.name for p, _ in inbox_files(inbox)[0]]


@pytest.mark.parametrize(
    ("error", "stopped"),
    [
        ("KeyboardInterrupt: ", True),
        ("TerminationSignal: Execution was aborted", True),
        ("NotMediaError: x.mp4: not an audio or video file", False),
        (None, False),
    ],
)
def test_interrupted(error: str | None, stopped: bool) -> None:
    assert interrupted(error) is stopped
