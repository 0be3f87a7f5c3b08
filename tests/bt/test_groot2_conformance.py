"""Conformance with BT.CPP's own Groot2Publisher (behaviortreepy, BT.CPP 4.8).

The same plan stage runs twice on the symbolic world, ticked in lockstep: in a subprocess, BT.CPP loads the
XML our publisher serves and publishes it with ``Groot2Publisher``; here, py_trees ticks the tree and our
publisher serves it. One pyzmq client asks both the same questions. BT.CPP binds every interface, so the
test runs itself again inside a private network namespace (root; CI runs as root), where our publisher
(127.0.0.1) and the client live too.

Where the two may differ, and why: BT.CPP's ReactiveSequence/Fallback halt the children they passed, so
those report "idle from X" (10 + X) where py_trees keeps X, and a reactive composite ticked from idle passes
through RUNNING within the tick; status codes must be equal or X against 10 + X, and transitions per tick as each node's
final non-idle status where it changed.
"""

from __future__ import annotations

import json
import os
import random
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import msgpack
import pytest

from bt import SymbolicWorld, build, extend, halt_tree, synthesize_plan
from bt.groot2 import Groot2Publisher
from bt.groot2.protocol import decode_status, decode_transitions
from schemas import Action, Fact
from sim import netns
from specs import load_assembly, load_domain, load_scene

pytestmark = pytest.mark.slow

ASSEMBLY = "gearset_3"
TICKS_PER_ACTION = 2
MAX_TICKS = 60


def _plan() -> Any:
    domain, scene = load_domain(), load_scene()
    return synthesize_plan(load_assembly(ASSEMBLY).steps, domain, scene), domain, scene


def _for_btcpp(xml: str) -> str:
    """Our served XML as BT.CPP can load it with Python nodes: no ports (behaviortreepy's Python nodes cannot
    declare them), no metadata (BT.CPP writes its own)."""
    root = ET.fromstring(xml)
    kinds = {e.get("ID", "") for m in root.iter("TreeNodesModel") for e in m}
    for element in root.iter():
        keep = {"ID", "name"} if element.tag in kinds or element.tag == "SubTree" else set(element.attrib) - {"_uid"}
        for key in [k for k in element.attrib if k not in keep or k in ("_uid", "_fullpath")]:
            del element.attrib[key]
    return ET.tostring(root, encoding="unicode")


# -- the reference: BT.CPP in a subprocess (its tick holds the GIL) ------------------------------------------
def reference(port: int, stage: int, xml_path: str) -> None:
    """Load the XML, publish it on ``port``, and tick once per ``tick`` line on stdin."""
    import behaviortreepy as btcpp

    plan, domain, scene = _plan()
    world = SymbolicWorld(domain, scene, plan.states[stage], ticks_per_action=TICKS_PER_ACTION)
    statuses = {"running": btcpp.NodeStatus.RUNNING, "success": btcpp.NodeStatus.SUCCESS}
    statuses["failure"] = btcpp.NodeStatus.FAILURE

    def action(node: Any) -> Action:
        fact = Fact.parse(node.name())
        return Action(action=fact.predicate, args=fact.args)

    def condition(node: Any) -> Any:
        return btcpp.NodeStatus.SUCCESS if world.evaluate(Fact.parse(node.name())) else btcpp.NodeStatus.FAILURE

    def start(node: Any) -> Any:
        world.start(action(node))
        return statuses[world.step(action(node)).outcome.value]

    def running(node: Any) -> Any:
        return statuses[world.step(action(node)).outcome.value]

    factory = btcpp.BehaviorTreeFactory()
    text = Path(xml_path).read_text()
    for entry in ET.fromstring(text).iter("TreeNodesModel"):
        for e in entry:
            if e.tag == "Condition":
                factory.register_simple_condition(e.get("ID"), condition)
            elif e.tag == "Action":
                factory.register_simple_stateful_action(e.get("ID"), start, running, lambda n: world.halt(action(n)))
    tree = factory.create_tree_from_text(text)
    publisher = btcpp.Groot2Publisher(tree, port)
    board = tree.root_blackboard()
    print("ready", flush=True)
    for line in sys.stdin:
        if line.strip() == "tick":
            status = tree.tick_once()
            for key in ("world", "stage", "subtask", "running", "parameters"):
                board.set_string(key, "")  # the keys ours shows; behaviortreepy stores strings
            print(str(status).rsplit(".", 1)[-1], flush=True)
        elif line.strip() == "halt":
            tree.halt_tree()
            print("IDLE", flush=True)
    del publisher


# -- the test -------------------------------------------------------------------------------------------------
def _client(port: int) -> Any:
    import zmq

    context = zmq.Context.instance()
    sock = context.socket(zmq.REQ)
    sock.setsockopt(zmq.RCVTIMEO, 5000)
    sock.setsockopt(zmq.LINGER, 0)
    sock.connect(f"tcp://127.0.0.1:{port}")

    def ask(kind: str, *body: bytes, raw: bytes | None = None) -> list[bytes]:
        sock.send_multipart([raw if raw is not None else struct.pack("<BcI", 2, kind.encode(), 7), *body])
        return list(sock.recv_multipart())

    return ask


def _shape(xml: str) -> dict[str, list[tuple[str, ...]]]:
    """Per BehaviorTree: (tag, name, _uid, ID, _fullpath) of every element, in document order."""
    root = ET.fromstring(xml)
    return {
        t.get("ID", ""): [
            (e.tag, e.get("name", ""), e.get("_uid", ""), e.get("ID", ""), e.get("_fullpath", "")) for e in t.iter()
        ]
        for t in root.findall("BehaviorTree")
    }


def _news(transitions: list[Any], last: dict[int, int]) -> set[tuple[int, int]]:
    """Each node's final status in one tick's transitions, where it differs from its last one; resets to idle
    left out (BT.CPP's reactive composites also pass through RUNNING when ticked from idle)."""
    final = {t.uid: t.status for t in transitions if t.status != 0}
    out = {(uid, status) for uid, status in final.items() if last.get(uid) != status}
    last.update(final)
    return out


@pytest.mark.parametrize("stage", [0, 2])
def test_our_publisher_answers_as_btcpp_does(stage: int, tmp_path: Path) -> None:
    if not netns.inside():
        why = netns.can_isolate()
        if why is not None:
            pytest.skip(f"BT.CPP's publisher binds every interface; it runs in a network namespace, but {why}")
        command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"{__file__}::{_id(stage)}"]
        done = subprocess.run(
            ["unshare", "-n", "--", *command], env={**os.environ, netns.NETNS_ENV: "1"}, capture_output=True, text=True
        )
        assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-2000:]
        return
    netns.loopback_up()
    _conform(stage, tmp_path)


def _id(stage: int) -> str:
    return f"test_our_publisher_answers_as_btcpp_does[{stage}]"


def _conform(stage: int, tmp_path: Path) -> None:
    plan, domain, scene = _plan()
    world = SymbolicWorld(domain, scene, plan.states[stage], ticks_per_action=TICKS_PER_ACTION)
    tree = build(extend(plan, stage, domain), world)
    ours_port = random.randrange(20000, 40000, 2)
    theirs_port = ours_port + 20000
    with Groot2Publisher(ours_port, domain=domain) as pub:
        pub.stage(tree, plan, stage, domain)
        ours, theirs = _client(ours_port), _client(theirs_port)
        served = ours("T")[1].decode()
        xml_path = tmp_path / "stage.xml"
        xml_path.write_text(_for_btcpp(served))
        ref = subprocess.Popen(
            [sys.executable, "-u", __file__, str(theirs_port), str(stage), str(xml_path)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        try:
            assert ref.stdout is not None and ref.stdin is not None
            assert ref.stdout.readline().strip() == "ready"
            _compare(ours, theirs, tree, pub, ref, served, world)
        finally:
            ref.kill()
            ref.wait(10)


def _compare(
    ours: Any, theirs: Any, tree: Any, pub: Groot2Publisher, ref: Any, served: str, world: SymbolicWorld
) -> None:
    a, b = ours("T"), theirs("T")
    assert a[0][:6] == b[0][:6] == struct.pack("<BcI", 2, b"T", 7) and len(a[0]) == len(b[0]) == 22
    assert (a[0][12] >> 4, b[0][12] >> 4) == (4, 4)  # both send a version-4 UUID
    assert _shape(a[1].decode()) == _shape(b[1].decode())  # tree shape, names, uids, subtree paths
    model_theirs = {e.get("ID") for m in ET.fromstring(b[1]).iter("TreeNodesModel") for e in m}
    model_ours = {e.get("ID") for m in ET.fromstring(a[1]).iter("TreeNodesModel") for e in m}
    assert model_ours <= model_theirs
    for request in (
        {"raw": b"\x02T"}, {"kind": "Z"}, {"kind": "B"},
        {"kind": "R", "body": b'{"uid": 999, "position": 0}'},
        {"kind": "U", "body": b'{"uid": 999, "position": 0, "desired_status": "SUCCESS", "remove_when_done": false}'},
    ):  # fmt: skip
        args = (request["body"],) if "body" in request else ()
        reply_ours = ours(request.get("kind", "T"), *args, raw=request.get("raw"))
        assert reply_ours == theirs(request.get("kind", "T"), *args, raw=request.get("raw"))
        assert reply_ours[0] == b"error"
    hook = {"enabled": False, "uid": 2, "mode": 1, "once": False, "desired_status": "FAILURE", "position": 1}
    for ask in (ours, theirs):
        assert len(ask("I", json.dumps(hook).encode())) == 1
    assert ours("D")[1] == theirs("D")[1] == json.dumps([hook], sort_keys=True, separators=(",", ":")).encode()
    assert len(ours("A")) == len(theirs("A")) == 1 and ours("D")[1] == theirs("D")[1] == b"[]"
    assert ours("t")[1] == theirs("t")[1] == b""  # not recording yet
    assert ours("r", b"start")[1].isdigit() and theirs("r", b"start")[1].isdigit()
    last_ours: dict[int, int] = {}
    last_theirs: dict[int, int] = {}
    ticks, statuses = 0, ["RUNNING"]
    # tick until done, once more (the done tree ticked from idle), then halt it as the executor does
    while ticks < MAX_TICKS and statuses[-1] in ("RUNNING", "SUCCESS"):
        command = "tick" if statuses.count("SUCCESS") < 2 else "halt"
        ref.stdin.write(command + "\n")
        ref.stdin.flush()
        status = ref.stdout.readline().strip()
        statuses.append(status)
        if command == "tick":
            tree.tick_once()
            assert tree.status.name == status, f"tick {ticks}"
        else:
            halt_tree(tree)
        pub.ticked(lambda: world.state, None)
        ticks += 1
        s_ours, s_theirs = decode_status(ours("S")[1]), decode_status(theirs("S")[1])
        assert [u for u, _ in s_ours] == [u for u, _ in s_theirs]
        # equal, or BT.CPP's reset of a child py_trees keeps: "idle from X" (10 + X) there, X here
        pairs = zip(s_ours, s_theirs, strict=True)
        same = [mine == ref or (ref >= 10 and mine == ref - 10) for (_, mine), (_, ref) in pairs]
        assert all(same), f"tick {ticks}: {s_ours} vs {s_theirs}"
        t_ours, t_theirs = decode_transitions(ours("t")[1]), decode_transitions(theirs("t")[1])
        assert len(t_theirs) <= 1000 and (t_theirs or command == "halt")
        assert _news(t_ours, last_ours) == _news(t_theirs, last_theirs), f"tick {ticks}"
    assert statuses[-3:] == ["SUCCESS", "SUCCESS", "IDLE"] and ticks > 5
    assert {c for _, c in decode_status(ours("S")[1])} <= {0, 11, 12, 13}  # halted: every node idle
    names = ";".join(n for n in _shape(served) if n == "main") + ";" + _subtree_path(served)
    bb_ours = msgpack.unpackb(ours("B", names.encode())[1])
    bb_theirs = msgpack.unpackb(theirs("B", names.encode())[1])
    assert bb_ours.keys() == bb_theirs.keys() and set(bb_ours["main"]) == set(bb_theirs["main"])
    assert {k: v for k, v in bb_ours.items() if k != "main"} == {k: v for k, v in bb_theirs.items() if k != "main"}
    assert ours("B", b"nope")[1] == theirs("B", b"nope")[1]  # msgpack nil for names nobody knows


def _subtree_path(xml: str) -> str:
    return next(e.get("_fullpath", "") for e in ET.fromstring(xml).iter("SubTree"))


if __name__ == "__main__":
    reference(int(sys.argv[1]), int(sys.argv[2]), sys.argv[3])
