"""An infeasible draft never kills a flow (issue 14): the plan flow repairs it, stores the diagnostics
with the plan, shows them to the reviewer, and fails only when nothing plannable is left.

Drafts come from a narration whose words ask for a forbidden step (rendered, transcribed by Whisper,
planned offline) and from a model backend whose answers go through the real ``llm.complete`` →
``litellm.completion`` path with litellm's own ``mock_response``.
"""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from flows.pipelines import plan_flow
from flows.summaries import task_plan_markdown
from planning.errors import PlanningError
from planning.interpret import transcript_of
from schemas import BTPlan, Subtask, TaskPlan
from specs import SPECS_ROOT, load_domain, load_scene
from storage import Store

os.environ["VIDEO2BT_REVIEW_POLL_S"] = "1"


def _steps(*triples: str) -> tuple[Subtask, ...]:
    return tuple(Subtask(skill=s, part=p, target=t) for s, p, t in (x.split() for x in triples))


def _answer(*triples: str) -> str:
    return json.dumps({"subtasks": [s.model_dump() for s in _steps(*triples)], "constraints": []})


def _pipeline(folder: Path, interpret_backend: str, *, evidence: bool = True) -> str:
    """The default pipeline with a model interpreting (synthesis stays offline backchaining); ``evidence``
    False plans from the words alone (what the video shows would fill in the steps a draft lost)."""
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    for stage in spec["stages"]:
        if stage["name"] == "interpret":
            stage["backend"] = interpret_backend
            if not evidence:
                stage.setdefault("options", {})["evidence"] = False
    name = interpret_backend.replace("/", "_") + ("" if evidence else "-words")
    path = folder / "pipelines" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(spec))
    return str(path)


class Answers:
    """litellm.completion answering with the next recorded text through its own ``mock_response`` (the
    last one repeats); ``calls`` keeps each call's arguments."""

    def __init__(self, original: Callable[..., Any]) -> None:
        self.original = original
        self.queue: list[str] = []
        self.calls: list[dict[str, Any]] = []

    def __call__(self, **kwargs: Any) -> Any:
        self.calls.append(kwargs)
        answer = self.queue.pop(0) if len(self.queue) > 1 else self.queue[0]
        return self.original(**kwargs, mock_response=answer)


@pytest.fixture
def answers(monkeypatch: pytest.MonkeyPatch) -> Iterator[Answers]:
    from llm import litellm_module

    litellm = litellm_module()
    recorded = Answers(litellm.completion)
    monkeypatch.setattr(litellm, "completion", recorded)
    yield recorded


def _task_plan(run_id: str, stage: str = "interpret", name: str = "task_plan") -> TaskPlan:
    with Store() as store:
        return TaskPlan.model_validate(store.artifact(run_id, stage, name).json())


@pytest.fixture(scope="module")
def forbidden_video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-step demonstration whose second sentence asks for the cover plate on the left shaft (forbidden:
    the scene has only can_place_on(cover_plate, base_plate)); the hand puts it on the base plate."""
    from demo.audio import synthesize_narration
    from demo.render import DemoOptions, render_demo

    scene = load_scene()
    steps = _steps("insert gear1 shaft1", "place cover_plate base_plate")
    texts = ("First put the large gear on the left shaft.", "Now put the cover plate onto the left shaft.")
    narration = synthesize_narration(steps, texts, scene, narration_id="forbidden")
    out = tmp_path_factory.mktemp("forbidden") / "forbidden.mp4"
    render_demo(narration, out, scene=scene, source="piper", options=DemoOptions(fps=8, width=320, height=240))
    return out


# -- flow level ---------------------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.usefixtures("prefect_server")
def test_video2bt_plan_completes_on_a_narration_that_asks_for_a_forbidden_step(
    forbidden_video: Path, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from cli.main import main
    from cli.report import write_report

    assert main(["plan", str(forbidden_video), "--review", "auto", "--json"]) == 0
    out, err = capsys.readouterr()
    result = json.loads(out)
    assert result["subtasks"] == [s.model_dump() for s in _steps("insert gear1 shaft1", "place cover_plate base_plate")]
    assert result["checks"]["ok"]
    assert "the draft was changed: step 2 (place cover_plate shaft1): replaced by place cover_plate base_plate" in err
    plan = _task_plan(result["run_id"])
    (d,) = plan.diagnostics
    assert (d.kind, d.step, d.action) == ("forbidden", 2, "replaced")
    assert d.subtask == Subtask(skill="place", part="cover_plate", target="shaft1")
    assert "can_place_on(cover_plate, shaft1)" in d.reason
    with Store() as store:
        run = store.run(result["run_id"])
        assert run.status == "completed"
        assert [(r.stage, r.approved) for _n, r in store.reviews(run.id)] == [("interpret", True), ("synthesize", True)]
        bt = BTPlan.model_validate(store.artifact(run.id, "synthesize", "bt_plan").json())
        assert bt.task.diagnostics == plan.diagnostics  # the BT plan carries the plan it was built from
        page = write_report(store, run.id, tmp_path).read_text()
    assert "<h3>Feasibility: changes to the planner's draft</h3>" in page
    assert "place cover_plate shaft1" in page


@pytest.mark.slow
@pytest.mark.usefixtures("prefect_server")
def test_a_model_answering_a_forbidden_subtask_gets_its_plan_repaired_and_stored(
    demo_video: Path, answers: Answers, tmp_path: Path
) -> None:
    answers.queue[:] = [_answer("insert gear1 shaft1", "engage gear3 cover_plate")]
    result = plan_flow(str(demo_video), pipeline=_pipeline(tmp_path, "openai/mock-forbidden"), review="auto")
    plan = BTPlan.model_validate(result["plan"])
    assert plan.task.subtasks == _steps("insert gear1 shaft1", "insert gear3 shaft3")
    interpret_calls = [c for c in answers.calls if c["response_format"]["json_schema"]["name"] == "interpret_answer"]
    assert len(interpret_calls) == 3 and "forbid" in interpret_calls[1]["messages"][-1]["content"]
    stored = _task_plan(result["run_id"])
    assert stored.source == "openai/mock-forbidden"
    (d,) = stored.diagnostics
    assert (d.kind, d.step, d.action, d.replacement) == ("forbidden", 2, "replaced", _steps("insert gear3 shaft3")[0])
    with Store() as store:
        assert store.run(result["run_id"]).status == "completed"
        assert store.artifact(result["run_id"], "synthesize", "checks").json()["ok"]


@pytest.mark.slow
@pytest.mark.usefixtures("prefect_server")
def test_the_ui_review_shows_the_diagnostics_and_a_refinement_is_checked_too(
    demo_video: Path, answers: Answers, tmp_path: Path
) -> None:
    from tests.flows.test_prefect_plumbing import resume_when_paused

    forbidden = _answer("insert gear1 shaft1", "engage gear3 cover_plate")
    refined = _answer("insert gear1 shaft1", "insert gear3 shaft3", "insert gear1 shaft2")  # gear1 twice
    answers.queue[:] = [forbidden, forbidden, forbidden, refined]

    def reviewer() -> None:
        resume_when_paused("plan", {"approved": False, "feedback": "gear one also goes on the middle shaft"}, 1)
        resume_when_paused("plan", {"approved": True, "reviewer": "ana"}, 1)  # the corrected subtasks
        resume_when_paused("plan", {"approved": True, "reviewer": "ana"}, 1)  # the tree

    thread = threading.Thread(target=reviewer)
    thread.start()
    pipeline = _pipeline(tmp_path, "openai/mock-review")
    result = plan_flow(str(demo_video), pipeline=pipeline, review="ui", poll_interval_s=1)
    thread.join(timeout=120)
    plan = BTPlan.model_validate(result["plan"])
    assert plan.task.subtasks == _steps("insert gear1 shaft1", "insert gear3 shaft3")
    first = _task_plan(result["run_id"])
    assert [d.kind for d in first.diagnostics] == ["forbidden"]
    round1 = _task_plan(result["run_id"], "refine_interpret", "task_plan_round1")
    (d,) = round1.diagnostics
    assert (d.kind, d.step, d.action) == ("forbidden", 3, "dropped") and "insert gear1 shaft1" in d.reason
    with Store() as store:
        run = store.run(result["run_id"])
        flow_run_id = run.provenance["flow_run_id"]
        reviews = [(r.stage, r.approved, r.reviewer) for _n, r in store.reviews(run.id)]
        assert reviews[0][:2] == ("interpret", False) and reviews[-1] == ("synthesize", True, "ana")
    markdown = _review_markdown(flow_run_id, "review-interpret")
    assert "## Feasibility: 1 change(s) to the draft" in markdown
    assert "`engage gear3 cover_plate`" in markdown and "replaced by `insert gear3 shaft3`" in markdown


def _review_markdown(flow_run_id: str, key: str) -> str:
    """The markdown a review point published for one flow run (what the Prefect UI shows)."""
    import asyncio
    import uuid

    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterFlowRunId, ArtifactFilterKey

    async def read() -> str:
        async with get_client() as client:
            found = await client.read_artifacts(
                artifact_filter=ArtifactFilter(
                    key=ArtifactFilterKey(any_=[key]),
                    flow_run_id=ArtifactFilterFlowRunId(any_=[uuid.UUID(flow_run_id)]),
                )
            )
        return "\n".join(str(a.data) for a in found)

    return asyncio.run(read())


@pytest.mark.slow
@pytest.mark.usefixtures("prefect_server")
def test_a_flow_fails_only_when_nothing_plannable_is_left_with_the_diagnostics(
    demo_video: Path, answers: Answers, tmp_path: Path
) -> None:
    answers.queue[:] = [_answer("insert bolt shaft1", "fasten nut bolt")]
    with pytest.raises(PlanningError) as info:  # from the words alone: the video would show the steps
        plan_flow(str(demo_video), pipeline=_pipeline(tmp_path, "openai/mock-nothing", evidence=False), review="auto")
    message = str(info.value)
    assert message.startswith("no plannable step is left of the 2-step draft from openai/mock-nothing")
    assert "step 1 (insert bolt shaft1): dropped [no_skill]: 'bolt' is no movable part" in message
    assert "step 2 (fasten nut bolt): dropped [no_skill]: no skill 'fasten'" in message
    with Store() as store:
        run = store.runs("plan")[0]
        assert run.status == "failed" and "no plannable step" in (run.error or "") and "'bolt'" in (run.error or "")
        assert store.reviews(run.id) == []  # nothing was handed to review


@pytest.mark.slow
@pytest.mark.usefixtures("prefect_server")
def test_a_bt_plan_whose_checks_fail_is_never_approved_automatically(
    demo_video: Path, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import flows.plan

    failing = {
        "SVR": 1.0, "LCR": 0.5, "ok": False,
        "diagnostics": [{"path": "b1", "rule": "goal_not_reached", "message": "the tree fails before the goal holds"}],
    }  # fmt: skip
    monkeypatch.setattr(flows.plan, "_checks", lambda plan, pipeline: failing)
    video = tmp_path / "checks.mp4"
    video.write_bytes(demo_video.read_bytes())
    with pytest.raises(PlanningError, match=r"fails its checks \(SVR 1.00, LCR 0.50\): b1: \[goal_not_reached\]"):
        plan_flow(str(video), review="auto")
    with Store() as store:
        run = store.runs("plan")[0]
        assert run.status == "failed" and "fails its checks" in (run.error or "")
        assert [r.stage for _n, r in store.reviews(run.id)] == ["interpret"]  # no approval of the tree
        assert ("synthesize", "bt_plan") in {(a.stage, a.name) for a in store.artifacts(run.id)}  # kept to inspect


# -- task level (no server) ---------------------------------------------------------------------------


def test_the_refine_stage_repairs_what_the_feedback_asks_for() -> None:
    from tasks.interpret import refine_stage

    plan = TaskPlan(subtasks=_steps("insert gear1 shaft1", "insert gear3 shaft3"), language="en", source="offline")
    refined = refine_stage.fn(plan, "the second step is the cover plate onto the left shaft", "en")
    assert refined.subtasks == _steps("insert gear1 shaft1", "place cover_plate base_plate")
    (d,) = refined.diagnostics
    assert d.step == 2 and d.kind == "forbidden" and d.replacement == refined.subtasks[1]


def test_the_interpret_stage_repairs_an_offline_draft() -> None:
    from tasks.interpret import interpret_stage

    said = ["Put the large gear on the left shaft.", "Now put the cover plate onto the left shaft."]
    transcript = transcript_of(said, "en")
    plan = interpret_stage.fn(transcript)
    assert plan.subtasks == _steps("insert gear1 shaft1", "place cover_plate base_plate")
    assert plan.diagnostics[0].subtask == Subtask(skill="place", part="cover_plate", target="shaft1")


def test_the_synthesize_stage_refuses_an_infeasible_plan() -> None:
    from tasks.synthesize import synthesize_stage

    bad = TaskPlan(subtasks=_steps("insert gear1 shaft1", "engage gear3 cover_plate"))
    with pytest.raises(PlanningError, match=r"refusing to synthesize an infeasible plan.*engage gear3 cover_plate"):
        synthesize_stage.fn(bad)


def test_the_interpret_review_markdown_lists_the_diagnostics() -> None:
    from planning.feasible import make_feasible

    plan = make_feasible(
        TaskPlan(
            subtasks=_steps("engage gear2 compound_gear", "insert compound_gear shaft2", "place cover_plate shaft1")
        ),
        load_scene(),
        load_domain(),
    )
    markdown = task_plan_markdown(plan)
    assert "## Feasibility: 2 change(s) to the draft" in markdown
    assert "| 2 | `insert compound_gear shaft2` | order | moved | 1 |" in markdown
    assert "| 3 | `place cover_plate shaft1` | forbidden | replaced by `place cover_plate base_plate` | 3 |" in markdown
    assert "## Feasibility" not in task_plan_markdown(TaskPlan(subtasks=_steps("insert gear1 shaft1")))
