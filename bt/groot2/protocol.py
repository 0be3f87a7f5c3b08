"""The Groot2 wire protocol of BehaviorTree.CPP 4.8 (``loggers/groot2_protocol.h``), as values and codecs.

Every message is a ZeroMQ multipart message. A request's first part is 6 bytes, little-endian ``<BcI``:
protocol (2), request type (one ASCII character), a request id the reply echoes. A reply's first part is
those 6 bytes (protocol always 2) followed by the 16-byte UUID of the tree being served; a failed request
is answered with two parts, ``error`` and a message. Node statuses travel as one byte each: 0 idle,
1 running, 2 success, 3 failure, 4 skipped, and 10 + the previous status when a node was reset to idle.
"""

from __future__ import annotations

import json
import struct
import uuid
from dataclasses import dataclass
from enum import IntEnum, StrEnum
from typing import Any

from bt.errors import BTError

PROTOCOL = 2
REQUEST_HEADER = struct.Struct("<BcI")
REPLY_HEADER_SIZE = REQUEST_HEADER.size + 16
STATUS_RECORD = struct.Struct("<HB")
TRANSITION_SIZE = 9
"""u48 microseconds since recording started, u16 uid, u8 status (BT.CPP drops the top 2 bytes of a u64)."""
MAX_TRANSITIONS = 1000
IDLE_FROM = 10
"""A node reset to idle reports ``IDLE_FROM + previous status`` in the status buffer."""


class Groot2Error(BTError):
    """A Groot2 request cannot be served: a malformed header or body, an unknown node or request type."""


class Request(StrEnum):
    """Request types (``RequestType`` in BT.CPP); ``BREAKPOINT_REACHED`` only travels on the PUB socket."""

    FULLTREE = "T"
    STATUS = "S"
    BLACKBOARD = "B"
    HOOK_INSERT = "I"
    HOOK_REMOVE = "R"
    BREAKPOINT_REACHED = "N"
    BREAKPOINT_UNLOCK = "U"
    HOOKS_DUMP = "D"
    REMOVE_ALL_HOOKS = "A"
    DISABLE_ALL_HOOKS = "X"
    TOGGLE_RECORDING = "r"
    GET_TRANSITIONS = "t"


class Code(IntEnum):
    """BT.CPP's ``NodeStatus`` as it travels in status buffers and transitions."""

    IDLE = 0
    RUNNING = 1
    SUCCESS = 2
    FAILURE = 3
    SKIPPED = 4


class Position(IntEnum):
    """Where a hook runs: before the node's tick or after it."""

    PRE = 0
    POST = 1


class Mode(IntEnum):
    """A breakpoint waits for Groot2 to unlock it; a replace hook returns its result at once."""

    BREAKPOINT = 0
    REPLACE = 1


@dataclass(frozen=True, slots=True)
class Header:
    """The 6-byte header of a request (and the first 6 bytes of its reply)."""

    type: str
    id: int
    protocol: int = PROTOCOL

    def encode(self) -> bytes:
        """``<BcI``: protocol, type character, id."""
        return REQUEST_HEADER.pack(self.protocol, self.type.encode("latin-1"), self.id)


def decode_header(data: bytes) -> Header:
    """The request header in ``data``; raises :class:`Groot2Error` ("wrong request header") unless 6 bytes."""
    if len(data) != REQUEST_HEADER.size:
        raise Groot2Error("wrong request header")
    protocol, kind, request_id = REQUEST_HEADER.unpack(data)
    return Header(type=kind.decode("latin-1"), id=request_id, protocol=protocol)


def reply_header(request: Header, tree_uuid: bytes) -> bytes:
    """A reply's first part: the request's type and id, protocol 2, then the tree's 16-byte UUID."""
    if len(tree_uuid) != 16:
        raise Groot2Error(f"a tree UUID has 16 bytes, got {len(tree_uuid)}")
    return Header(request.type, request.id).encode() + tree_uuid


def new_tree_uuid() -> bytes:
    """A random version-4 UUID, as BT.CPP makes one per published tree."""
    return uuid.uuid4().bytes


def encode_status(records: list[tuple[int, int]]) -> bytes:
    """The ``S`` body: ``<HB`` (uid, status code) per node."""
    return b"".join(STATUS_RECORD.pack(uid, code) for uid, code in records)


def decode_status(body: bytes) -> list[tuple[int, int]]:
    """(uid, status code) pairs of an ``S`` body."""
    if len(body) % STATUS_RECORD.size:
        raise Groot2Error(f"a status buffer is a multiple of 3 bytes, got {len(body)}")
    return [(uid, code) for uid, code in STATUS_RECORD.iter_unpack(body)]


@dataclass(frozen=True, slots=True)
class Transition:
    """One recorded status change: microseconds since recording started, the node, its new status."""

    usec: int
    uid: int
    status: int


def encode_transitions(transitions: list[Transition]) -> bytes:
    """The ``t`` body: 9 bytes per transition (u48 µs, u16 uid, u8 status), little-endian."""
    out = bytearray()
    for t in transitions:
        out += (t.usec & 0xFFFF_FFFF_FFFF).to_bytes(6, "little")
        out += struct.pack("<HB", t.uid, t.status)
    return bytes(out)


def decode_transitions(body: bytes) -> list[Transition]:
    """The transitions of a ``t`` body."""
    if len(body) % TRANSITION_SIZE:
        raise Groot2Error(f"a transitions body is a multiple of 9 bytes, got {len(body)}")
    return [
        Transition(int.from_bytes(body[k : k + 6], "little"), *struct.unpack_from("<HB", body, k + 6))
        for k in range(0, len(body), TRANSITION_SIZE)
    ]


STATUS_NAMES = {c.name: c for c in Code}


@dataclass(frozen=True, slots=True)
class HookSpec:
    """A hook as Groot2 sends it (``I``) and reads it back (``D``)."""

    uid: int
    position: Position
    mode: Mode = Mode.BREAKPOINT
    enabled: bool = True
    once: bool = False
    desired_status: Code = Code.SKIPPED

    def to_json(self) -> dict[str, Any]:
        """The JSON object BT.CPP's ``to_json(Hook)`` writes."""
        return {
            "desired_status": self.desired_status.name,
            "enabled": self.enabled,
            "mode": int(self.mode),
            "once": self.once,
            "position": int(self.position),
            "uid": self.uid,
        }


def parse_json(body: bytes) -> Any:
    """A request body as JSON; raises :class:`Groot2Error` naming the bad text."""
    try:
        return json.loads(body)
    except (ValueError, UnicodeDecodeError) as exc:
        raise Groot2Error(f"the request body is not JSON ({exc}): {body[:80]!r}") from None


def hook_from_json(obj: Any) -> HookSpec:
    """A :class:`HookSpec` from Groot2's JSON (keys enabled, uid, once, mode, position, desired_status)."""
    if not isinstance(obj, dict):
        raise Groot2Error(f"a hook is a JSON object, got {obj!r}")
    need = ("enabled", "uid", "once", "mode", "position", "desired_status")
    missing = [k for k in need if k not in obj]
    if missing:
        raise Groot2Error(f"a hook needs the keys {list(need)}; missing {missing} in {obj}")
    status = obj["desired_status"]
    if status not in STATUS_NAMES:
        raise Groot2Error(f"desired_status {status!r} is not one of {sorted(STATUS_NAMES)}")
    return HookSpec(
        uid=node_uid(obj["uid"]),
        position=_enum(Position, obj["position"], "position"),
        mode=_enum(Mode, obj["mode"], "mode"),
        enabled=bool(obj["enabled"]),
        once=bool(obj["once"]),
        desired_status=STATUS_NAMES[status],
    )


def node_uid(value: Any) -> int:
    """A node uid (u16) from JSON."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 0xFFFF:
        raise Groot2Error(f"uid must be an integer in 0..65535, got {value!r}")
    return value


def position_of(value: Any) -> Position:
    """A hook position (0 pre, 1 post) from JSON."""
    return _enum(Position, value, "position")


def _enum(kind: type[Position] | type[Mode], value: Any, what: str) -> Any:
    valid = [int(m) for m in kind]
    if isinstance(value, bool) or value not in valid:
        raise Groot2Error(f"{what} must be one of {valid}, got {value!r}")
    return kind(value)
