"""Breakpoints and result overrides (Groot2's hooks), run inside the executor's own tick.

A hook sits before (``PRE``) or after (``POST``) a node's tick. A breakpoint announces itself on the PUB
socket and waits until Groot2 unlocks it (the executor's loop waits with it, so simulated time stands still;
the publisher's thread keeps answering); a replace hook returns its result at once. A result of SUCCESS or
FAILURE replaces the node's own (a running node is halted first); anything else lets the node tick.
Losing the heartbeat disables every hook, which also releases a waiting breakpoint, as in BT.CPP.

Hooks are installed by wrapping the hooked behaviour's ``tick`` on the instance, so unhooked nodes tick
at full speed. Unlike BT.CPP, a pre hook also runs when the node last completed: a py_trees memory-less
composite re-ticks its completed children instead of resetting them first.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

import py_trees
from py_trees.common import Status

from bt.groot2.protocol import Code, HookSpec, Mode, Position

Notify = Callable[[int], None]
"""Called with the node's uid when an enabled hook is reached (the ``N`` notice on the PUB socket)."""

_STATUS = {Code.SUCCESS: Status.SUCCESS, Code.FAILURE: Status.FAILURE}


@dataclass(slots=True)
class _Slot:
    """A hook's mutable state (guarded by :attr:`Hooks.lock`)."""

    spec: HookSpec
    ready: bool = False
    waiting: int = 0
    """executor threads waiting at this breakpoint now"""


class Hooks:
    """The hooks of one publisher, keyed by (position, uid); thread-safe."""

    def __init__(self) -> None:
        self.lock = threading.Condition()
        self._slots: dict[tuple[Position, int], _Slot] = {}

    def insert(self, spec: HookSpec) -> None:
        """Add a hook, or update the one at its place (a breakpoint turned into a replace hook is released)."""
        with self.lock:
            slot = self._slots.get((spec.position, spec.uid))
            if slot is None:
                self._slots[(spec.position, spec.uid)] = _Slot(spec)
                return
            was_breakpoint = slot.spec.mode is Mode.BREAKPOINT
            slot.spec = spec
            if was_breakpoint and spec.mode is Mode.REPLACE:
                slot.ready = True
                self.lock.notify_all()

    def remove(self, position: Position, uid: int) -> bool:
        """Remove a hook (releasing it if it waits); False when there is none there."""
        with self.lock:
            slot = self._slots.pop((position, uid), None)
            if slot is None:
                return False
            slot.spec = replace(slot.spec, enabled=False)
            self.lock.notify_all()
            return True

    def remove_all(self) -> None:
        """Remove every hook, releasing waiting breakpoints (Groot2 sends ``A`` before it disconnects)."""
        with self.lock:
            for slot in self._slots.values():
                slot.spec = replace(slot.spec, enabled=False)
            self._slots.clear()
            self.lock.notify_all()

    def enable_all(self, enabled: bool) -> None:
        """Enable or disable every hook; disabling releases waiting breakpoints."""
        with self.lock:
            for slot in self._slots.values():
                slot.spec = replace(slot.spec, enabled=enabled)
            self.lock.notify_all()

    def unlock(self, position: Position, uid: int, desired: Code, remove: bool) -> bool:
        """Release a breakpoint with a result (SUCCESS/FAILURE replace the node's; else it ticks)."""
        with self.lock:
            slot = self._slots.get((position, uid))
            if slot is None:
                return False
            slot.spec = replace(slot.spec, desired_status=desired, once=slot.spec.once or remove)
            if slot.spec.mode is Mode.BREAKPOINT:
                slot.ready = True
                self.lock.notify_all()
            return True

    def dump(self) -> list[HookSpec]:
        """Every hook, pre hooks first."""
        with self.lock:
            return [slot.spec for _, slot in sorted(self._slots.items(), key=lambda kv: kv[0])]

    def uids(self) -> set[int]:
        """The nodes that have a hook."""
        with self.lock:
            return {uid for _, uid in self._slots}

    def remap(self, uids: dict[int, int]) -> None:
        """A new tree: hooks follow their nodes (old uid → new uid); hooks on vanished nodes are removed."""
        with self.lock:
            old, self._slots = self._slots, {}
            for (position, uid), slot in old.items():
                if uid in uids:
                    slot.spec = replace(slot.spec, uid=uids[uid])
                    self._slots[(position, uids[uid])] = slot
                else:
                    slot.spec = replace(slot.spec, enabled=False)
            self.lock.notify_all()

    def reached(self, position: Position, uid: int, notify: Notify) -> Code | None:
        """Run the hook at (position, uid) if there is an enabled one; returns its result, or None for none.

        Blocks while it is a breakpoint that nobody unlocked (called on the executor's thread).
        """
        with self.lock:
            slot = self._slots.get((position, uid))
            if slot is None or not slot.spec.enabled:
                return None
        notify(uid)
        with self.lock:
            if slot.spec.mode is Mode.BREAKPOINT:
                slot.waiting += 1
                self.lock.wait_for(lambda: slot.ready or not slot.spec.enabled)
                slot.waiting -= 1
                slot.ready = False
            if not slot.spec.enabled:
                return None
            result = slot.spec.desired_status
            if slot.spec.once:
                slot.spec = replace(slot.spec, enabled=False)
                if self._slots.get((position, uid)) is slot:
                    del self._slots[(position, uid)]
            return result

    def waiting(self) -> list[int]:
        """The uids whose breakpoints wait to be unlocked now."""
        with self.lock:
            return sorted(uid for (_, uid), s in self._slots.items() if s.waiting)


def install(behaviour: py_trees.behaviour.Behaviour, uids: tuple[int, ...], hooks: Hooks, notify: Notify) -> None:
    """Wrap ``behaviour.tick`` so the hooks of ``uids`` (a SubTree's uid and its root's) run around it.

    Idempotent; the wrapper costs nothing but a dictionary look-up while the node has no hook.
    """
    if getattr(behaviour, "_groot2_uids", None) == uids:
        return
    original = type(behaviour).tick.__get__(behaviour)

    def tick() -> Iterator[py_trees.behaviour.Behaviour]:
        for uid in uids:
            result = hooks.reached(Position.PRE, uid, notify)
            if result in _STATUS:
                _substitute(behaviour, _STATUS[result])
                yield behaviour
                return
        for node in original():
            if node is behaviour:  # a node yields itself last, once its status is final: the post hooks' turn
                for uid in reversed(uids):
                    result = hooks.reached(Position.POST, uid, notify)
                    if result in _STATUS:
                        _substitute(behaviour, _STATUS[result])
            yield node

    behaviour._groot2_uids = uids  # type: ignore[attr-defined]
    behaviour.tick = tick  # type: ignore[method-assign]


def _substitute(behaviour: py_trees.behaviour.Behaviour, status: Status) -> None:
    """Give ``behaviour`` a result without its tick; a running node (and its action) is halted first."""
    if behaviour.status == Status.RUNNING:
        behaviour.stop(Status.INVALID)
    behaviour.status = status
