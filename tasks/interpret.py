"""Stage ``interpret`` (Stage A): transcript + key frames → subtasks and constraints; and its refinement.

Whatever planner drafts the plan (offline, a model, a refinement round), the stage hands on only a
feasible one: :func:`planning.feasible.make_feasible` drops, replaces or reorders what the scene and the
domain do not allow and keeps a diagnostic of each change in the plan, for the review and the store.
"""

from __future__ import annotations

from llm.endpoints import Endpoint
from schemas import Domain, KeyFrame, Scene, TaskPlan, Transcript
from schemas.evidence import VisualEvidence, usable
from tasks.conventions import stage_task
from tasks.spec_contents import Model, Prompts


@stage_task("interpret", reads=(Prompts("backend"), Model("backend")), uncached=("endpoint", "backend"))
def interpret_stage(
    transcript: Transcript,
    keyframes: tuple[KeyFrame, ...] = (),
    domain: str | None = None,
    scene: str | None = None,
    backend: str = "offline",
    evidence: VisualEvidence | None = None,
    endpoint: Endpoint | None = None,
    attempts: int = 3,
) -> TaskPlan:
    """Interpret the demonstration with the offline planner or a model (``backend`` = litellm model name or
    ``local:…``; ``endpoint``: where that model answers and how fast, when video2bt measured it)."""
    from specs import load_domain, load_scene

    dom, scn = load_domain(domain), load_scene(scene)
    if backend == "offline":
        from planning.interpret import interpret_offline

        draft = interpret_offline(transcript, scn, dom, keyframes=keyframes, evidence=evidence)
    else:
        from planning.model import ModelBackend

        draft = ModelBackend(backend, accept_draft=True, endpoint=endpoint, attempts=attempts).interpret(
            transcript, scn, dom, keyframes, evidence
        )
    # whoever drafted it, what the video shows outranks what was said (planning.shown)
    return _feasible(draft, scn, dom, usable(evidence))


@stage_task("refine", reads=(Prompts("backend"), Model("backend")), uncached=("endpoint", "backend"))
def refine_stage(
    plan: TaskPlan,
    feedback: str,
    language: str | None = None,
    domain: str | None = None,
    scene: str | None = None,
    backend: str = "offline",
    transcript: Transcript | None = None,
    endpoint: Endpoint | None = None,
    attempts: int = 3,
) -> TaskPlan:
    """Apply one round of a reviewer's natural-language feedback to a task plan.

    ``language``: the feedback's language; None reads it from the feedback itself (a reviewer may answer in
    English, German or Chinese whatever the video's language; a model reads any). A model backend rebuilds the
    interpretation's conversation from ``transcript`` (tasks share no state).
    """
    from specs import load_domain, load_scene

    dom, scn = load_domain(domain), load_scene(scene)
    from frontend.transcribe import check_language

    if backend == "offline":
        from planning.refine import refine_offline

        said = check_language(language) if language else None
        return _feasible(refine_offline(plan, feedback, said, scn, dom), scn, dom)
    lang = check_language(language or plan.language or "en")
    from planning.model import ModelBackend

    refined = ModelBackend(backend, accept_draft=True, endpoint=endpoint, attempts=attempts).refine(
        plan, feedback, scn, dom, lang, transcript=transcript
    )
    return _feasible(refined, scn, dom)


def _feasible(draft: TaskPlan, scene: Scene, domain: Domain, evidence: VisualEvidence | None = None) -> TaskPlan:
    """The draft as synthesis may take it (checked against ``evidence`` too, when given);
    :class:`planning.PlanningError` when nothing plannable is left."""
    from planning.feasible import make_feasible

    return make_feasible(draft, scene, domain, evidence)
