"""Schema BT → py_trees tree. Composites are memory-less; leaves talk to a World and never block.

Every behaviour built here carries ``node`` (its schema node) and ``path`` (``root/1/0`` …), so a
failure can be traced back to the schema tree and reported to a person or a model.
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Status

from bt.model import label
from bt.world import Outcome, World
from schemas import Action, BTNode, Condition, Selector, Sequence

Listener = Callable[[str, str, Action, str], None]
"""Called by action leaves as ``listener(event, path, action, reason)``; event is one of
``start``, ``success``, ``failure``, ``halt``."""

_STATUS = {Outcome.RUNNING: Status.RUNNING, Outcome.SUCCESS: Status.SUCCESS, Outcome.FAILURE: Status.FAILURE}


class ConditionLeaf(py_trees.behaviour.Behaviour):
    """SUCCESS when the ground predicate holds in the world, else FAILURE."""

    def __init__(self, node: Condition, world: World, path: str) -> None:
        super().__init__(name=label(node.fact))
        self.node = node
        self.path = path
        self._fact = node.fact
        self._world = world

    def update(self) -> Status:
        """Evaluate the predicate (never blocks)."""
        return Status.SUCCESS if self._world.evaluate(self._fact) else Status.FAILURE


class ActionLeaf(py_trees.behaviour.Behaviour):
    """``initialise`` starts the action, ``update`` steps it, ``terminate(INVALID)`` halts it."""

    def __init__(self, node: Action, world: World, path: str, listener: Listener | None = None) -> None:
        super().__init__(name=label(node))
        self.node = node
        self.path = path
        self._world = world
        self._listener = listener

    def initialise(self) -> None:
        """Start the action in the world."""
        self.feedback_message = ""
        self._world.start(self.node)
        if self._listener is not None:
            self._listener("start", self.path, self.node, "")

    def update(self) -> Status:
        """Step the action once and report its status."""
        result = self._world.step(self.node)
        if result.outcome is not Outcome.RUNNING:
            self.feedback_message = result.reason
            if self._listener is not None:
                self._listener(result.outcome.value, self.path, self.node, result.reason)
        return _STATUS[result.outcome]

    def terminate(self, new_status: Status) -> None:
        """Halt the action when a running leaf is pre-empted (``new_status`` is INVALID)."""
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self._world.halt(self.node)
            if self._listener is not None:
                self._listener("halt", self.path, self.node, "pre-empted")


class ReactiveSequence(py_trees.composites.Sequence):
    """A memory-less sequence built from a schema :class:`~schemas.bt.Sequence`."""

    def __init__(self, node: Sequence, path: str, children: list[py_trees.behaviour.Behaviour]) -> None:
        super().__init__(name=node.name or "Sequence", memory=False, children=children)
        self.node = node
        self.path = path


class ReactiveSelector(py_trees.composites.Selector):
    """A memory-less selector (fallback) built from a schema :class:`~schemas.bt.Selector`."""

    def __init__(self, node: Selector, path: str, children: list[py_trees.behaviour.Behaviour]) -> None:
        super().__init__(name=node.name or "Selector", memory=False, children=children)
        self.node = node
        self.path = path


Built = ConditionLeaf | ActionLeaf | ReactiveSequence | ReactiveSelector


def build(node: BTNode, world: World, *, root: str = "root", listener: Listener | None = None) -> Built:
    """The py_trees tree of ``node`` acting on ``world``; ``root`` is the path of the top node."""
    if isinstance(node, Condition):
        return ConditionLeaf(node, world, root)
    if isinstance(node, Action):
        return ActionLeaf(node, world, root, listener)
    children: list[py_trees.behaviour.Behaviour] = [
        build(child, world, root=f"{root}/{i}", listener=listener) for i, child in enumerate(node.children)
    ]
    if isinstance(node, Sequence):
        return ReactiveSequence(node, root, children)
    return ReactiveSelector(node, root, children)


def halt_tree(tree: py_trees.behaviour.Behaviour) -> None:
    """Stop the whole tree: every running action is halted (e.g. when the executor abandons a stage)."""
    tree.stop(Status.INVALID)
