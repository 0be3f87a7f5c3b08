"""Groot2 wire codec and hooks, without sockets: byte layouts as BT.CPP 4.8 writes them, readable errors."""

from __future__ import annotations

import threading
import uuid

import pytest

from bt.groot2 import Groot2Error, parse_address
from bt.groot2.hooks import Hooks
from bt.groot2.protocol import (
    Code,
    Header,
    HookSpec,
    Mode,
    Position,
    Transition,
    decode_header,
    decode_status,
    decode_transitions,
    encode_status,
    encode_transitions,
    hook_from_json,
    new_tree_uuid,
    reply_header,
)


def test_headers_are_little_endian_and_the_reply_carries_the_tree_uuid() -> None:
    header = Header("S", 0x01020304)
    assert header.encode() == b"\x02S\x04\x03\x02\x01"
    assert decode_header(b"\x09T\x01\x00\x00\x00") == Header("T", 1, protocol=9)
    tree = new_tree_uuid()
    assert uuid.UUID(bytes=tree).version == 4
    reply = reply_header(Header("T", 7, protocol=9), tree)
    assert reply == b"\x02T\x07\x00\x00\x00" + tree  # the reply always says protocol 2
    for bad in (b"", b"\x02T", b"\x02T\x00\x00\x00\x00\x00"):
        with pytest.raises(Groot2Error, match="wrong request header"):
            decode_header(bad)


def test_status_and_transition_records() -> None:
    assert encode_status([(1, 2), (258, 12)]) == b"\x01\x00\x02\x02\x01\x0c"
    assert decode_status(b"\x01\x00\x02\x02\x01\x0c") == [(1, 2), (258, 12)]
    body = encode_transitions([Transition(0x0102_0304_0506, 0x0708, 3), Transition(2**48 + 5, 1, 0)])
    assert body[:9] == bytes([6, 5, 4, 3, 2, 1, 8, 7, 3])
    assert decode_transitions(body) == [Transition(0x0102_0304_0506, 0x0708, 3), Transition(5, 1, 0)]  # u48 wraps
    with pytest.raises(Groot2Error, match="multiple of 9"):
        decode_transitions(body[:-1])
    with pytest.raises(Groot2Error, match="multiple of 3"):
        decode_status(b"\x01\x00")


def test_hook_json_round_trip_and_errors_name_the_bad_value() -> None:
    obj = {"enabled": True, "uid": 5, "mode": 1, "once": False, "desired_status": "FAILURE", "position": 1}
    spec = hook_from_json(obj)
    assert spec == HookSpec(uid=5, position=Position.POST, mode=Mode.REPLACE, desired_status=Code.FAILURE)
    assert spec.to_json() == obj
    with pytest.raises(Groot2Error, match=r"missing \['uid'\]"):
        hook_from_json({k: v for k, v in obj.items() if k != "uid"})
    with pytest.raises(
        Groot2Error, match=r"'DONE' is not one of \['FAILURE', 'IDLE', 'RUNNING', 'SKIPPED', 'SUCCESS'\]"
    ):
        hook_from_json(obj | {"desired_status": "DONE"})
    with pytest.raises(Groot2Error, match=r"position must be one of \[0, 1\], got 2"):
        hook_from_json(obj | {"position": 2})
    with pytest.raises(Groot2Error, match=r"uid must be an integer in 0\.\.65535, got -1"):
        hook_from_json(obj | {"uid": -1})


def test_addresses() -> None:
    assert parse_address("1667") == ("127.0.0.1", 1667)
    assert parse_address("0.0.0.0:1800") == ("0.0.0.0", 1800)
    with pytest.raises(Groot2Error, match="PORT or ADDRESS:PORT"):
        parse_address("plan.json")
    with pytest.raises(Groot2Error, match=r"1\.\.65534"):
        parse_address("65535")


def _breakpoint(uid: int = 3, **kw: object) -> HookSpec:
    return HookSpec(uid=uid, position=Position.PRE, **kw)  # type: ignore[arg-type]


def _reach(hooks: Hooks, out: list[Code | None], seen: list[int]) -> threading.Thread:
    thread = threading.Thread(target=lambda: out.append(hooks.reached(Position.PRE, 3, seen.append)))
    thread.start()
    return thread


def test_a_breakpoint_waits_until_unlocked_and_returns_the_wanted_result() -> None:
    hooks = Hooks()
    assert hooks.reached(Position.PRE, 3, lambda uid: None) is None  # no hook: the node ticks
    hooks.insert(_breakpoint())
    out: list[Code | None] = []
    seen: list[int] = []
    thread = _reach(hooks, out, seen)
    thread.join(0.3)
    assert thread.is_alive() and out == [] and seen == [3] and hooks.waiting() == [3]
    assert not hooks.unlock(Position.POST, 3, Code.SUCCESS, remove=False)  # no hook there
    assert hooks.unlock(Position.PRE, 3, Code.SUCCESS, remove=True)
    thread.join(2)
    assert out == [Code.SUCCESS]
    assert hooks.dump() == []  # remove_when_done: gone after it ran


def test_disabling_releases_a_waiting_breakpoint_and_replace_hooks_do_not_wait() -> None:
    hooks = Hooks()
    hooks.insert(_breakpoint())
    out: list[Code | None] = []
    thread = _reach(hooks, out, [])
    thread.join(0.2)
    hooks.enable_all(False)  # what losing the heartbeat does
    thread.join(2)
    assert out == [None]  # released, and the node ticks as usual
    hooks.enable_all(True)
    thread = _reach(hooks, out, [])
    thread.join(0.2)
    assert thread.is_alive()
    hooks.insert(_breakpoint(mode=Mode.REPLACE, desired_status=Code.FAILURE))  # a breakpoint turned into a replace
    thread.join(2)
    assert out == [None, Code.FAILURE]
    assert hooks.reached(Position.PRE, 3, lambda uid: None) == Code.FAILURE  # a replace hook returns at once
    hooks.remap({3: 9})
    assert [h.uid for h in hooks.dump()] == [9]
    hooks.remap({})
    assert hooks.dump() == []


def test_execute_run_and_demo_take_groot2_with_an_optional_port() -> None:
    from cli.execute import groot2_from
    from cli.main import build_parser

    parser = build_parser()
    assert groot2_from(parser.parse_args(["execute", "plan.json", "--groot2"])) == "127.0.0.1:1667"
    assert groot2_from(parser.parse_args(["run", "video.mp4", "--groot2", "1700"])) == "127.0.0.1:1700"
    assert groot2_from(parser.parse_args(["demo", "--groot2", "0.0.0.0:1667"])) == "0.0.0.0:1667"
    assert groot2_from(parser.parse_args(["demo"])) is None
