"""Planning: Stage A (subtasks + constraints) and Stage B (per-subtask BT) from a demonstration.

- offline (default, no model): :func:`planning.interpret.interpret_offline`,
  :func:`planning.refine.refine_offline`; Stage B is the backchaining synthesizer of :mod:`bt`;
- by a model through litellm: :class:`planning.model.ModelBackend` (``interpret``, ``synthesize``,
  ``refine``), calls through the shared client :func:`llm.complete`, cache key :func:`llm.call_key`;
- scores of the planning study and the simulated reviewer: :mod:`planning.evaluate`.

Modules are imported on use (litellm only when a model is called).
"""

from planning.errors import PlanningError

__all__ = ["PlanningError"]
