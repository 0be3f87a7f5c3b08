"""Stage A and Stage B by a (vision-)language model through litellm, validated and retried.

Every answer is parsed into the answer schemas below and checked against the domain and the scene:
an unknown skill, part, target, predicate or action, a part used twice, a subtask the scene's
constraints forbid, a subtree that fails the BT syntax checks or whose virtual tick from ω_i does not
reach the subtask's relation — each becomes a diagnostic sent back to the model for another try
(at most ``attempts`` answers per call). So text in a narration or a feedback that asks for anything
outside the domain cannot produce a plan or tree that passes. With ``accept_draft`` (the interpret and
refine stages) a plan answer that still fails after the last attempt becomes a draft, which
:func:`planning.feasible.make_feasible` repairs (dropping or replacing what the validation refused).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel

from llm import Message, complete, parse_model, render, user_message
from planning.errors import PlanningError
from planning.grounding import build, is_feasible
from planning.interpret import infer_constraints
from schemas import BTNode, BTPlan, Domain, KeyFrame, Language, Scene, Subtask, TaskPlan, Transcript, WorldState
from schemas.evidence import VisualEvidence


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


@dataclass
class ModelBackend:
    """Interpretation, synthesis and refinement by one litellm model (``openai/gpt-4o``,
    ``ollama_chat/llama3.1``, ``openai/<name>`` with ``api_base`` …).

    ``complete_fn`` is the call itself (:func:`llm.complete` by default; a cached Prefect task
    wrapping it fits); ``options`` go to every call (``mock_response`` in tests, ``max_tokens`` …).
    The last interpretation's conversation is kept so that :meth:`refine` continues it.

    ``accept_draft``: when every attempt at a plan fails validation, return the last answer that names
    subtasks as a draft (:func:`draft_task`) instead of raising; the caller must pass it through
    :func:`planning.feasible.make_feasible`, which drops or replaces what the validation refused (the
    interpret and refine stages do).
    """

    model: str
    api_base: str | None = None
    attempts: int = 3
    timeout_s: float = 60.0
    retries: int = 4
    complete_fn: Callable[..., str] = complete
    options: dict[str, Any] = field(default_factory=dict)
    conversation: list[Message] = field(default_factory=list)
    accept_draft: bool = False

    def _ask(
        self,
        messages: list[Message],
        response_format: type[BaseModel],
        check: Callable[[str], Any],
        draft: Callable[[str], Any] | None = None,
    ) -> Any:
        """Ask, validate, and re-ask with the diagnostics until an answer passes (at most ``attempts``).

        ``draft``: what to make of the last answer when none passed (None: raise after all)."""
        problems: list[str] = []
        text = ""
        for _ in range(self.attempts):
            text = self.complete_fn(
                self.model,
                messages,
                response_format,
                api_base=self.api_base,
                timeout_s=self.timeout_s,
                retries=self.retries,
                **self.options,
            )
            result = check(text)
            messages.append({"role": "assistant", "content": text})
            if not isinstance(result, list):
                return result
            problems = result
            messages.append(user_message(render("retry_user.j2", diagnostics=problems)))
        fallback = draft(text) if draft is not None else None
        if fallback is not None:
            return fallback
        raise PlanningError(
            f"{self.model} gave no valid answer in {self.attempts} attempts; last problems: {'; '.join(problems)[:600]}"
        )

    def interpret(
        self,
        transcript: Transcript,
        scene: Scene,
        domain: Domain,
        keyframes: Sequence[KeyFrame] = (),
        evidence: VisualEvidence | None = None,
    ) -> TaskPlan:
        """Stage A: subtasks and constraints from the transcript, key frames (as images) and evidence."""
        images = [k.png for k in keyframes if k.png]
        messages: list[Message] = [
            {"role": "system", "content": _interpret_system(scene, domain, transcript.language)},
            user_message(
                render(
                    "interpret_user.j2",
                    language=transcript.language,
                    segments=transcript.segments,
                    evidence=evidence.movements if evidence else (),
                    n_images=len(images),
                ),
                images,
            ),
        ]
        plan = self._ask(
            messages,
            InterpretAnswer,
            lambda t: validate_task(t, scene, domain, transcript.language, self.model),
            self._drafting(scene, domain, transcript.language, self.model),
        )
        self.conversation = messages
        return plan

    def refine(
        self,
        plan: TaskPlan,
        feedback: str,
        scene: Scene,
        domain: Domain,
        language: Language | None = None,
        *,
        transcript: Transcript | None = None,
    ) -> TaskPlan:
        """One refinement round, continuing the interpretation's conversation. A fresh backend (say, in
        another process) rebuilds it from ``transcript`` and ``plan``; without either it starts anew."""
        language = language or plan.language or "en"
        messages = list(self.conversation)
        if not messages:
            messages = [{"role": "system", "content": _interpret_system(scene, domain, language)}]
            if transcript is not None:
                messages.append(
                    user_message(
                        render(
                            "interpret_user.j2",
                            language=transcript.language,
                            segments=transcript.segments,
                            evidence=(),
                            n_images=0,
                        )
                    )
                )
                messages.append({"role": "assistant", "content": answer_json(plan.subtasks)})
        messages.append(
            user_message(render("refine_user.j2", subtasks=plan.subtasks, feedback=feedback, language=language))
        )
        source = f"{self.model}+refined"
        refined = self._ask(
            messages,
            InterpretAnswer,
            lambda t: validate_task(t, scene, domain, language, source),
            self._drafting(scene, domain, language, source),
        )
        self.conversation = messages
        return refined

    def _drafting(
        self, scene: Scene, domain: Domain, language: Language | None, source: str
    ) -> Callable[[str], TaskPlan | None] | None:
        if not self.accept_draft:
            return None
        return lambda text: draft_task(text, scene, domain, language, source)

    def synthesize(
        self, task: TaskPlan, scene: Scene, domain: Domain, initial_state: WorldState | None = None
    ) -> BTPlan:
        """Stage B: each b_i generated with ω_i in context, checked (SVR + virtual tick), retried."""
        from bt import check_lcr, check_svr, goal_of

        state = scene.initial_state if initial_state is None else initial_state
        states: list[WorldState] = [state]
        trees: list[BTNode] = []
        goals: list[Any] = []
        system = _synthesize_system(scene, domain)
        for i, st in enumerate(task.subtasks):
            goal = goal_of(st, domain)
            messages: list[Message] = [
                {"role": "system", "content": system},
                user_message(
                    render(
                        "synthesize_user.j2",
                        index=i,
                        total=len(task.subtasks),
                        subtask=st,
                        goal=str(goal),
                        earlier=[str(g) for g in goals],
                        state=[str(f) for f in state.facts],
                    )
                ),
            ]

            def check(text: str, state: WorldState = state, root: str = f"b{i}", goal: Any = goal) -> Any:
                try:
                    tree = parse_model(text, SubtreeAnswer).tree
                except ValueError as exc:
                    return [f"the answer is not a valid subtree: {str(exc)[:400]}"]
                svr = check_svr(tree, domain, scene, root=root)
                if svr:
                    return [str(d) for d in svr]
                result = check_lcr(tree, state, domain, scene, goal, goals, root=root)
                if not result.ok:
                    return [str(d) for d in result.diagnostics]
                return (tree, result.state)

            tree, state = self._ask(messages, SubtreeAnswer, check)
            trees.append(tree)
            goals.append(goal)
            states.append(state)
        return BTPlan(task=task, subtrees=tuple(trees), states=tuple(states), domain=domain.name, scene=scene.name)


def _interpret_system(scene: Scene, domain: Domain, language: Language) -> str:
    skills = [
        {"name": s.name, "relation": s.relation, "target_kinds": domain.action(s.action).param(s.target_param).kinds}
        for s in domain.skills
    ]
    objects = [
        {
            "id": o.id,
            "kind": o.kind,
            "names": [*o.aliases.get(language, ()), *(o.aliases.get("en", ()) if language != "en" else ())] or [o.id],
        }
        for o in scene.objects
        if o.kind in ("part", "fixed")
    ]
    return render(
        "interpret_system.j2",
        skills=skills,
        objects=objects,
        scene=scene,
        constraints=[str(c) for c in scene.constraints],
    )


def _synthesize_system(scene: Scene, domain: Domain) -> str:
    predicates = [
        {"name": p.name, "category": p.category, "description": p.description, "params": [x.name for x in p.params]}
        for p in domain.predicates
    ]
    actions = [
        {
            "name": a.name,
            "params": [x.name for x in a.params],
            "pre": [str(f) for f in a.preconditions],
            "add": [str(f) for f in a.add],
            "delete": [str(f) for f in a.delete],
        }
        for a in domain.actions
    ]
    objects = [{"id": o.id, "kind": o.kind} for o in scene.objects]
    return render(
        "synthesize_system.j2",
        predicates=predicates,
        actions=actions,
        objects=objects,
        constraints=[str(c) for c in scene.constraints],
        robot=scene.robot,
    )


def answer_json(subtasks: Sequence[Subtask]) -> str:
    """An interpretation answer as a model would write it (for tests and recorded answers)."""
    return json.dumps({"subtasks": [s.model_dump() for s in subtasks], "constraints": []})
