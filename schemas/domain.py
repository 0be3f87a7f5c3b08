"""The planning domain: predicates P, C, R; actions A (STRIPS); skills S."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from schemas.base import Frozen
from schemas.world import Fact

ObjectKind = Literal["part", "tool", "fixed", "robot"]
"""Kinds of scene objects. ``robot`` is the arm that mounts tools (``hold(panda, gripper)``)."""

OBJECT_KINDS: tuple[ObjectKind, ...] = ("part", "tool", "fixed", "robot")

PredicateCategory = Literal["unary", "constraint", "relation"]
"""P (object properties), C (static constraints from the scene), R (relations)."""


class Parameter(Frozen):
    """A typed parameter: its name and the object kinds it accepts."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    kinds: tuple[ObjectKind, ...] = Field(min_length=1)


class PredicateDef(Frozen):
    """A predicate of the domain with typed parameters."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    category: PredicateCategory
    params: tuple[Parameter, ...] = ()
    description: str = ""

    @property
    def arity(self) -> int:
        return len(self.params)


class ActionDef(Frozen):
    """A STRIPS action model: typed parameters, preconditions, add and delete effects.

    Atoms are written with parameter names (or object ids for constants) as arguments.
    """

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    params: tuple[Parameter, ...] = ()
    preconditions: tuple[Fact, ...] = ()
    add: tuple[Fact, ...] = ()
    delete: tuple[Fact, ...] = ()
    description: str = ""

    def param(self, name: str) -> Parameter:
        """The parameter called ``name``; KeyError lists the valid names."""
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"action {self.name!r} has no parameter {name!r}; it has {[p.name for p in self.params]}")

    def ground(self, binding: dict[str, str]) -> tuple[tuple[Fact, ...], tuple[Fact, ...], tuple[Fact, ...]]:
        """(preconditions, add, delete) with parameters replaced by the bound object ids."""

        def sub(atoms: tuple[Fact, ...]) -> tuple[Fact, ...]:
            return tuple(Fact(predicate=a.predicate, args=tuple(binding.get(x, x) for x in a.args)) for a in atoms)

        return sub(self.preconditions), sub(self.add), sub(self.delete)


class SkillDef(Frozen):
    """A skill of a subtask ``(skill, part, target)``: the action that performs it and the
    relation ``relation(part, target)`` it achieves."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    action: str
    relation: str
    part_param: str = "part"
    target_param: str = "target"


class Domain(Frozen):
    """P, C, R, A and S of one task family, e.g. the gearset."""

    name: str
    version: str = "1"
    predicates: tuple[PredicateDef, ...]
    actions: tuple[ActionDef, ...]
    skills: tuple[SkillDef, ...]

    @model_validator(mode="after")
    def _unique_names(self) -> Domain:
        for label, names in (
            ("predicate", [p.name for p in self.predicates]),
            ("action", [a.name for a in self.actions]),
            ("skill", [s.name for s in self.skills]),
        ):
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"duplicate {label} names: {dup}")
        return self

    def predicate(self, name: str) -> PredicateDef:
        """The predicate called ``name``; KeyError lists the valid ones."""
        for p in self.predicates:
            if p.name == name:
                return p
        raise KeyError(f"unknown predicate {name!r}; valid: {sorted(p.name for p in self.predicates)}")

    def action(self, name: str) -> ActionDef:
        """The action called ``name``; KeyError lists the valid ones."""
        for a in self.actions:
            if a.name == name:
                return a
        raise KeyError(f"unknown action {name!r}; valid: {sorted(a.name for a in self.actions)}")

    def skill(self, name: str) -> SkillDef:
        """The skill called ``name``; KeyError lists the valid ones."""
        for s in self.skills:
            if s.name == name:
                return s
        raise KeyError(f"unknown skill {name!r}; valid: {sorted(s.name for s in self.skills)}")

    def names(self, category: PredicateCategory) -> tuple[str, ...]:
        """Names of the predicates of one category, in spec order."""
        return tuple(p.name for p in self.predicates if p.category == category)
