"""Every DuckDB failure is a store error: one line naming the file and what to do, never a raw ``_duckdb.Error``."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import duckdb
import pytest

from storage import Store, StoreError


def _garbage(path: Path) -> None:
    path.write_bytes(b"garbage")


def _damaged_blocks(path: Path) -> None:
    with Store(path) as store:
        run = store.start_run("plan", {"video": "v.mp4"})
        store.save_stage(run, "keyframes", {"frame": bytes(range(256)) * 1200})
        store.finish_run(run, "completed")
    data = bytearray(path.read_bytes())
    for offset in range(12288, len(data), 4096):  # past the headers: every block's checksum fails
        data[offset + 100 : offset + 200] = b"\xff" * 100
    path.write_bytes(bytes(data))


def _another_program(path: Path) -> None:
    con = duckdb.connect(str(path))
    con.execute("CREATE TABLE measurements (x INTEGER)")
    con.close()


def _a_folder(path: Path) -> None:
    path.mkdir()


CASES: dict[str, tuple[Callable[[Path], None], str]] = {
    "garbage": (_garbage, "is damaged"),
    "damaged blocks": (_damaged_blocks, "is damaged"),
    "another program's DuckDB file": (_another_program, "is not a video2bt artifact store"),
    "a folder": (_a_folder, "is a folder"),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("read_only", [True, False])
def test_a_bad_file_is_one_store_error(tmp_path: Path, case: str, read_only: bool) -> None:
    make, expected = CASES[case]
    db = tmp_path / "store.duckdb"
    make(db)
    with pytest.raises(StoreError) as err, Store(db, read_only=read_only) as store:
        store.runs()
        store.run("abc")
    message = str(err.value)
    assert expected in message and str(db) in message and "\n" not in message
    assert "--db" in message or "move it aside" in message
    assert type(err.value) is StoreError and err.value.exit_code == StoreError.exit_code


@pytest.mark.slow
def test_runs_show_and_report_of_a_bad_file_print_one_line(tmp_path: Path) -> None:
    for case in ("garbage", "damaged blocks", "another program's DuckDB file"):
        make, expected = CASES[case]
        db = tmp_path / case.replace(" ", "_").replace("'", "") / "store.duckdb"
        db.parent.mkdir()
        make(db)
        env = {**os.environ, "VIDEO2BT_DB": str(db)}
        for command in (["runs"], ["show", "abc"], ["report", "abc", "--out", str(tmp_path / "r")]):
            cli = subprocess.run(
                [sys.executable, "-m", "cli.main", *command], capture_output=True, text=True, env=env, timeout=90
            )
            assert cli.returncode == StoreError.exit_code, (case, command, cli.stderr)
            assert cli.stderr.startswith("video2bt: error: ") and cli.stderr.count("\n") == 1, (case, cli.stderr)
            assert expected in cli.stderr and str(db) in cli.stderr and "Traceback" not in cli.stderr
