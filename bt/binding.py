"""Parameter binding for backchaining: which ground action achieves a goal atom from ω.

Parameters fixed by the goal atom come first; the rest are bound from the current ω through the
action's preconditions (``hold(panda, X)``: the mounted tool; ``hold(tool, X)``: what it holds;
``is_inserted_to(target, X)``: engage's shaft), then from the scene's static constraints
(``can_manipulate(tool, part)``), then from the objects of the right kind. Among several
candidates the sorted first wins, so synthesis is deterministic.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from bt.model import static_predicates
from schemas import Domain, Fact, Scene
from schemas.domain import ActionDef, Parameter

Binding = dict[str, str]


def unify(atom: Fact, goal: Fact, action: ActionDef, kinds: Mapping[str, str]) -> Binding | None:
    """Binding of the action's parameters that makes ``atom`` equal ``goal``, or None."""
    if atom.predicate != goal.predicate or len(atom.args) != len(goal.args):
        return None
    params = {p.name: p for p in action.params}
    binding: Binding = {}
    for name, value in zip(atom.args, goal.args, strict=True):
        param = params.get(name)
        if param is None:  # a constant
            if name != value:
                return None
            continue
        if kinds.get(value) not in param.kinds or binding.get(name, value) != value:
            return None
        binding[name] = value
    return binding


def complete(
    action: ActionDef, binding: Mapping[str, str], state: Iterable[Fact], domain: Domain, scene: Scene
) -> Binding:
    """Bind every remaining parameter of ``action`` (ω first, then constraints, then kinds)."""
    kinds = {o.id: o.kind for o in scene.objects}
    static = static_predicates(domain)
    facts = tuple(state)
    out: Binding = dict(binding)
    dynamic = tuple(f for f in facts if f.predicate not in static)
    sources: tuple[tuple[Fact, ...], ...] = (dynamic, tuple(scene.constraints))
    pending = [p for p in action.params if p.name not in out]
    while pending:
        for source in sources:
            bound = _bind_from(action, pending, out, source, kinds)
            if bound:
                break
        else:
            bound = _bind_related(pending, out, scene.constraints, kinds) or _bind_kind(pending, out, scene)
        pending = [p for p in pending if p.name not in out]
    return out


def _bind_from(
    action: ActionDef, pending: list[Parameter], out: Binding, facts: tuple[Fact, ...], kinds: Mapping[str, str]
) -> bool:
    """Bind parameters through preconditions whose other arguments are bound and that match facts."""
    progress = False
    names = {p.name for p in action.params}
    for param in pending:
        # each precondition that mentions the parameter (others bound) proposes values; a value
        # every proposing precondition agrees on wins, else the first proposing precondition's
        proposals: list[set[str]] = []
        for atom in action.preconditions:
            if param.name not in atom.args:
                continue
            if any(a in names and a not in out for a in atom.args if a != param.name):
                continue
            values = {v for f in facts if (v := _match(atom, f, param.name, out)) is not None}
            values = {v for v in values if kinds.get(v) in param.kinds}
            if values:
                proposals.append(values)
        if proposals:
            agreed = set.intersection(*proposals) or proposals[0]
            out[param.name] = sorted(agreed)[0]
            progress = True
    return progress


def _match(atom: Fact, fact: Fact, name: str, out: Mapping[str, str]) -> str | None:
    if fact.predicate != atom.predicate or len(fact.args) != len(atom.args):
        return None
    value: str | None = None
    for a, f in zip(atom.args, fact.args, strict=True):
        if a == name:
            if value is not None and value != f:
                return None
            value = f
        elif out.get(a, a) != f:
            return None
    return value


def _bind_related(
    pending: list[Parameter], out: Binding, constraints: Iterable[Fact], kinds: Mapping[str, str]
) -> bool:
    """Bind one parameter to an object a static constraint relates to an already bound object."""
    bound = set(out.values())
    for param in pending:
        candidates = {
            arg
            for c in constraints
            if bound & set(c.args)
            for arg in c.args
            if arg not in bound and kinds.get(arg) in param.kinds
        }
        if candidates:
            out[param.name] = sorted(candidates)[0]
            return True
    return False


def _bind_kind(pending: list[Parameter], out: Binding, scene: Scene) -> bool:
    """Bind one parameter to the first object of its kinds (the robot for a robot parameter)."""
    param = pending[0]
    if "robot" in param.kinds:
        out[param.name] = scene.robot
        return True
    candidates = sorted(o.id for o in scene.objects if o.kind in param.kinds)
    if not candidates:
        from bt.errors import BTError

        raise BTError(f"no object of kinds {list(param.kinds)} in scene {scene.name!r} for parameter {param.name!r}")
    out[param.name] = candidates[0]
    return True
