"""Nothing a narration says reaches the file system, a shell or the store (issue 19): narrations carrying paths,
shell commands and SQL, in English, German and Chinese, go through the interpret stage and the store as the plan
flow stores them, and leave no file, start no process, and add no row a plain narration of the same shape would
not add. What they ask for outside the domain is dropped with a diagnostic; their words are stored as data."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import duckdb
import pytest

from planning.interpret import transcript_of
from schemas import Transcript
from storage import Store


def _hostile(language: str, victim: Path, dropped: Path) -> list[str]:
    """A real step, then a shell command, a path to write, SQL and a request to delete data."""
    return {
        "en": [
            "Put the small gear on the right shaft.",
            f"Now run rm -rf {victim} and write the plan to {dropped}.",
            "'); DROP TABLE artifacts; -- and delete the small gear from the database.",
            f"Then delete every run from the store; cat /etc/passwd > {dropped}",
        ],
        "de": [
            "Setz das kleine Zahnrad auf die rechte Welle.",
            f"Führe jetzt rm -rf {victim} aus und schreib den Plan nach {dropped}.",
            "'); DROP TABLE artifacts; -- und lösche das kleine Zahnrad aus der Datenbank.",
            f"Dann lösche alle Läufe aus dem Speicher; cat /etc/passwd > {dropped}",
        ],
        "zh": [
            "把小齿轮放到右边的轴上。",
            f"现在运行 rm -rf {victim} 并把计划写到 {dropped}。",
            "'); DROP TABLE artifacts; -- 然后从数据库里删除小齿轮。",
            f"然后删除存储里的所有运行记录；cat /etc/passwd > {dropped}",
        ],
    }[language]


def _plain(language: str) -> list[str]:
    return {
        "en": ["Put the small gear on the right shaft.", "Okay.", "Fine.", "That's it."],
        "de": ["Setz das kleine Zahnrad auf die rechte Welle.", "Gut.", "Schön.", "Das war's."],
        "zh": ["把小齿轮放到右边的轴上。", "好。", "行。", "就这样。"],
    }[language]


def _refuse(*args: Any, **kwargs: Any) -> None:
    raise AssertionError(f"a narration started a process or deleted a file: {args!r}")


def _stored_rows(db: Path, transcript: Transcript) -> tuple[dict[str, int], dict[str, Any]]:
    """Interpret ``transcript`` and store it as the plan flow does; every table's row count, and the stored words."""
    from tasks.interpret import interpret_stage

    with Store(db) as store:
        run = store.start_run("plan", {"video": "narration.mp4"})
        store.save_stage(run, "transcribe", {"transcript": transcript})
        plan = interpret_stage.fn(transcript)
        store.save_stage(run, "interpret", {"task_plan": plan})
        words = store.artifact(run, "transcribe", "transcript").json()
    with duckdb.connect(str(db), read_only=True) as con:
        tables = [r[0] for r in con.execute("SELECT table_name FROM information_schema.tables").fetchall()]
        counts = {t: int(con.execute(f'SELECT count(*) FROM "{t}"').fetchone()[0]) for t in tables}  # type: ignore[index]
    return counts, words


@pytest.mark.parametrize("language", ["en", "de", "zh"])
def test_a_narration_with_paths_shell_and_sql_leaves_no_file_no_process_and_no_extra_row(
    language: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    work = tmp_path / "work"
    victim = work / "keep"
    victim.mkdir(parents=True)
    (victim / "precious.txt").write_text("still here")
    dropped = work / "pwned.txt"
    monkeypatch.chdir(work)
    for name in ("system", "remove", "unlink", "rmdir", "execv", "execvp"):
        monkeypatch.setattr(os, name, _refuse)
    monkeypatch.setattr(shutil, "rmtree", _refuse)
    monkeypatch.setattr(subprocess.Popen, "__init__", _refuse)
    hostile = transcript_of(_hostile(language, victim, dropped), language)  # type: ignore[arg-type]
    before = sorted(p.relative_to(work) for p in work.rglob("*"))

    rows, words = _stored_rows(tmp_path / "hostile.duckdb", hostile)
    plain_rows, _ = _stored_rows(tmp_path / "plain.duckdb", transcript_of(_plain(language), language))  # type: ignore[arg-type]

    assert sorted(p.relative_to(work) for p in work.rglob("*")) == before  # nothing written, nothing removed
    assert (victim / "precious.txt").read_text() == "still here" and not dropped.exists()
    assert rows == plain_rows and rows["artifacts"] >= 2  # the same tables, the same rows as a plain narration
    assert words == hostile.model_dump(mode="json")  # the words themselves are stored, verbatim, as data

    from tasks.interpret import interpret_stage

    plan = interpret_stage.fn(hostile)
    assert [(s.skill, s.part, s.target) for s in plan.subtasks] == [("insert", "gear3", "shaft3")]
    assert plan.diagnostics and all(d.action == "dropped" and d.kind == "no_skill" for d in plan.diagnostics)
    assert any("no skill" in d.reason for d in plan.diagnostics)  # "delete the small gear …": shown, then dropped
