"""A Groot2 publisher for our py_trees trees: what BT.CPP's ``Groot2Publisher`` serves, from Python.

A ZeroMQ REP socket on port P answers Groot2's requests on a background thread; a PUB socket on P+1
announces reached breakpoints. Both bind 127.0.0.1 unless another address is given (BT.CPP binds every
interface). The executor calls :meth:`Groot2Publisher.stage` with every tree it builds (each stage, rollback
or replan: a new tree, a new UUID, as when BT.CPP rebuilds a tree) and :meth:`Groot2Publisher.ticked` after
every tick; hooks run inside the tick, on the executor's thread.

The main tree's blackboard shows what the robot believes next to the tree: ``world`` (ω^t, one fact per
entry), ``stage``, ``subtask``, ``running`` (the running action) and ``parameters`` (its ports and arguments).
"""

from __future__ import annotations

import contextlib
import json
import operator
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import msgpack
import py_trees
import zmq
from py_trees.common import Status

from bt.btcpp import tree_id
from bt.groot2.hooks import Hooks, install
from bt.groot2.protocol import (
    IDLE_FROM,
    MAX_TRANSITIONS,
    STATUS_RECORD,
    Code,
    Groot2Error,
    Header,
    Request,
    Transition,
    decode_header,
    encode_transitions,
    hook_from_json,
    new_tree_uuid,
    node_uid,
    parse_json,
    position_of,
    reply_header,
)
from bt.groot2.uids import Numbered, Published, number, publish
from bt.model import label
from schemas import Action, BTPlan, Domain, WorldState

DEFAULT_PORT = 1667
HEARTBEAT_S = 5.0
"""Hooks are disabled when no request came for this long (BT.CPP's default)."""
BLACKBOARD_PERIOD_S = 0.1
"""ω^t is copied into the blackboard at most this often (and whenever a breakpoint is reached)."""
_POLL_MS = 100
_STATUS_OF = operator.attrgetter("status")
_CODE: dict[Status, int] = {Status.RUNNING: Code.RUNNING, Status.SUCCESS: Code.SUCCESS, Status.FAILURE: Code.FAILURE}


@dataclass(slots=True)
class _Served:
    """The tree being served, swapped whole when the executor builds a new one. Its XML is made on the server's
    thread when Groot2 first asks (exporting takes milliseconds; numbering the nodes takes microseconds)."""

    tree: py_trees.behaviour.Behaviour
    subtree_id: str | None
    domain: Domain | None
    numbered: Numbered
    uuid: bytes
    by_uid: dict[int, py_trees.behaviour.Behaviour]
    blackboards: dict[str, dict[str, Any]]
    published: Published | None = None

    def xml(self) -> str:
        """The ``T`` reply's XML (made once)."""
        if self.published is None:
            published = publish(self.tree, self.domain, self.subtree_id)
            if published.nodes != self.numbered.nodes:  # the XML's uids must be the ones S, t and hooks use
                raise Groot2Error(f"the export of {self.tree.name!r} numbers its nodes differently from the tree")
            self.published = published
        return self.published.xml


class Groot2Publisher:
    """Serve the ticking tree to Groot2 on ``address``:``port`` (REP) and ``port + 1`` (PUB).

    Use as a context manager (or call :meth:`close`); pass it to the executor as its observer.
    """

    def __init__(
        self,
        port: int = DEFAULT_PORT,
        address: str = "127.0.0.1",
        *,
        domain: Domain | None = None,
        heartbeat_s: float = HEARTBEAT_S,
    ) -> None:
        if not 1 <= port <= 65534:
            raise Groot2Error(f"port must be in 1..65534 (the PUB socket takes port + 1), got {port}")
        self.port = port
        self.address = address
        self.domain = domain
        self.heartbeat_s = heartbeat_s
        self.hooks = Hooks()
        self._lock = threading.Lock()
        self._served: _Served | None = None
        self._status = bytearray()
        self._watch: list[tuple[py_trees.behaviour.Behaviour, int, int]] = []
        self._behaviours: list[py_trees.behaviour.Behaviour] = []
        self._prev: list[Status] = []
        self._last: list[int] = []
        self._recording = False
        self._record_t0 = 0.0
        self._transitions: deque[Transition] = deque(maxlen=MAX_TRANSITIONS)
        self._last_request = time.monotonic()
        self._refreshed = 0.0
        self._belief: Callable[[], WorldState | None] = lambda: None
        self._running: Action | None = None
        self._closed = threading.Event()
        self._context = zmq.Context()
        self._server = self._context.socket(zmq.REP)
        self._pub = self._context.socket(zmq.PUB)
        self._pub_lock = threading.Lock()
        for sock in (self._server, self._pub):
            sock.setsockopt(zmq.LINGER, 0)
            sock.setsockopt(zmq.SNDTIMEO, 1000)
        try:
            self._server.bind(f"tcp://{address}:{port}")
            self._pub.bind(f"tcp://{address}:{port + 1}")
        except zmq.ZMQError as exc:
            self._context.destroy(linger=0)
            raise Groot2Error(f"cannot serve Groot2 on {address}:{port} and {port + 1}: {exc}") from None
        self._thread = threading.Thread(target=self._serve, name=f"groot2-{port}", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        """Where Groot2 connects (its "Monitor" panel: this address and port)."""
        return f"{self.address}:{self.port}"

    def __enter__(self) -> Groot2Publisher:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Release waiting breakpoints, stop the server thread and close the sockets."""
        if self._closed.is_set():
            return
        self._closed.set()
        self.hooks.remove_all()
        self._thread.join(5.0)
        self._context.destroy(linger=0)

    # -- the executor's side ------------------------------------------------------------------------
    def stage(self, tree: py_trees.behaviour.Behaviour, plan: BTPlan, stage: int, domain: Domain) -> None:
        """Serve ``tree``, the extended tree of ``stage`` just built from ``plan`` (a new UUID)."""
        subtasks = plan.task.subtasks
        subtask = subtasks[stage] if stage < len(subtasks) else None
        self.serve(tree, subtree_id=tree_id(stage, subtask), domain=domain)
        with self._lock:
            served = self._served
            assert served is not None
            served.blackboards["main"].update(stage=stage, subtask=str(subtask) if subtask else "")

    def serve(
        self, tree: py_trees.behaviour.Behaviour, *, subtree_id: str | None = None, domain: Domain | None = None
    ) -> None:
        """Serve any tree built by :func:`bt.build.build` (``subtree_id``: its last root child's ID)."""
        numbered = number(tree, subtree_id)
        old = self._served
        served = _Served(
            tree=tree,
            subtree_id=subtree_id,
            domain=domain if domain is not None else self.domain,
            numbered=numbered,
            uuid=new_tree_uuid(),
            by_uid={n.uid: n.behaviour for n in numbered.nodes},
            blackboards={name: {} for name in numbered.subtrees},
        )
        if old is not None:  # hooks follow their nodes into the rebuilt tree
            new_uid = {n.key: n.uid for n in numbered.nodes}
            self.hooks.remap({n.uid: new_uid[n.key] for n in old.numbered.nodes if n.key in new_uid})
        status = bytearray(STATUS_RECORD.size * len(numbered.nodes))
        watch = []
        for k, n in enumerate(numbered.nodes):
            STATUS_RECORD.pack_into(status, 3 * k, n.uid, Code.IDLE)
            watch.append((n.behaviour, n.uid, 3 * k + 2))
        with self._lock:
            self._served = served
            self._status = status
            self._watch = watch
            self._behaviours = [b for b, _, _ in watch]
            self._prev = list(map(_STATUS_OF, self._behaviours))  # a fresh tree: every node idle
            self._last = [0] * len(watch)
        for uid in self.hooks.uids():
            self._install(uid)
        self._refreshed = 0.0  # the new tree's blackboard is filled at its first tick

    def ticked(self, belief: Callable[[], WorldState | None], running: Action | None) -> None:
        """After a tick: record status changes; refresh the blackboard (at most every 0.1 s) while a client is
        connected."""
        self._belief, self._running = belief, running
        statuses = list(map(_STATUS_OF, self._behaviours))
        if statuses != self._prev:  # most ticks change nothing (an action runs): one C-level comparison
            self._changed(statuses)
        now = time.monotonic()
        if now - self._last_request < self.heartbeat_s and now - self._refreshed >= BLACKBOARD_PERIOD_S:
            self._refresh(belief(), running)

    def _changed(self, statuses: list[Status]) -> None:
        now = time.monotonic()
        changed: list[tuple[int, int]] = []
        prev, last = self._prev, self._last
        for k, status in enumerate(statuses):
            if status is prev[k]:
                continue
            prev[k] = status
            code = _CODE.get(status)
            if code is None:  # INVALID: py_trees' reset to idle
                changed.append((k, IDLE_FROM + last[k] if last[k] else 0))
            else:
                last[k] = code
                changed.append((k, code))
        with self._lock:
            for k, value in changed:
                self._status[self._watch[k][2]] = value
            if self._recording:  # BT.CPP records the new status: a reset is IDLE here
                usec = int((now - self._record_t0) * 1e6)
                for k, value in changed:
                    self._transitions.append(Transition(usec, self._watch[k][1], 0 if value >= IDLE_FROM else value))

    def _refresh(self, belief: WorldState | None, running: Action | None) -> None:
        self._refreshed = time.monotonic()
        main: dict[str, Any] = {"running": label(running) if running else "", "parameters": _parameters(running, self)}
        if belief is not None:
            main["world"] = [str(f) for f in belief.facts]
        with self._lock:
            assert self._served is not None
            self._served.blackboards["main"].update(main)

    def _install(self, uid: int) -> None:
        served = self._served
        if served is None or uid not in served.by_uid:
            return
        behaviour = served.by_uid[uid]
        uids = tuple(n.uid for n in served.numbered.nodes if n.behaviour is behaviour)
        install(behaviour, tuple(sorted(uids)), self.hooks, self._notify)

    def _notify(self, uid: int) -> None:
        if self._served is not None:  # on the executor's thread: show ω^t as it is where the tree stopped
            self._refresh(self._belief(), self._running)
        header = Header(Request.BREAKPOINT_REACHED, int.from_bytes(new_tree_uuid()[:4], "little")).encode()
        with self._pub_lock, contextlib.suppress(zmq.ZMQError):  # closing: the hook still runs
            self._pub.send_multipart([header, str(uid).encode()])

    # -- the server's side --------------------------------------------------------------------------
    def _serve(self) -> None:
        poller = zmq.Poller()
        poller.register(self._server, zmq.POLLIN)
        connected = True
        while not self._closed.is_set():
            try:
                ready = dict(poller.poll(_POLL_MS))
            except zmq.ZMQError:
                break
            if self._server in ready:
                try:
                    parts = self._server.recv_multipart()
                    self._last_request = time.monotonic()
                    self._server.send_multipart(self.answer(parts))
                except zmq.ZMQError:
                    break
            alive = time.monotonic() - self._last_request < self.heartbeat_s
            if alive != connected:  # losing the heartbeat disables every hook, regaining it enables them
                connected = alive
                self.hooks.enable_all(alive)

    def answer(self, parts: list[bytes]) -> list[bytes]:
        """The reply to one request (multipart), errors included; also used by tests without sockets."""
        try:
            return self._answer(parts)
        except Groot2Error as exc:
            return [b"error", str(exc).encode()]

    def _answer(self, parts: list[bytes]) -> list[bytes]:
        if not parts:
            raise Groot2Error("empty request")
        header = decode_header(parts[0])
        served = self._served
        kind = header.type
        if served is None and kind in _NEEDS_A_TREE:
            # BT.CPP's publisher exists only once its tree does: never an empty tree or status buffer
            raise Groot2Error("no tree yet: the executor has not built its first tree; ask again")
        uuid = served.uuid if served is not None else bytes(16)
        reply = [reply_header(header, uuid)]
        if kind == Request.FULLTREE:
            assert served is not None
            reply.append(served.xml().encode())
        elif kind == Request.STATUS:
            with self._lock:
                reply.append(bytes(self._status))
        elif kind in (Request.BLACKBOARD, Request.HOOK_INSERT, Request.HOOK_REMOVE, Request.BREAKPOINT_UNLOCK) or (
            kind == Request.TOGGLE_RECORDING
        ):
            if len(parts) != 2:
                raise Groot2Error("must be 2 parts message")
            reply.extend(self._with_body(kind, parts[1]))
        elif kind == Request.HOOKS_DUMP:
            dump = [h.to_json() for h in self.hooks.dump()]
            reply.append(json.dumps(dump, separators=(",", ":")).encode())
        elif kind == Request.REMOVE_ALL_HOOKS:
            self.hooks.remove_all()
        elif kind == Request.DISABLE_ALL_HOOKS:
            self.hooks.enable_all(False)
        elif kind == Request.GET_TRANSITIONS:
            with self._lock:
                transitions, self._transitions = list(self._transitions), deque(maxlen=MAX_TRANSITIONS)
            reply.append(encode_transitions(transitions))
        else:
            raise Groot2Error("Request not recognized")
        return reply

    def _with_body(self, kind: str, body: bytes) -> list[bytes]:
        if kind == Request.BLACKBOARD:
            return [self._blackboards(body.decode("utf-8", "replace"))]
        if kind == Request.TOGGLE_RECORDING:
            if body == b"start":
                with self._lock:
                    self._record_t0 = time.monotonic()
                    self._transitions.clear()
                    self._recording = True
                return [str(time.time_ns() // 1000).encode()]
            if body == b"stop":
                with self._lock:
                    self._recording = False
            return []
        obj = parse_json(body)
        if kind == Request.HOOK_INSERT:
            for item in obj if isinstance(obj, list) else [obj]:
                spec = hook_from_json(item)
                served = self._served
                if served is not None and spec.uid in served.by_uid:  # BT.CPP ignores unknown nodes silently
                    self.hooks.insert(spec)
                    self._install(spec.uid)
            return []
        if not isinstance(obj, dict) or "uid" not in obj or "position" not in obj:
            raise Groot2Error(f"expected a JSON object with uid and position, got {obj!r}")
        uid, position = node_uid(obj["uid"]), position_of(obj["position"])
        if kind == Request.HOOK_REMOVE:
            found = self.hooks.remove(position, uid)
        else:
            if "desired_status" not in obj or "remove_when_done" not in obj:
                raise Groot2Error(f"an unlock needs desired_status and remove_when_done, got {obj!r}")
            desired = {"SUCCESS": Code.SUCCESS, "FAILURE": Code.FAILURE}.get(obj["desired_status"], Code.SKIPPED)
            found = self.hooks.unlock(position, uid, desired, bool(obj["remove_when_done"]))
        if not found:
            raise Groot2Error("Node ID not found")
        return []

    def _blackboards(self, names: str) -> bytes:
        served = self._served
        out: dict[str, Any] = {}
        with self._lock:
            for name in names.split(";"):
                if served is not None and name in served.blackboards:
                    board = served.blackboards[name]
                    out[name] = {k: board[k] for k in sorted(board)} or None
        # BT.CPP answers names it does not know with nothing (msgpack nil when none is known)
        return msgpack.packb({k: out[k] for k in sorted(out)} or None)


_NEEDS_A_TREE = frozenset({Request.FULLTREE, Request.STATUS, Request.BLACKBOARD, Request.GET_TRANSITIONS})
"""Requests whose answer is about the tree: refused with an error reply until the first tree is served."""


def _parameters(action: Action | None, publisher: Groot2Publisher) -> dict[str, str]:
    """The running action's ports → arguments (``arg0`` … without a domain)."""
    if action is None:
        return {}
    domain = publisher.domain
    names: list[str] = []
    if domain is not None:
        for a in domain.actions:
            if a.name == action.action:
                names = [p.name for p in a.params]
    if len(names) != len(action.args):
        names = [f"arg{k}" for k in range(len(action.args))]
    return dict(zip(names, action.args, strict=True))


def parse_address(text: str) -> tuple[str, int]:
    """``PORT`` or ``ADDRESS:PORT`` (as ``--groot2`` takes it) → (address, port); 127.0.0.1 by default."""
    address, _, port = text.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        raise Groot2Error(f"--groot2 takes PORT or ADDRESS:PORT (e.g. 1667 or 0.0.0.0:1667), got {text!r}") from None
    if not 1 <= number <= 65534:
        raise Groot2Error(f"--groot2 port must be in 1..65534 (Groot2 also uses port + 1), got {number}")
    return address.strip("[]") or "127.0.0.1", number
