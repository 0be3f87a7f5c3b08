"""Which node made a tick fail, and which earlier subgoal r_j that was (for rollback/replan)."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from bt.build import ActionLeaf, ConditionLeaf, ReactiveSelector, ReactiveSequence
from schemas import BTNode
from schemas.base import Frozen


class FailedNode(Frozen):
    """The leaf a FAILURE came from: its path, its schema node, and the stage j if it is a goal r_j."""

    path: str
    node: BTNode
    stage: int | None = None
    reason: str = ""


def failed_node(tree: py_trees.behaviour.Behaviour, goals: int | None = None) -> FailedNode | None:
    """After a FAILURE tick of a tree built by :func:`bt.build.build`, the node that failed.

    For an extended tree ``Sequence(r_0 … r_{i-1}, b_i)`` the first ``goals`` children are the
    goal conditions r_j (default: all children but the last); when one of them failed, ``stage``
    is j. A sequence fails at its first failing child; a selector fails when its last child does,
    so the walk follows those children down to a leaf. Returns None when the tree did not fail.
    """
    if tree.status != Status.FAILURE:
        return None
    top = tree
    if goals is None:
        goals = len(tree.children) - 1 if isinstance(tree, ReactiveSequence) else 0
    node = tree
    stage: int | None = None
    while isinstance(node, ReactiveSequence | ReactiveSelector):
        failing = [c for c in node.children if c.status == Status.FAILURE]
        if not failing:
            break
        child = failing[0] if isinstance(node, ReactiveSequence) else failing[-1]
        if node is top and isinstance(top, ReactiveSequence):
            index = top.children.index(child)
            stage = index if index < goals else None
        node = child
    if not isinstance(node, ConditionLeaf | ActionLeaf | ReactiveSequence | ReactiveSelector):
        return None
    reason = node.feedback_message if isinstance(node, ActionLeaf) else ""
    if isinstance(node, ConditionLeaf):
        reason = f"{node.name} does not hold"
    return FailedNode(path=node.path, node=node.node, stage=stage, reason=reason)
