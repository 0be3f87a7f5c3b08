"""The planning domain: predicates P, C, R; actions A (STRIPS); skills S."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from schemas.base import Frozen, Language
from schemas.task import Subtask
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

    Atoms are written with parameter names or, for constants, object ids of the scene as arguments
    (``is_inserted_to(pendulum, round_peg)`` in a precondition of an action only that assembly has); the
    domain check accepts any identifier that is not a parameter, and the scene check (which knows the objects)
    refuses one that is no object id of the scene or is of a kind the predicate does not take there.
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
    verbs: dict[Language, tuple[str, ...]] = Field(
        default_factory=dict, description="words that ask for this skill, per language (insert: slide, stecken, 插)"
    )
    says: dict[Language, str] = Field(
        default_factory=dict,
        description="how a reviewer words one such subtask, e.g. insert the {part} onto the {target}",
    )

    @model_validator(mode="after")
    def _says_names_both(self) -> SkillDef:
        for language, text in self.says.items():
            missing = [slot for slot in ("{part}", "{target}") if slot not in text]
            if missing:
                raise ValueError(f"skill {self.name!r}: says[{language}] {text!r} lacks {', '.join(missing)}")
        return self


class SubtaskPattern(Frozen):
    """Which subtasks ``(skill, part, target)`` a requirement guards: each field that is given must equal the
    subtask's, a field left out matches any (``{part: front_plate}``: every subtask that moves the front plate)."""

    skill: str | None = None
    part: str | None = None
    target: str | None = None

    @model_validator(mode="after")
    def _names_something(self) -> SubtaskPattern:
        if self.skill is None and self.part is None and self.target is None:
            raise ValueError("a precedence subtask names at least one of skill, part, target")
        return self

    def matches(self, subtask: Subtask) -> bool:
        """Whether ``subtask`` is one of the subtasks this pattern names."""
        return all(
            want is None or want == got
            for want, got in ((self.skill, subtask.skill), (self.part, subtask.part), (self.target, subtask.target))
        )

    def __str__(self) -> str:
        named = ", ".join(
            f"{k}: {v}" for k, v in (("skill", self.skill), ("part", self.part), ("target", self.target)) if v
        )
        return "{" + named + "}"


class Requirement(Frozen):
    """One precedence: the facts that must hold before a matching subtask may start its skill's action.

    In the domain YAML (``precedence:``, numbered from 0 in diagnostics)::

        precedence:
          - subtask: {part: front_plate}                   # skill/part/target; left out = any
            requires: ["is_inserted_to(pendulum, round_peg)"]
            description: the front plate closes the pendulum in

    ``requires`` are ground facts over domain predicates and scene object ids (the scene check refuses unknown
    ids). A required relation that a skill achieves orders the subtasks: the step achieving it comes first
    (:func:`planning.feasible.make_feasible` moves it), ``bt check`` (LCR) fails a subtree whose skill action
    starts while it does not hold, a synthesized subtree re-checks it as a condition, and the executor does not
    start the subtask while it is undone. Requirements that need each other in a circle are a spec error.
    """

    subtask: SubtaskPattern
    requires: tuple[Fact, ...] = Field(min_length=1)
    description: str = ""

    def __str__(self) -> str:
        return f"{self.subtask} requires {', '.join(map(str, self.requires))}"


class Domain(Frozen):
    """P, C, R, A and S of one task family, e.g. the gearset; ``precedence`` (optional) says which facts must
    hold before which subtasks (:class:`Requirement`)."""

    name: str
    version: str = "1"
    predicates: tuple[PredicateDef, ...]
    actions: tuple[ActionDef, ...]
    skills: tuple[SkillDef, ...]
    precedence: tuple[Requirement, ...] = ()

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

    def requirements(self, subtask: Subtask) -> tuple[tuple[int, Requirement], ...]:
        """The precedence requirements that guard ``subtask``, each with its index in ``precedence``."""
        return tuple((k, r) for k, r in enumerate(self.precedence) if r.subtask.matches(subtask))

    def names(self, category: PredicateCategory) -> tuple[str, ...]:
        """Names of the predicates of one category, in spec order."""
        return tuple(p.name for p in self.predicates if p.category == category)
