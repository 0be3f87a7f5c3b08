"""A model's refused answers reach the reviewer: both review pages list each with its problems and what
was done next, from answers that went through the real model backend (litellm ``mock_response``)."""

from __future__ import annotations

import json

from bt import goal_of
from flows.summaries import bt_plan_markdown, task_plan_markdown
from llm import Recorded, complete
from planning.interpret import transcript_of
from planning.model import ModelBackend, answer_json
from schemas import Subtask, TaskPlan
from specs import load_domain, load_scene

STEP = Subtask(skill="insert", part="gear1", target="shaft1")


def _backend(*answers: str) -> ModelBackend:
    recorded = Recorded(list(answers))
    return ModelBackend("openai/mock", complete_fn=lambda *a, **k: complete(*a, completion=recorded, **k))


def test_both_reviews_list_the_refused_answers() -> None:
    scene, domain = load_scene(), load_domain()
    wrong = json.dumps({"subtasks": [{"skill": "insert", "part": "gear1", "target": "shaft3"}]})
    task = _backend(wrong, answer_json([STEP])).interpret(
        transcript_of(["Put the large gear on the left shaft."], "en"), scene, domain
    )
    assert [(r.stage, r.attempt, r.outcome) for r in task.rejected] == [("interpret", 1, "retried")]
    page = task_plan_markdown(task)
    assert "## Model answers refused: 1" in page
    assert "| interpret | 1 | subtask 1: the scene's constraints forbid insert gear1 shaft3" in page

    junk = json.dumps({"tree": {"kind": "action", "action": "self_destruct", "args": []}})
    plan = _backend(junk, junk, junk).synthesize(TaskPlan(subtasks=(STEP,)), scene, domain)
    assert plan.states[-1].holds(goal_of(STEP, domain))
    page = bt_plan_markdown(plan)
    assert "## Model answers refused: 3" in page and "| synthesize b0 | 3 |" in page and "| replaced |" in page
    table, trees = page.split("### b_0", 1)
    assert "self_destruct" in table and "self_destruct" not in trees  # named as refused, never in the tree
    assert task_plan_markdown(TaskPlan(subtasks=(STEP,))).count("refused") == 0  # the offline plan has none
