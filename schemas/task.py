"""Subtasks τ = (skill, part, target), constraints c(o1, o2), task plans and assemblies."""

from __future__ import annotations

from pydantic import Field

from schemas.base import Frozen, Language


class Subtask(Frozen):
    """τ_i = (skill, part, target), e.g. ``(insert, gear1, shaft1)``."""

    skill: str
    part: str
    target: str

    def __str__(self) -> str:
        return f"{self.skill} {self.part} {self.target}"


class Constraint(Frozen):
    """c(o1, o2): a constraint predicate of the domain between two objects."""

    predicate: str
    o1: str
    o2: str

    def __str__(self) -> str:
        return f"{self.predicate}({self.o1}, {self.o2})"


class TaskPlan(Frozen):
    """Stage A's answer: the ordered subtasks and the constraints between objects."""

    subtasks: tuple[Subtask, ...] = Field(min_length=1)
    constraints: tuple[Constraint, ...] = ()
    language: Language | None = None
    source: str = Field(default="", description="which planner produced it (offline, model name …)")


class Assembly(Frozen):
    """A named list of steps on one scene (``specs/assemblies/*.yaml``)."""

    name: str
    scene: str
    steps: tuple[Subtask, ...] = Field(min_length=1)
    description: str = ""
