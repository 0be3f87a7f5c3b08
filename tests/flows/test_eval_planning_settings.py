"""``eval planning --camera NAME --evidence on|off``: narrations rendered from another viewpoint, planning with and
without the evidence stage, one report shape for both."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from cli.main import main
from flows.eval_planning import run_eval_planning
from schemas.errors import ExitCode
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


@pytest.fixture(scope="module")
def items(shared_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One short narration (German, two steps) as the study folder."""
    folder = tmp_path_factory.mktemp("items")
    for suffix in (".yaml", ".wav"):
        shutil.copy(shared_dir / "narrations" / f"demo_09{suffix}", folder / f"demo_09{suffix}")
    return folder


def test_a_study_from_another_viewpoint_registers_it_and_scores_the_plan(items: Path) -> None:
    report = run_eval_planning(items, None, workers=2, dask_address=None, camera="opposite")
    assert (report["camera"], report["evidence"], report["evidence_used"]) == ("opposite", "on", 1.0)
    item = report["items"][0]
    assert item["evidence"]["used"] and item["evidence"]["camera"] == "opposite"
    assert item["evidence"]["movements"] == 2 and "registered to camera 'opposite'" in item["evidence"]["summary"]
    assert report["overall"]["initial"] == {"TDA": 1.0, "LCR": 1.0, "SVR": 1.0}
    assert set(report) == {
        "overall",
        "by_language",
        "items",
        "evidence",
        "camera",
        "evidence_used",
        "run_id",
        "answers",
    }
    assert report["answers"] == {"rejected": 0, "retried": 0, "drafted": 0, "repaired": 0}  # offline: no model answers
    with Store() as store:
        run = store.run(report["run_id"])
        assert run.inputs["camera"] == "opposite" and run.inputs["evidence"] == "on"


def test_a_study_without_evidence_plans_from_the_transcript_alone(items: Path) -> None:
    """The same videos (the render and the transcript come back from the cache), planned without the evidence."""
    report = run_eval_planning(items, None, workers=2, dask_address=None, camera="opposite", evidence="off")
    assert (report["camera"], report["evidence"]) == ("opposite", "off") and "evidence_used" not in report
    item = report["items"][0]
    assert item["evidence"] is None  # the evidence stage never ran
    assert item["initial"]["TDA"] == 1.0


def test_unknown_settings_are_refused_before_anything_runs(items: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "planning", str(items), "--camera", "roof"]) == ExitCode.DEMO
    err = capsys.readouterr().err
    assert "unknown camera 'roof'" in err and "'opposite'" in err
    with pytest.raises(SystemExit) as exc:
        main(["eval", "planning", str(items), "--evidence", "maybe"])
    assert exc.value.code == 2
