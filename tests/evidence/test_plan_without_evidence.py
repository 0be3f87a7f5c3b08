"""Through the real plan flow: a narration over unrelated footage plans exactly as the narration alone, and the
stored evidence artifact says that the evidence abstained, and why."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from flows.pipelines import plan_flow
from schemas import BTPlan
from schemas.evidence import VisualEvidence
from specs import SPECS_ROOT
from storage import Store
from tests.evidence.footage import shapes_footage

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]


def _subtasks(result: dict[str, Any]) -> list[tuple[str, str, str]]:
    plan = BTPlan.model_validate(result["plan"])
    return [(s.skill, s.part, s.target) for s in plan.task.subtasks]


def test_unrelated_footage_plans_as_the_narration_alone_and_the_artifact_says_it_abstained(
    shared_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import flows.review

    shown: dict[str, str] = {}
    real_request = flows.review.request_review

    def request_review(stage: str, markdown: str, *args: Any, **kwargs: Any) -> Any:
        shown.setdefault(stage, markdown)  # what the reviewer of each stage is shown first
        return real_request(stage, markdown, *args, **kwargs)

    monkeypatch.setattr(flows.review, "request_review", request_review)
    video = shapes_footage(tmp_path / "shapes.mp4", shared_dir / "narrations" / "demo_05.wav")
    with_evidence = plan_flow(str(video))
    assert "*visual evidence not used: footage does not match the scene (fit error" in shown["interpret"]
    shown.clear()

    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    for stage in spec["stages"]:
        if stage["name"] == "interpret":
            stage["options"] = {"evidence": False}  # the narration alone: no evidence stage at all
    pipeline = tmp_path / "pipelines" / "words_only.yaml"
    pipeline.parent.mkdir()
    pipeline.write_text(yaml.safe_dump(spec))
    words_only = plan_flow(str(video), pipeline=str(pipeline))
    assert "*visual evidence not used: switched off in the pipeline" in shown["interpret"]

    truth = yaml.safe_load((shared_dir / "narrations" / "demo_05.yaml").read_text())
    assert _subtasks(with_evidence) == _subtasks(words_only)
    assert _subtasks(words_only) == [(s["skill"], s["part"], s["target"]) for s in truth["steps"]]
    assert "evidence" in with_evidence["stages"] and "evidence" not in words_only["stages"]
    with Store() as store:
        stored = VisualEvidence.model_validate(store.artifact(with_evidence["run_id"], "evidence", "evidence").json())
    assert not stored.used and stored.movements == () and stored.camera is None
    assert stored.summary().startswith("visual evidence not used: footage does not match the scene (fit error")
