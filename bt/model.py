"""Ground action models: the domain's STRIPS preconditions and effects for one ``Action`` leaf.

The symbolic world, the checks and the synthesizer all read the domain through these helpers,
so there is one interpretation of the action models.
"""

from __future__ import annotations

from dataclasses import dataclass

from bt.errors import BTError
from schemas import Action, Domain, Fact, Subtask
from schemas.domain import ActionDef


@dataclass(frozen=True, slots=True)
class GroundAction:
    """An action with its parameters bound: preconditions, add and delete effects."""

    action: Action
    preconditions: tuple[Fact, ...]
    add: tuple[Fact, ...]
    delete: tuple[Fact, ...]


def action_def(domain: Domain, name: str) -> ActionDef:
    """The domain action ``name``; :class:`BTError` names the valid ones."""
    try:
        return domain.action(name)
    except KeyError as exc:
        raise BTError(str(exc.args[0])) from None


def ground(action: Action, domain: Domain) -> GroundAction:
    """Bind the action's arguments to its domain parameters (in declaration order)."""
    definition = action_def(domain, action.action)
    if len(action.args) != len(definition.params):
        names = [p.name for p in definition.params]
        raise BTError(
            f"{label(action)} has {len(action.args)} arguments; {definition.name} takes "
            f"{len(definition.params)} ({', '.join(names)})"
        )
    binding = {p.name: a for p, a in zip(definition.params, action.args, strict=True)}
    pre, add, delete = definition.ground(binding)
    return GroundAction(action=action, preconditions=pre, add=add, delete=delete)


def goal_of(subtask: Subtask, domain: Domain) -> Fact:
    """The relation a subtask achieves, e.g. ``is_inserted_to(gear1, shaft1)`` for ``insert gear1 shaft1``."""
    try:
        skill = domain.skill(subtask.skill)
    except KeyError as exc:
        raise BTError(str(exc.args[0])) from None
    return Fact(predicate=skill.relation, args=(subtask.part, subtask.target))


def static_predicates(domain: Domain) -> frozenset[str]:
    """Names of the constraint predicates (C): they come from the scene and never change."""
    return frozenset(domain.names("constraint"))


def label(item: Action | Fact) -> str:
    """``name(a, b)`` for an action or a fact."""
    if isinstance(item, Action):
        return f"{item.action}({', '.join(item.args)})"
    return str(item)
