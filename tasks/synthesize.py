"""Stage ``synthesize``: task plan → BT plan Π = ⟨b_0 … b_N⟩, checked (SVR, LCR).

It takes only a plan the feasibility check passes unchanged (:func:`planning.feasible.repair`;
the interpret and refine stages hand on nothing else): a plan that skipped them is refused with the
diagnostics, never half-synthesized.
"""

from __future__ import annotations

from llm.endpoints import Endpoint
from schemas import BTPlan, TaskPlan
from tasks.conventions import stage_task
from tasks.spec_contents import Model, Prompts


@stage_task("synthesize", reads=(Prompts("backend"), Model("backend")), uncached=("endpoint", "backend"))
def synthesize_stage(
    task: TaskPlan,
    domain: str | None = None,
    scene: str | None = None,
    backend: str = "offline",
    endpoint: Endpoint | None = None,
    attempts: int = 3,
) -> BTPlan:
    """Synthesize one subtree per subtask, advancing ω by the virtual tick (offline backchaining or a model)."""
    from planning.errors import PlanningError
    from planning.feasible import repair
    from specs import load_domain, load_scene

    dom, scn = load_domain(domain), load_scene(scene)
    feasible, found = repair(task.subtasks, scn, dom)
    if feasible != task.subtasks:
        raise PlanningError(
            f"refusing to synthesize an infeasible plan (it did not pass the interpret or refine stage): "
            f"{'; '.join(str(d) for d in found)}"
        )
    if backend == "offline":
        from bt.synthesize import synthesize_plan

        return synthesize_plan(task, dom, scn)
    from planning.model import ModelBackend

    return ModelBackend(backend, endpoint=endpoint, attempts=attempts).synthesize(task, scn, dom)
