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


def _incoherent_plan(tmp_path: Path) -> Path:
    """gearset_1 whose b_0 is a bare insert: nothing picks gear1 up first, so its logic check (LCR) fails."""
    from bt.synthesize import synthesize_plan
    from schemas import Action
    from specs import load_assembly, load_domain, load_scene

    plan = synthesize_plan(load_assembly("gearset_1").steps, load_domain(), load_scene())
    bare = Action(action="insert", args=("wide_gripper", "gear1", "shaft1"))
    path = tmp_path / "incoherent.json"
    path.write_text(plan.model_copy(update={"subtrees": (bare,)}).model_dump_json())
    return path


def test_execute_refuses_a_plan_that_fails_its_checks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = _incoherent_plan(tmp_path)
    db = tmp_path / "v.duckdb"
    code = main(["--db", str(db), "execute", str(plan), "--perception", "oracle"])
    err = capsys.readouterr().err
    assert code == 5 and "fails its checks" in err and "LCR" in err and "--unchecked" in err, err
    if db.exists():  # nothing ran, nothing stored
        with Store(db, read_only=True) as store:
            assert not store.runs("execute")


def test_an_unchecked_run_is_recorded_as_such(
    tmp_path: Path, prefect_server: None, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = _incoherent_plan(tmp_path)
    db = tmp_path / "v.duckdb"
    main(["--db", str(db), "execute", str(plan), "--perception", "oracle", "--unchecked", "--json"])
    assert "running an unchecked plan" in capsys.readouterr().err
    with Store(db, read_only=True) as store:
        (run,) = store.runs("execute")
    assert str(run.inputs["checked"]).startswith("unchecked: ")
