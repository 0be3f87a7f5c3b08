"""Behaviour trees as a discriminated union; all composites are memory-less (reactive)."""

from __future__ import annotations

import re
from typing import Annotated, Literal

from pydantic import Field

from schemas.base import Frozen
from schemas.task import RejectedAnswer, TaskPlan
from schemas.world import Fact, WorldState


class Condition(Frozen):
    """Leaf that is SUCCESS when the ground predicate holds, else FAILURE."""

    kind: Literal["condition"] = "condition"
    predicate: str
    args: tuple[str, ...] = ()

    @property
    def fact(self) -> Fact:
        return Fact(predicate=self.predicate, args=self.args)


class Action(Frozen):
    """Leaf that starts, steps and halts a domain action with ground arguments."""

    kind: Literal["action"] = "action"
    action: str
    args: tuple[str, ...] = ()


class Sequence(Frozen):
    """Reactive sequence (BT.CPP ``ReactiveSequence``)."""

    kind: Literal["sequence"] = "sequence"
    name: str = ""
    children: tuple[BTNode, ...] = Field(min_length=1)


class Selector(Frozen):
    """Reactive fallback (BT.CPP ``ReactiveFallback``)."""

    kind: Literal["selector"] = "selector"
    name: str = ""
    children: tuple[BTNode, ...] = Field(min_length=1)


BTNode = Annotated[Condition | Action | Sequence | Selector, Field(discriminator="kind")]

Sequence.model_rebuild()
Selector.model_rebuild()


class BTPlan(Frozen):
    """Π = ⟨b_0 … b_N⟩ with the world states ω_0 … ω_{N+1} the virtual tick passed through."""

    task: TaskPlan
    subtrees: tuple[BTNode, ...]
    states: tuple[WorldState, ...] = Field(description="ω_0 … ω_{N+1}: before each stage and after the last")
    domain: str = "gearset"
    scene: str = "gearset"
    rejected: tuple[RejectedAnswer, ...] = Field(
        default=(), description="the model's subtree answers that failed their checks (synthesis by a model)"
    )


MAX_JSON_DEPTH = 100
"""How deeply a plan's JSON may nest: synthesized plans nest ~15 levels; far deeper text would exhaust the parser's
recursion (a hostile or broken file), so it is refused before parsing."""
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


def json_depth(text: str) -> int:
    """The deepest nesting of ``[``/``{`` in JSON text (brackets inside strings do not count), without parsing it."""
    depth = deepest = 0
    for ch in _STRING.sub("", text):
        if ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    return deepest


MAX_PLAN_BYTES = 8 * 2**20
"""How large a plan file may be: a synthesized 5-subtask plan is ~0.1 MB; a file far larger is broken or hostile
and is refused before it is read."""


def too_big(size: int) -> str | None:
    """Why a plan of ``size`` bytes must not be read (``is 12.0 MB; …``), or None when its size is fine."""
    if size <= MAX_PLAN_BYTES:
        return None
    return f"is {size / 1e6:.1f} MB; a plan file may be at most {MAX_PLAN_BYTES // 2**20} MiB"


def too_deep(text: str) -> str | None:
    """Why a plan's JSON text must not be parsed (``nests N levels deep; …``), or None when its depth is fine."""
    depth = json_depth(text)
    return f"nests {depth} levels deep; a plan may nest at most {MAX_JSON_DEPTH}" if depth > MAX_JSON_DEPTH else None
