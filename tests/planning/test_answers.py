"""What the planning study counts of a model's answers (:func:`planning.answers.answer_counts`)."""

from __future__ import annotations

from planning.answers import answer_counts
from schemas import RejectedAnswer, Subtask, TaskPlan
from schemas.task import TaskDiagnostic

STEP = Subtask(skill="insert", part="gear1", target="shaft1")


def _rejected(stage: str, attempt: int, outcome: str) -> RejectedAnswer:
    return RejectedAnswer(stage=stage, attempt=attempt, problems=("unknown part 'x'",), outcome=outcome)  # type: ignore[arg-type]


def test_counts_cover_the_interpretation_and_its_refinement_once_each() -> None:
    repaired = TaskDiagnostic(kind="forbidden", step=2, subtask=STEP, action="dropped", reason="forbidden")
    initial = TaskPlan(
        subtasks=(STEP,),
        rejected=(_rejected("interpret", 1, "retried"), _rejected("interpret", 2, "retried"),
                  _rejected("interpret", 3, "drafted")),
        diagnostics=(repaired,),
    )  # fmt: skip
    refined = TaskPlan(subtasks=(STEP,), rejected=(_rejected("refine", 1, "retried"),))
    assert answer_counts([initial, refined]) == {"rejected": 4, "retried": 3, "drafted": 1, "repaired": 1}
    assert answer_counts([initial, initial]) == {"rejected": 3, "retried": 2, "drafted": 1, "repaired": 2}
    assert answer_counts([TaskPlan(subtasks=(STEP,))]) == {"rejected": 0, "retried": 0, "drafted": 0, "repaired": 0}
