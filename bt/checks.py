"""SVR and LCR of subtrees and plans, with diagnostics (node path, rule, message).

- SVR (:func:`check_svr`, in :mod:`bt.svr`): the tree validates against the schema; every action
  sits in an action unit; only domain actions and predicates with the right arity; only scene
  objects of the right kind.
- LCR (:func:`check_lcr`): from ω_i the virtual tick reaches the subtask's goal relation; every
  action's domain preconditions hold when it starts; no earlier relation r_0 … r_{i-1} is destroyed; the
  subtask's skill action starts only when the domain's precedence requirements for it hold (rule ``precedence``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from pydantic import ValidationError

from bt.diagnostics import Diagnostic, LogicCheck, PlanCheck, StageCheck
from bt.errors import BTError
from bt.model import goal_of, ground, label
from bt.svr import check_svr, parse_tree, schema_diagnostics
from bt.virtual_tick import TraceEvent, virtual_tick
from bt.world import Outcome
from schemas import Action, BTNode, BTPlan, Domain, Fact, Requirement, Scene, Subtask, WorldState
from schemas.bt import too_big, too_deep

__all__ = ["Diagnostic", "LogicCheck", "PlanCheck", "StageCheck", "check_lcr", "check_plan", "check_svr"]


def check_lcr(
    tree: BTNode | Mapping[str, Any] | str,
    state: WorldState,
    domain: Domain,
    scene: Scene,
    goal: Subtask | Fact,
    earlier: Sequence[Fact] = (),
    *,
    root: str = "root",
    max_ticks: int = 500,
    ticks_per_action: int = 1,
) -> LogicCheck:
    """LCR of one subtree from ω = ``state``: ticks it in the symbolic world and reports problems.

    ``goal`` is the subtask (its skill's relation is the goal) or the goal relation itself;
    ``earlier`` are r_0 … r_{i-1}, which must hold in ω and must never be deleted.
    ``ticks_per_action`` > 1 makes actions run over several ticks (exercises pre-emption).
    When ``goal`` is a subtask, every action that achieves its relation must start while the domain's
    precedence requirements for the subtask (:meth:`schemas.Domain.requirements`) hold.
    """
    parsed = parse_tree(tree, root)
    if isinstance(parsed, tuple):
        raise BTError(f"cannot check logic of a tree that does not validate: {'; '.join(map(str, parsed))}")
    target = goal_of(goal, domain) if isinstance(goal, Subtask) else goal
    requirements = domain.requirements(goal) if isinstance(goal, Subtask) else ()
    watch = tuple(dict.fromkeys(f for _, r in requirements for f in r.requires))
    status, after, trace = virtual_tick(
        parsed, state, domain, scene, max_ticks, ticks_per_action=ticks_per_action, root=root, goals=0, watch=watch
    )
    out: list[Diagnostic] = []
    if isinstance(goal, Subtask):
        out += _precedence(goal, target, trace.events, requirements, domain)
    for event in trace.events:
        if event.event == "start" and event.unmet:
            out.append(
                Diagnostic(
                    path=event.path,
                    rule="precondition_unmet",
                    message=f"{label(event.action)} starts while {', '.join(event.unmet)} "
                    f"{'does' if len(event.unmet) == 1 else 'do'} not hold (tick {event.tick})",
                )
            )
    for relation in earlier:
        if not state.holds(relation):
            out.append(
                Diagnostic(
                    path=root, rule="relation_missing", message=f"earlier relation {relation} does not hold in ω"
                )
            )
            continue
        culprits = [e for e in trace.events if e.event == "success" and str(relation) in e.deleted]
        for event in culprits:
            out.append(
                Diagnostic(
                    path=event.path,
                    rule="relation_destroyed",
                    message=f"{label(event.action)} deletes the earlier relation {relation} (tick {event.tick})",
                )
            )
        if not culprits and not after.holds(relation):
            out.append(Diagnostic(path=root, rule="relation_destroyed", message=f"earlier relation {relation} is lost"))
    if status is Outcome.RUNNING:
        out.append(
            Diagnostic(
                path=root, rule="tick_bound", message=f"still running after {max_ticks} ticks; {target} not reached"
            )
        )
    elif status is Outcome.FAILURE:
        failed = trace.failed
        where = failed.path if failed else root
        why = f": {failed.reason}" if failed and failed.reason else ""
        out.append(
            Diagnostic(path=where, rule="goal_not_reached", message=f"the tree fails before {target} holds{why}")
        )
    elif not after.holds(target):
        out.append(
            Diagnostic(path=root, rule="goal_not_reached", message=f"the tree succeeds but {target} does not hold")
        )
    return LogicCheck(diagnostics=tuple(out), status=status, state=after, trace=trace)


def _precedence(
    subtask: Subtask,
    goal: Fact,
    events: Sequence[TraceEvent],
    requirements: Sequence[tuple[int, Requirement]],
    domain: Domain,
) -> list[Diagnostic]:
    """A diagnostic for each start of an action achieving ``goal`` while a requirement of ``subtask`` is absent."""
    out: list[Diagnostic] = []
    for event in events:
        if event.event != "start" or not event.absent or not _achieves(event.action, goal, domain):
            continue
        for k, req in requirements:
            missing = [str(f) for f in req.requires if str(f) in event.absent]
            if missing:
                why = f" ({req.description})" if req.description else ""
                out.append(
                    Diagnostic(
                        path=event.path,
                        rule="precedence",
                        message=f"{subtask}: {label(event.action)} starts before {', '.join(missing)} "
                        f"{'holds' if len(missing) == 1 else 'hold'} (tick {event.tick}); required by precedence "
                        f"#{k}: {req}{why}",
                    )
                )
    return out


def _achieves(action: Action, goal: Fact, domain: Domain) -> bool:
    try:
        return goal in ground(action, domain).add
    except BTError:
        return False


def check_plan(
    plan: BTPlan | Mapping[str, Any] | str, domain: Domain, scene: Scene, *, max_ticks: int = 500
) -> PlanCheck:
    """SVR and LCR of every subtree b_i of Π, chaining ω_i through the virtual tick."""
    deep = (too_big(len(plan.encode("utf-8"))) or too_deep(plan)) if isinstance(plan, str) else None
    if deep:
        return PlanCheck(plan=(Diagnostic(path="plan", rule="schema", message=f"the plan {deep}"),))
    if not isinstance(plan, BTPlan):
        try:
            plan = BTPlan.model_validate_json(plan) if isinstance(plan, str) else BTPlan.model_validate(plan)
        except ValidationError as exc:
            return PlanCheck(plan=schema_diagnostics(exc, "plan"))
    notes: list[Diagnostic] = []
    subtasks = plan.task.subtasks
    if len(plan.subtrees) != len(subtasks):
        notes.append(
            Diagnostic(
                path="plan",
                rule="schema",
                message=f"{len(plan.subtrees)} subtrees for {len(subtasks)} subtasks; there must be one per subtask",
            )
        )
    if plan.states and len(plan.states) != len(plan.subtrees) + 1:
        notes.append(
            Diagnostic(
                path="plan",
                rule="schema",
                message=f"{len(plan.states)} states for {len(plan.subtrees)} subtrees; expected ω_0 … ω_N+1",
            )
        )
    for field, given, expected in (("domain", plan.domain, domain.name), ("scene", plan.scene, scene.name)):
        if given != expected:
            notes.append(
                Diagnostic(
                    path="plan", rule="schema", message=f"plan is for {field} {given!r}, checked on {expected!r}"
                )
            )
    state = plan.states[0] if plan.states else scene.initial_state
    stages: list[StageCheck] = []
    goals: list[Fact] = []
    for i, tree in enumerate(plan.subtrees):
        root = f"b{i}"
        subtask = subtasks[i] if i < len(subtasks) else None
        svr = list(check_svr(tree, domain, scene, root=root))
        lcr: tuple[Diagnostic, ...] = ()
        goal: Fact | None = None
        if subtask is not None:
            try:
                goal = goal_of(subtask, domain)
            except BTError as exc:
                svr.append(Diagnostic(path=root, rule="unknown_skill", message=str(exc)))
        if goal is not None:
            assert subtask is not None
            result = check_lcr(tree, state, domain, scene, subtask, goals, root=root, max_ticks=max_ticks)
            lcr = result.diagnostics
            recorded = plan.states[i + 1] if i + 1 < len(plan.states) else None
            if result.ok and recorded is not None and recorded != result.state:
                diff = sorted(set(map(str, recorded.facts)) ^ set(map(str, result.state.facts)))
                lcr = (Diagnostic(path=root, rule="state_mismatch", message=f"recorded ω_{i + 1} differs in {diff}"),)
            state = result.state if result.ok or recorded is None else recorded
            goals.append(goal)
        stages.append(StageCheck(index=i, subtask=subtask, svr=tuple(svr), lcr=lcr))
    return PlanCheck(stages=tuple(stages), plan=tuple(notes))
