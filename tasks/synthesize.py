"""Stage ``synthesize``: task plan → BT plan Π = ⟨b_0 … b_N⟩, checked (SVR, LCR)."""

from __future__ import annotations

from schemas import BTPlan, TaskPlan
from tasks.conventions import stage_task
from tasks.spec_contents import Prompts


@stage_task("synthesize", reads=(Prompts("backend"),))
def synthesize_stage(
    task: TaskPlan, domain: str = "gearset", scene: str = "gearset", backend: str = "offline"
) -> BTPlan:
    """Synthesize one subtree per subtask, advancing ω by the virtual tick (offline backchaining or a model)."""
    from specs import load_domain, load_scene

    dom, scn = load_domain(domain), load_scene(scene)
    if backend == "offline":
        from bt.synthesize import synthesize_plan

        return synthesize_plan(task, dom, scn)
    from planning.model import ModelBackend

    return ModelBackend(backend).synthesize(task, scn, dom)
