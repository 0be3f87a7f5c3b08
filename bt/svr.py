"""Syntactic validity (SVR) of a subtree against the schema, the domain and the scene."""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

from pydantic import TypeAdapter, ValidationError

from bt.diagnostics import Diagnostic
from bt.model import label
from schemas import Action, BTNode, Condition, Domain, Fact, Scene, Selector, Sequence
from schemas.domain import Parameter

_ADAPTER: TypeAdapter[BTNode] = TypeAdapter(BTNode)
_NODE_TYPES = (Condition, Action, Sequence, Selector)


def parse_tree(tree: BTNode | Mapping[str, Any] | str, root: str = "root") -> BTNode | tuple[Diagnostic, ...]:
    """The validated tree, or ``schema`` diagnostics when JSON/dict input does not validate."""
    if isinstance(tree, _NODE_TYPES):
        return tree
    try:
        return _ADAPTER.validate_json(tree) if isinstance(tree, str) else _ADAPTER.validate_python(tree)
    except ValidationError as exc:
        return schema_diagnostics(exc, root)


def schema_diagnostics(exc: ValidationError, root: str) -> tuple[Diagnostic, ...]:
    """One ``schema`` diagnostic per pydantic error, located by child indices."""
    out = []
    for err in exc.errors(include_url=False):
        loc = list(err["loc"])
        path = root
        for a, b in itertools.pairwise(loc):
            if a == "children" and isinstance(b, int):
                path += f"/{b}"
        field = ".".join(str(x) for x in loc[-2:]) if loc else ""
        out.append(Diagnostic(path=path, rule="schema", message=f"{field}: {err['msg']}" if field else err["msg"]))
    return tuple(out)


def check_svr(
    tree: BTNode | Mapping[str, Any] | str, domain: Domain, scene: Scene, *, root: str = "root"
) -> tuple[Diagnostic, ...]:
    """SVR diagnostics (empty when valid): schema, known actions/predicates, arity, object kinds,
    every action in an action unit ``Selector(target, Sequence(preconditions…, action))`` whose
    target is one of its effects and whose sequence carries every domain precondition."""
    parsed = parse_tree(tree, root)
    if isinstance(parsed, tuple):
        return parsed
    out: list[Diagnostic] = []
    _walk(parsed, root, (), domain, scene, out)
    return tuple(out)


Ancestors = tuple[tuple[BTNode, int], ...]
"""(ancestor, index of the child on the way down), nearest last."""


def _walk(node: BTNode, path: str, ancestors: Ancestors, domain: Domain, scene: Scene, out: list[Diagnostic]) -> None:
    if isinstance(node, Sequence | Selector):
        for i, child in enumerate(node.children):
            _walk(child, f"{path}/{i}", (*ancestors, (node, i)), domain, scene, out)
        return
    if isinstance(node, Condition):
        _check_condition(node, path, domain, scene, out)
        return
    _check_action(node, path, ancestors, domain, scene, out)


def _check_condition(node: Condition, path: str, domain: Domain, scene: Scene, out: list[Diagnostic]) -> None:
    try:
        pred = domain.predicate(node.predicate)
    except KeyError:
        valid = sorted(p.name for p in domain.predicates)
        out.append(Diagnostic(path=path, rule="unknown_predicate", message=f"{node.predicate!r}; valid: {valid}"))
        return
    if len(node.args) != pred.arity:
        out.append(_arity(path, label(node.fact), pred.name, pred.params))
        return
    _check_args(label(node.fact), node.args, pred.params, path, scene, out)


def _check_action(
    node: Action, path: str, ancestors: Ancestors, domain: Domain, scene: Scene, out: list[Diagnostic]
) -> None:
    try:
        definition = domain.action(node.action)
    except KeyError:
        valid = sorted(a.name for a in domain.actions)
        out.append(Diagnostic(path=path, rule="unknown_action", message=f"{node.action!r}; valid: {valid}"))
        _check_unit_shape(node, path, ancestors, out)
        return
    if len(node.args) != len(definition.params):
        out.append(_arity(path, label(node), definition.name, definition.params))
        _check_unit_shape(node, path, ancestors, out)
        return
    _check_args(label(node), node.args, definition.params, path, scene, out)
    unit = _check_unit_shape(node, path, ancestors, out)
    if unit is None:
        return
    target, pre_sequence = unit
    binding = {p.name: a for p, a in zip(definition.params, node.args, strict=True)}
    pre, add, _ = definition.ground(binding)
    if target.fact not in add:
        out.append(
            Diagnostic(
                path=path,
                rule="unit_target",
                message=f"the unit's target {target.fact} is not an effect of {label(node)}; "
                f"it adds {[str(f) for f in add]}",
            )
        )
    present = _guarded(pre_sequence)
    for fact in pre:
        if fact not in present:
            out.append(
                Diagnostic(
                    path=path,
                    rule="missing_precondition",
                    message=f"{label(node)} needs {fact}: add it to the unit's sequence as a condition "
                    f"or as the target of a nested action unit",
                )
            )


def _check_unit_shape(
    node: Action, path: str, ancestors: Ancestors, out: list[Diagnostic]
) -> tuple[Condition, Sequence] | None:
    """(target, sequence) of the action unit around ``node``, or None with an ``action_unit`` diagnostic."""
    problem = ""
    if len(ancestors) < 2:
        problem = "it has no enclosing Selector(target, Sequence(…, action))"
    else:
        (sel, sel_index), (seq, seq_index) = ancestors[-2], ancestors[-1]
        if not isinstance(seq, Sequence):
            problem = "its parent is not a Sequence"
        elif seq_index != len(seq.children) - 1:
            problem = f"it is child {seq_index} of its Sequence, not the last one"
        elif not isinstance(sel, Selector):
            problem = "its Sequence does not sit in a Selector"
        elif len(sel.children) != 2 or sel_index != 1:
            problem = f"its Selector has {len(sel.children)} children; an action unit is Selector(target, Sequence)"
        elif not isinstance(sel.children[0], Condition):
            problem = "the first child of its Selector is not a target Condition"
        else:
            return sel.children[0], seq
    out.append(Diagnostic(path=path, rule="action_unit", message=f"{label(node)} is not in an action unit: {problem}"))
    return None


def _guarded(sequence: Sequence) -> set[Fact]:
    """Facts a unit's sequence ensures before its action: conditions and nested units' targets."""
    facts: set[Fact] = set()
    for child in sequence.children[:-1]:
        if isinstance(child, Condition):
            facts.add(child.fact)
        elif isinstance(child, Selector) and isinstance(child.children[0], Condition):
            facts.add(child.children[0].fact)
    return facts


def _arity(path: str, text: str, name: str, params: tuple[Parameter, ...]) -> Diagnostic:
    names = ", ".join(p.name for p in params)
    return Diagnostic(path=path, rule="arity", message=f"{text}: {name} takes {len(params)} arguments ({names})")


def _check_args(
    text: str, args: tuple[str, ...], params: tuple[Parameter, ...], path: str, scene: Scene, out: list[Diagnostic]
) -> None:
    kinds = {o.id: o.kind for o in scene.objects}
    for arg, param in zip(args, params, strict=True):
        if arg not in kinds:
            out.append(
                Diagnostic(path=path, rule="unknown_object", message=f"{text}: {arg!r}; objects: {sorted(kinds)}")
            )
        elif kinds[arg] not in param.kinds:
            valid = sorted(o for o, k in kinds.items() if k in param.kinds)
            out.append(
                Diagnostic(
                    path=path,
                    rule="object_kind",
                    message=f"{text}: {arg!r} is a {kinds[arg]}; {param.name} takes {list(param.kinds)}, e.g. {valid}",
                )
            )
