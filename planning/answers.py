"""What a model's answer must be: the answer formats, and their validation against the domain and the scene.

An answer is parsed into the formats below and every skill, part, target and constraint is checked against
the domain and the scene; what fails becomes a diagnostic, worded for the model (it is sent back for another
try) and for the reviewer (it is kept with the plan as a :class:`schemas.RejectedAnswer`).
"""

from __future__ import annotations

from collections.abc import Sequence

from pydantic import BaseModel

from llm import parse_model
from planning.grounding import build, is_feasible
from planning.interpret import infer_constraints
from schemas import BTNode, Domain, Language, RejectedAnswer, Scene, Subtask, TaskPlan


class SubtaskAnswer(BaseModel):
    """One subtask as the model writes it."""

    skill: str
    part: str
    target: str


class ConstraintAnswer(BaseModel):
    """One constraint c(o1, o2) as the model writes it."""

    predicate: str
    o1: str
    o2: str


class InterpretAnswer(BaseModel):
    """Stage A's answer format."""

    subtasks: list[SubtaskAnswer]
    constraints: list[ConstraintAnswer] = []


class SubtreeAnswer(BaseModel):
    """Stage B's answer format: one subtree."""

    tree: BTNode


def validate_task(
    text: str, scene: Scene, domain: Domain, language: Language | None, source: str
) -> TaskPlan | list[str]:
    """The task plan an answer describes, or the diagnostics that reject it."""
    try:
        answer = parse_model(text, InterpretAnswer)
    except ValueError as exc:
        return [f"the answer is {str(exc)[:300]}"]
    problems: list[str] = []
    kinds = {o.id: o.kind for o in scene.objects}
    skills = {s.name: s for s in domain.skills}
    grounding = build(scene, domain)
    used: list[str] = []
    subtasks: list[Subtask] = []
    if not answer.subtasks:
        problems.append("the answer has no subtasks; a demonstration has at least one step")
    for i, st in enumerate(answer.subtasks, start=1):
        skill = skills.get(st.skill)
        if skill is None:
            problems.append(f"subtask {i}: unknown skill {st.skill!r}; valid: {sorted(skills)}")
            continue
        target_kinds = domain.action(skill.action).param(skill.target_param).kinds
        if kinds.get(st.part) != "part":
            problems.append(f"subtask {i}: unknown part {st.part!r}; valid: {sorted(scene.ids('part'))}")
            continue
        if kinds.get(st.target) not in target_kinds:
            valid = sorted(o for o, k in kinds.items() if k in target_kinds)
            problems.append(f"subtask {i}: {st.target!r} is no valid target of {st.skill}; valid: {valid}")
            continue
        sub = Subtask(skill=st.skill, part=st.part, target=st.target)
        if not is_feasible(grounding, sub):
            allowed = sorted(f"{s} {p} {t}" for s, p, t in grounding.feasible if p == st.part)
            problems.append(f"subtask {i}: the scene's constraints forbid {sub}; for {st.part} they allow {allowed}")
            continue
        if st.part in used:
            problems.append(f"subtask {i}: part {st.part!r} is already used by an earlier subtask")
            continue
        used.append(st.part)
        subtasks.append(sub)
    constraint_facts = {(f.predicate, f.args) for f in scene.constraints}
    for c in answer.constraints:
        if c.predicate not in domain.names("constraint"):
            problems.append(f"unknown constraint predicate {c.predicate!r}; valid: {list(domain.names('constraint'))}")
        elif (c.predicate, (c.o1, c.o2)) not in constraint_facts:
            problems.append(f"{c.predicate}({c.o1}, {c.o2}) is not a constraint of scene {scene.name!r}")
    if problems:
        return problems
    return TaskPlan(
        subtasks=tuple(subtasks),
        constraints=infer_constraints(subtasks, scene, domain),
        language=language,
        source=source,
    )


def draft_task(text: str, scene: Scene, domain: Domain, language: Language | None, source: str) -> TaskPlan | None:
    """The subtasks an answer names, unchecked (for :func:`planning.feasible.make_feasible` to repair), or None
    when it is no answer of the requested form or names no subtask."""
    try:
        answer = parse_model(text, InterpretAnswer)
    except ValueError:
        return None
    if not answer.subtasks:
        return None
    subtasks = tuple(Subtask(skill=s.skill, part=s.part, target=s.target) for s in answer.subtasks)
    grounding = build(scene, domain)
    known = [s for s in subtasks if is_feasible(grounding, s)]
    return TaskPlan(
        subtasks=subtasks, constraints=infer_constraints(known, scene, domain), language=language, source=source
    )


def answer_counts(plans: Sequence[TaskPlan]) -> dict[str, int]:
    """What happened to a model's answers on the way to ``plans`` (an interpretation and its refinement):
    ``rejected`` answers in all, of which ``retried`` (asked again with the problems) and ``drafted`` (the
    last answer, handed to the feasibility repair), and ``repaired`` steps (dropped, replaced or reordered by
    it). An offline plan has none of them."""
    seen: list[RejectedAnswer] = []
    for plan in plans:
        seen.extend(r for r in plan.rejected if r not in seen)
    return {
        "rejected": len(seen),
        "retried": sum(r.outcome == "retried" for r in seen),
        "drafted": sum(r.outcome == "drafted" for r in seen),
        "repaired": sum(len(p.diagnostics) for p in plans),
    }
