"""Stage ``interpret`` (Stage A): transcript + key frames → subtasks and constraints; and its refinement.

Whatever planner drafts the plan (offline, a model, a refinement round), the stage hands on only a
feasible one: :func:`planning.feasible.make_feasible` drops, replaces or reorders what the scene and the
domain do not allow and keeps a diagnostic of each change in the plan, for the review and the store.
"""

from __future__ import annotations

from schemas import Domain, KeyFrame, Scene, TaskPlan, Transcript
from schemas.evidence import VisualEvidence
from tasks.conventions import stage_task
from tasks.spec_contents import Prompts


@stage_task("interpret", reads=(Prompts("backend"),))
def interpret_stage(
    transcript: Transcript,
    keyframes: tuple[KeyFrame, ...] = (),
    domain: str = "gearset",
    scene: str = "gearset",
    backend: str = "offline",
    evidence: VisualEvidence | None = None,
) -> TaskPlan:
    """Interpret the demonstration with the offline planner or a model (``backend`` = litellm model name)."""
    from specs import load_domain, load_scene

    dom, scn = load_domain(domain), load_scene(scene)
    if backend == "offline":
        from planning.interpret import interpret_offline

        return _feasible(interpret_offline(transcript, scn, dom, keyframes=keyframes, evidence=evidence), scn, dom)
    from planning.model import ModelBackend

    draft = ModelBackend(backend, accept_draft=True).interpret(transcript, scn, dom, keyframes, evidence)
    return _feasible(draft, scn, dom)


@stage_task("refine", reads=(Prompts("backend"),))
def refine_stage(
    plan: TaskPlan,
    feedback: str,
    language: str | None = None,
    domain: str = "gearset",
    scene: str = "gearset",
    backend: str = "offline",
    transcript: Transcript | None = None,
) -> TaskPlan:
    """Apply one round of a reviewer's natural-language feedback to a task plan.

    A model backend rebuilds the interpretation's conversation from ``transcript`` (tasks share no state).
    """
    from specs import load_domain, load_scene

    dom, scn = load_domain(domain), load_scene(scene)
    from frontend.transcribe import check_language

    lang = check_language(language or plan.language or "en")
    if backend == "offline":
        from planning.refine import refine_offline

        return _feasible(refine_offline(plan, feedback, lang, scn, dom), scn, dom)
    from planning.model import ModelBackend

    refined = ModelBackend(backend, accept_draft=True).refine(plan, feedback, scn, dom, lang, transcript=transcript)
    return _feasible(refined, scn, dom)


def _feasible(draft: TaskPlan, scene: Scene, domain: Domain) -> TaskPlan:
    """The draft as synthesis may take it; :class:`planning.PlanningError` when nothing plannable is left."""
    from planning.feasible import make_feasible

    return make_feasible(draft, scene, domain)
