"""Scores of the planning study (RQ1) and the simulated reviewer.

- **TDA** (task decomposition accuracy) of a predicted subtask list P against the ground truth T:
  ``TDA = |{i : i < min(|P|, |T|) and P_i = T_i}| / max(|P|, |T|)`` — the fraction of positions at
  which the predicted subtask is exactly the true ``(skill, part, target)``; a missing or an extra
  step lowers it, and a right step at the wrong position does not count.
- **SVR** (syntactic validity rate): the fraction of subtrees b_i that pass the syntax checks of
  :func:`bt.check_svr` (schema, known actions/predicates/objects, action-unit shape).
- **LCR** (logical coherence rate): the fraction of subtrees whose virtual tick from ω_i reaches the
  subtask's relation without unmet preconditions or destroyed earlier relations (:func:`bt.check_lcr`).

SVR and LCR are measured on the subtrees synthesized for the *predicted* subtasks, stage by stage,
ω advancing only through stages that pass.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from planning.wording import describe
from schemas import Domain, Fact, Language, Scene, Subtask, TaskPlan, WorldState

Steps = Sequence[Subtask] | TaskPlan


def _steps(x: Steps) -> tuple[Subtask, ...]:
    return tuple(x.subtasks) if isinstance(x, TaskPlan) else tuple(x)


def tda(predicted: Steps, truth: Steps) -> float:
    """Task decomposition accuracy as defined in the module docstring (1.0 for two empty lists)."""
    p, t = _steps(predicted), _steps(truth)
    if not p and not t:
        return 1.0
    right = sum(1 for a, b in zip(p, t, strict=False) if a == b)
    return right / max(len(p), len(t))


@dataclass(frozen=True)
class CheckRates:
    """SVR and LCR of the subtrees synthesized for a task plan."""

    svr: float
    lcr: float
    stages: int


def check_rates(task: Steps, scene: Scene, domain: Domain, initial_state: WorldState | None = None) -> CheckRates:
    """SVR and LCR of the offline (backchaining) subtrees of the predicted subtasks."""
    from bt import BTError, check_lcr, check_svr, goal_of, synthesize_subtree

    steps = _steps(task)
    state = scene.initial_state if initial_state is None else initial_state
    goals: list[Fact] = []
    svr_ok = lcr_ok = 0
    for i, st in enumerate(steps):
        try:
            tree = synthesize_subtree(st, state, domain, scene)
            goal = goal_of(st, domain)
        except BTError:
            continue
        if check_svr(tree, domain, scene, root=f"b{i}"):
            continue
        svr_ok += 1
        result = check_lcr(tree, state, domain, scene, st, goals, root=f"b{i}")  # the subtask: precedence too
        if result.ok:
            lcr_ok += 1
            state = result.state
            goals.append(goal)
    n = len(steps)
    return CheckRates(svr_ok / n if n else 0.0, lcr_ok / n if n else 0.0, n)


_REPLACE: dict[Language, str] = {
    "en": "Step {k} should be: {what}.",
    "de": "Schritt {k} sollte sein: {what}.",
    "zh": "第{k}步应该是：{what}。",
}
_DELETE: dict[Language, str] = {"en": "Drop step {k}.", "de": "Streiche Schritt {k}.", "zh": "删除第{k}步。"}
_ADD_AFTER: dict[Language, str] = {
    "en": "Add after step {k}: {what}.",
    "de": "Nach Schritt {k} fehlt: {what}.",
    "zh": "在第{k}步后面加上：{what}。",
}
_ADD_START: dict[Language, str] = {
    "en": "Add at the start: {what}.",
    "de": "Am Anfang fehlt: {what}.",
    "zh": "在最前面加上：{what}。",
}


def simulated_feedback(predicted: Steps, truth: Steps, language: Language, scene: Scene, domain: Domain) -> str | None:
    """What a reviewer who knows the truth says: only the steps that are wrong, in ``language``; None
    when the prediction is right. Step numbers refer to the predicted plan (1-based)."""
    p, t = _steps(predicted), _steps(truth)
    if p == t:
        return None
    out: list[str] = []
    ops = difflib.SequenceMatcher(None, [str(s) for s in p], [str(s) for s in t], autojunk=False).get_opcodes()
    for tag, i1, i2, j1, j2 in ops:
        if tag == "equal":
            continue
        pairs = min(i2 - i1, j2 - j1) if tag == "replace" else 0
        for k in range(pairs):
            out.append(_REPLACE[language].format(k=i1 + k + 1, what=describe(t[j1 + k], language, scene, domain)))
        for k in range(i1 + pairs, i2):
            out.append(_DELETE[language].format(k=k + 1))
        for k in range(j1 + pairs, j2):
            what = describe(t[k], language, scene, domain)
            anchor = i1 + pairs  # insert before predicted step `anchor` (0-based), i.e. after step `anchor`
            out.append(
                _ADD_START[language].format(what=what)
                if anchor == 0
                else _ADD_AFTER[language].format(k=anchor, what=what)
            )
    return " ".join(out)


def scores(predicted: Steps, truth: Steps, scene: Scene, domain: Domain) -> dict[str, float]:
    """``{"TDA", "LCR", "SVR"}`` of one prediction (rates as fractions)."""
    rates = check_rates(predicted, scene, domain)
    return {"TDA": tda(predicted, truth), "LCR": rates.lcr, "SVR": rates.svr}


def evaluate_item(
    item_id: str,
    language: Language,
    truth: Steps,
    initial: TaskPlan,
    refine: Callable[[TaskPlan, str], TaskPlan],
    scene: Scene,
    domain: Domain,
) -> dict[str, Any]:
    """Scores of one demonstration before and after one round of simulated review.

    ``refine(plan, feedback)`` is the planner's refinement (offline or a model's); it is not called
    when the simulated reviewer approves.
    """
    feedback = simulated_feedback(initial, truth, language, scene, domain)
    refined = refine(initial, feedback) if feedback else initial
    return {
        "id": item_id,
        "language": language,
        "initial": scores(initial, truth, scene, domain),
        "refined": scores(refined, truth, scene, domain),
        "feedback": feedback,
        "predicted": [s.model_dump() for s in initial.subtasks],
        "refined_plan": [s.model_dump() for s in refined.subtasks],
        "truth": [s.model_dump() for s in _steps(truth)],
    }


def summarise(items: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The ``eval planning`` report: means overall and per language, plus the items themselves."""

    def mean(rows: Sequence[Mapping[str, Any]], phase: str) -> dict[str, float]:
        keys = ("TDA", "LCR", "SVR")
        return {k: (sum(r[phase][k] for r in rows) / len(rows) if rows else 0.0) for k in keys}

    languages = sorted({str(r["language"]) for r in items})
    return {
        "overall": {"initial": mean(items, "initial"), "refined": mean(items, "refined")},
        "by_language": {
            lang: {
                "initial": mean([r for r in items if r["language"] == lang], "initial"),
                "refined": mean([r for r in items if r["language"] == lang], "refined"),
            }
            for lang in languages
        },
        "items": list(items),
    }
