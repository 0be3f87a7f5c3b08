"""Machine-readable check results: a model can be handed these as feedback."""

from __future__ import annotations

import json
from collections.abc import Iterable

from pydantic import computed_field

from bt.virtual_tick import Trace
from bt.world import Outcome
from schemas import Subtask, WorldState
from schemas.base import Frozen


class Diagnostic(Frozen):
    """One problem: where (``b2/1/0``: stage, then child indices), which rule, and what is wrong."""

    path: str
    rule: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}: [{self.rule}] {self.message}"


class LogicCheck(Frozen):
    """LCR of one subtree: its diagnostics and what the virtual tick did."""

    diagnostics: tuple[Diagnostic, ...]
    status: Outcome
    state: WorldState
    trace: Trace

    @property
    def ok(self) -> bool:
        """True when there is nothing to report."""
        return not self.diagnostics


class StageCheck(Frozen):
    """SVR and LCR of one subtree b_i."""

    index: int
    subtask: Subtask | None
    svr: tuple[Diagnostic, ...] = ()
    lcr: tuple[Diagnostic, ...] = ()

    @computed_field  # type: ignore[prop-decorator]
    @property
    def svr_ok(self) -> bool:
        """Syntactically valid."""
        return not self.svr

    @computed_field  # type: ignore[prop-decorator]
    @property
    def lcr_ok(self) -> bool:
        """Logically coherent."""
        return not self.lcr


class PlanCheck(Frozen):
    """Checks of a whole plan Π: one StageCheck per subtree, plus plan-level diagnostics."""

    stages: tuple[StageCheck, ...] = ()
    plan: tuple[Diagnostic, ...] = ()

    @computed_field  # type: ignore[prop-decorator]
    @property
    def svr_rate(self) -> float:
        """Fraction of subtrees that are syntactically valid (0 for a plan that is not a plan)."""
        return sum(s.svr_ok for s in self.stages) / len(self.stages) if self.stages else 0.0

    @computed_field  # type: ignore[prop-decorator]
    @property
    def lcr_rate(self) -> float:
        """Fraction of subtrees that are logically coherent."""
        return sum(s.lcr_ok for s in self.stages) / len(self.stages) if self.stages else 0.0

    @computed_field  # type: ignore[prop-decorator]
    @property
    def ok(self) -> bool:
        """Everything checks clean."""
        return bool(self.stages) and not self.plan and all(s.svr_ok and s.lcr_ok for s in self.stages)

    @property
    def diagnostics(self) -> tuple[Diagnostic, ...]:
        """Every diagnostic, plan-level first."""
        return self.plan + tuple(d for s in self.stages for d in (*s.svr, *s.lcr))


def diagnostics_json(diagnostics: Iterable[Diagnostic]) -> str:
    """Diagnostics as a JSON array of ``{path, rule, message}`` (what a model is given as feedback)."""
    return json.dumps([d.model_dump() for d in diagnostics], ensure_ascii=False)
