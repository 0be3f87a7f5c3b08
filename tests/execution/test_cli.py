"""``video2bt execute``: a plan runs through the Prefect task, the report is printed and stored in DuckDB."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cli.main import main
from storage import Store

pytestmark = pytest.mark.slow


def test_execute_prints_and_stores_the_report(
    tmp_path: Path, prefect_server: None, capsys: pytest.CaptureFixture[str]
) -> None:
    db = tmp_path / "v.duckdb"
    code = main(["--db", str(db), "execute", "gearset_1", "--perception", "oracle", "--seed", "3", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["success"] else 1)
    assert out["subtasks"] == 1 and out["seed"] == 3 and out["disturbance"] == "none"
    assert any(e["kind"] == "stage" for e in out["events"])
    with Store(db, read_only=True) as store:
        (run,) = store.runs("execute")
        (stored,) = store.executions(run.id)
    assert stored.success == out["success"] and stored.ticks == out["ticks"]


def test_execute_rejects_a_file_that_is_not_a_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "plan.json"
    bad.write_text('{"not": "a plan"}')
    code = main(["--db", str(tmp_path / "v.duckdb"), "execute", str(bad)])
    err = capsys.readouterr().err
    assert code == 5 and "is not a BT plan" in err and str(bad) in err
