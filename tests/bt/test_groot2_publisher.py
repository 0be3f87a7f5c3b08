"""Our Groot2 publisher on py_trees trees: the published XML and its uids, replies and errors, and breakpoints
inside the executor's loop on the symbolic world (the tree and its UUID change with every stage)."""

from __future__ import annotations

import json
import random
import struct
import threading
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from typing import Any

import msgpack
import py_trees
import pytest
import zmq

from bt import SymbolicWorld, build, extend
from bt.groot2 import Groot2Error, Groot2Publisher, publish
from bt.groot2.protocol import decode_status, decode_transitions
from execution.executor import execute
from execution.symbolic_plant import SymbolicPlant
from schemas import BTPlan, Domain, ExecutionReport, Scene


def _hdr(kind: str, request_id: int = 42) -> bytes:
    return struct.pack("<BcI", 2, kind.encode(), request_id)


def open_publisher(domain: Domain | None = None, **kw: Any) -> Groot2Publisher:
    """A publisher on a random even port pair (retry when one is taken)."""
    for _ in range(20):
        port = random.randrange(20000, 60000, 2)
        try:
            return Groot2Publisher(port, domain=domain, **kw)
        except Groot2Error:
            continue
    raise RuntimeError("no free port pair")


class Client:
    """One REQ socket (and a SUB for breakpoint notices), as Groot2 uses them."""

    def __init__(self, port: int, address: str = "127.0.0.1") -> None:
        self.context = zmq.Context()
        self.req = self.context.socket(zmq.REQ)
        self.req.setsockopt(zmq.RCVTIMEO, 5000)
        self.req.setsockopt(zmq.LINGER, 0)
        self.req.connect(f"tcp://{address}:{port}")
        self.sub = self.context.socket(zmq.SUB)
        self.sub.setsockopt(zmq.SUBSCRIBE, b"")
        self.sub.setsockopt(zmq.LINGER, 0)
        self.sub.connect(f"tcp://{address}:{port + 1}")

    def ask(self, kind: str, *body: bytes) -> list[bytes]:
        self.req.send_multipart([_hdr(kind), *body])
        return list(self.req.recv_multipart())

    def notice(self, timeout_s: float) -> list[bytes] | None:
        if self.sub.poll(int(timeout_s * 1000)):
            return list(self.sub.recv_multipart())
        return None

    def close(self) -> None:
        self.context.destroy(linger=0)


@pytest.fixture
def stage1(plans: dict[str, BTPlan], domain: Domain, scene: Scene) -> tuple[py_trees.behaviour.Behaviour, BTPlan]:
    plan = plans["gearset_3"]
    world = SymbolicWorld(domain, scene, plan.states[1], ticks_per_action=2)
    return build(extend(plan, 1, domain), world), plan


def _behaviours(tree: py_trees.behaviour.Behaviour) -> Iterator[py_trees.behaviour.Behaviour]:
    yield tree
    for child in tree.children:
        yield from _behaviours(child)


def test_published_xml_numbers_nodes_in_pre_order_with_the_subtree_after_its_node(
    stage1: tuple[py_trees.behaviour.Behaviour, BTPlan], domain: Domain
) -> None:
    tree, _ = stage1
    published = publish(tree, domain, "b1_insert_compound_gear_shaft2")
    root = ET.fromstring(published.xml)
    main, sub = root.findall("BehaviorTree")
    assert (main.get("ID"), main.get("_fullpath")) == ("main", "")
    stage = main[0]
    assert (stage.tag, stage.get("name"), stage.get("_uid")) == ("ReactiveSequence", "stage_1", "1")
    guard, ref = stage
    assert (guard.get("name"), guard.get("_uid")) == ("is_inserted_to(gear1, shaft1)", "2")
    assert ref.attrib == {"ID": "b1_insert_compound_gear_shaft2", "_fullpath": "b1_insert_compound_gear_shaft2::3",
                          "_uid": "3"}  # fmt: skip
    assert (sub.get("ID"), sub.get("_fullpath")) == (
        "b1_insert_compound_gear_shaft2",
        "b1_insert_compound_gear_shaft2::3",
    )
    order = [int(e.get("_uid", 0)) for t in (main, sub) for e in t.iter() if e.get("_uid")]
    assert order == list(range(1, len(order) + 1))
    behaviours = list(_behaviours(tree))
    assert len(published.nodes) == len(behaviours) + 1  # + the SubTree node
    by_uid = {n.uid: n for n in published.nodes}
    assert by_uid[3].subtree_ref and by_uid[3].behaviour is by_uid[4].behaviour is behaviours[2]
    for element in sub.iter():
        if element.get("_uid") and not element.tag.startswith("Reactive"):
            assert by_uid[int(element.get("_uid", 0))].behaviour.name == element.get("name")
    assert published.subtrees == ("main", "b1_insert_compound_gear_shaft2::3")
    model = {e.get("ID") for e in root.iter("TreeNodesModel") for e in e}
    assert {"ReactiveSequence", "ReactiveFallback", "insert", "is_inserted_to"} <= model
    with pytest.raises(Groot2Error, match=r"not built by bt\.build\.build"):
        publish(py_trees.behaviours.Success(name="x"), domain)


def test_replies_and_errors(stage1: tuple[py_trees.behaviour.Behaviour, BTPlan], domain: Domain) -> None:
    tree, plan = stage1
    with open_publisher(domain) as pub:
        for kind in "TSt":  # nothing served yet: an error reply, never an empty tree or status buffer
            assert pub.answer([_hdr(kind)])[0] == b"error" and b"no tree yet" in pub.answer([_hdr(kind)])[1]
        pub.stage(tree, plan, 1, domain)
        assert pub.answer([b"\x02T"]) == [b"error", b"wrong request header"]
        assert pub.answer([_hdr("Z")]) == [b"error", b"Request not recognized"]
        for kind in "BIRUr":
            assert pub.answer([_hdr(kind)]) == [b"error", b"must be 2 parts message"]
        gone = json.dumps({"uid": 999, "position": 0, "desired_status": "SUCCESS", "remove_when_done": False})
        assert pub.answer([_hdr("R"), gone.encode()]) == [b"error", b"Node ID not found"]
        assert pub.answer([_hdr("U"), gone.encode()]) == [b"error", b"Node ID not found"]
        bad = pub.answer([_hdr("I"), b"nope"])
        assert bad[0] == b"error" and b"not JSON" in bad[1]  # BT.CPP 4.8.4 aborts the process here
        hook = {"enabled": True, "uid": 999, "mode": 0, "once": False, "desired_status": "SKIPPED", "position": 0}
        assert len(pub.answer([_hdr("I"), json.dumps(hook).encode()])) == 1  # an unknown node: ignored, as BT.CPP
        assert pub.answer([_hdr("D")])[1] == b"[]"
        hook["uid"] = 2
        pub.answer([_hdr("I"), json.dumps([hook]).encode()])
        assert json.loads(pub.answer([_hdr("D")])[1]) == [hook]
        assert len(pub.answer([_hdr("A")])) == 1 and pub.answer([_hdr("D")])[1] == b"[]"
        assert msgpack.unpackb(pub.answer([_hdr("B"), b"nope"])[1]) is None
        boards = msgpack.unpackb(pub.answer([_hdr("B"), b"main;b1_insert_compound_gear_shaft2::3"])[1])
        assert boards["b1_insert_compound_gear_shaft2::3"] is None  # an empty blackboard, as BT.CPP sends it
        assert boards["main"]["stage"] == 1 and boards["main"]["subtask"] == "insert compound_gear shaft2"
        header = pub.answer([_hdr("S")])[0]
        assert header[:6] == _hdr("S") and len(header) == 22
        assert {code for _, code in decode_status(pub.answer([_hdr("S")])[1])} == {0}
        assert pub.answer([_hdr("r"), b"start"])[1].isdigit()
        for _ in range(2):
            tree.tick_once()
            pub.ticked(lambda: None, None)
        status = dict(decode_status(pub.answer([_hdr("S")])[1]))
        assert status[1] == status[3] == status[4] == 1 and status[2] == 2
        transitions = decode_transitions(pub.answer([_hdr("t")])[1])
        assert transitions[0].uid == 1 and transitions[0].status == 1
        assert pub.answer([_hdr("t")])[1] == b""  # cleared on read


def _gated(pub: Groot2Publisher, first: threading.Event, go: threading.Event) -> Any:
    """The publisher, but the executor waits at its first tree until the test has set its hooks."""

    class Gate:
        def stage(self, *args: Any) -> None:
            pub.stage(*args)
            first.set()
            go.wait(10)

        def ticked(self, *args: Any) -> None:
            pub.ticked(*args)

    return Gate()


def _run_gated(
    pub: Groot2Publisher,
    plan: BTPlan,
    plant: SymbolicPlant,
    domain: Domain,
    scene: Scene,
    first: threading.Event,
    go: threading.Event,
    reports: list[ExecutionReport],
) -> threading.Thread:
    """Execute ``plan`` on a thread that waits at its first tree (see :func:`_gated`); returns once it waits there."""
    runner = threading.Thread(
        target=lambda: reports.append(execute(plan, plant, domain, scene, observer=_gated(pub, first, go)))
    )
    runner.start()
    assert first.wait(10)
    return runner


def _uid_of(xml: str, name_prefix: str) -> int:
    return next(int(e.get("_uid", 0)) for e in ET.fromstring(xml).iter() if e.get("name", "").startswith(name_prefix))


def test_a_breakpoint_holds_the_executor_and_the_tree_changes_with_each_stage(
    plans: dict[str, BTPlan], domain: Domain, scene: Scene
) -> None:
    plan = plans["gearset_3"]
    plant = SymbolicPlant(domain, scene)
    first, go = threading.Event(), threading.Event()
    reports: list[ExecutionReport] = []
    with open_publisher(domain) as pub:
        client = Client(pub.port)
        try:
            runner = _run_gated(pub, plan, plant, domain, scene, first, go, reports)
            reply = client.ask("T")
            uuid0, xml0 = reply[0][6:], reply[1].decode()
            uid = _uid_of(xml0, "pick_up(")
            hook = {"enabled": True, "uid": uid, "mode": 0, "once": True, "desired_status": "SKIPPED", "position": 0}
            assert len(client.ask("I", json.dumps(hook).encode())) == 1
            time.sleep(0.2)  # the SUB socket's subscription reaches the publisher
            go.set()
            notice = client.notice(5)
            assert notice is not None and notice[0][:2] == b"\x02N" and notice[1] == str(uid).encode()
            held = plant.now()
            time.sleep(0.5)
            assert runner.is_alive() and plant.now() == held  # the loop waits: simulated time stands still
            status = dict(decode_status(client.ask("S")[1]))  # and the publisher still answers
            assert status[1] == 1
            board = msgpack.unpackb(client.ask("B", b"main")[1])["main"]
            assert board["stage"] == 0 and "pose_is_known(gear1)" in board["world"]  # ω^t where it stopped
            unlock = {"uid": uid, "position": 0, "desired_status": "SKIPPED", "remove_when_done": True}
            assert len(client.ask("U", json.dumps(unlock).encode())) == 1
            runner.join(20)
            assert not runner.is_alive() and reports[0].success, reports and reports[0].reason
            reply = client.ask("T")
            assert reply[0][6:] != uuid0 and 'name="stage_2"' in reply[1].decode()  # a new tree, a new UUID
        finally:
            go.set()
            client.close()


def test_without_a_heartbeat_hooks_are_disabled_and_the_run_goes_on(
    plans: dict[str, BTPlan], domain: Domain, scene: Scene
) -> None:
    plan = plans["gearset_1"]
    plant = SymbolicPlant(domain, scene)
    first, go = threading.Event(), threading.Event()
    reports: list[ExecutionReport] = []
    with open_publisher(domain, heartbeat_s=0.5) as pub:
        client = Client(pub.port)
        try:
            runner = _run_gated(pub, plan, plant, domain, scene, first, go, reports)
            uid = _uid_of(client.ask("T")[1].decode(), "insert(")
            hook = {"enabled": True, "uid": uid, "mode": 0, "once": False, "desired_status": "SKIPPED", "position": 0}
            client.ask("I", json.dumps(hook).encode())
            go.set()
            assert client.notice(5) is not None  # held, and then nobody asks anything for 0.5 s
            runner.join(10)
            assert not runner.is_alive() and reports[0].success
            assert json.loads(client.ask("D")[1])[0]["enabled"] is False  # a request re-enables them afterwards
        finally:
            go.set()
            client.close()


def test_replace_hooks_give_a_result_without_the_tick_and_halt_a_running_action(
    plans: dict[str, BTPlan], domain: Domain, scene: Scene
) -> None:
    plan = plans["gearset_1"]
    events: list[tuple[str, str]] = []
    world = SymbolicWorld(domain, scene, plan.states[0], ticks_per_action=3)
    tree = build(extend(plan, 0, domain), world, listener=lambda event, path, action, why: events.append((event, path)))
    with open_publisher(domain) as pub:
        pub.stage(tree, plan, 0, domain)
        xml = pub.answer([_hdr("T")])[1].decode()
        tree.tick_once()
        assert [e for e, _ in events] == ["start"] and tree.status == py_trees.common.Status.RUNNING
        running = next(b for b in _behaviours(tree) if b.status == py_trees.common.Status.RUNNING and not b.children)
        hook = {"enabled": True, "uid": _uid_of(xml, running.name), "mode": 1, "once": True,
                "desired_status": "FAILURE", "position": 0}  # fmt: skip
        pub.answer([_hdr("I"), json.dumps(hook).encode()])
        tree.tick_once()
        assert [e for e, _ in events] == ["start", "halt"]  # the running action was halted, not stepped
        assert running.status == py_trees.common.Status.FAILURE and tree.status == py_trees.common.Status.FAILURE
        assert pub.answer([_hdr("D")])[1] == b"[]"  # once: removed after it ran
        target = {"enabled": True, "uid": _uid_of(xml, "is_inserted_to(gear1, shaft1)"), "mode": 1, "once": False,
                  "desired_status": "SUCCESS", "position": 1}  # fmt: skip
        pub.answer([_hdr("I"), json.dumps(target).encode()])
        events.clear()
        tree.tick_once()
        assert tree.status == py_trees.common.Status.SUCCESS and events == []  # the goal "holds": nothing runs


def test_a_rollback_serves_a_new_tree_with_a_new_uuid(plan5: BTPlan, domain: Domain, scene: Scene) -> None:
    """Stage 3 finds gear1 pulled off (r_0 fails): the executor rolls back and rebuilds stage 0's tree."""
    from bt.symbolic import SymbolicWorld as World
    from execution.plant import Disturbance, Moment
    from schemas import Fact

    fired: list[bool] = []

    def pull_off(moment: Moment, world: World) -> tuple[Disturbance, ...]:
        if not fired and moment.trigger == "stage_start" and moment.stage == 3:
            fired.append(True)
            world.remove(Fact(predicate="is_inserted_to", args=("gear1", "shaft1")))
            return (Disturbance(type="III", part="gear1", stage=0, detail="pulled off"),)
        return ()

    served: list[tuple[int, bytes, str]] = []
    with open_publisher(domain) as pub:

        class Recorder:
            def stage(self, tree: Any, plan: BTPlan, stage: int, d: Domain) -> None:
                pub.stage(tree, plan, stage, d)
                reply = pub.answer([_hdr("T")])
                served.append((stage, reply[0][6:], reply[1].decode()))

            def ticked(self, *args: Any) -> None:
                pub.ticked(*args)

        plant = SymbolicPlant(domain, scene, disturber=pull_off)  # type: ignore[arg-type]
        report = execute(plan5, plant, domain, scene, observer=Recorder())
    assert report.success and any(e.kind == "rollback" for e in report.events)
    stages = [s for s, _, _ in served]
    assert stages[:4] == [0, 1, 2, 3] and stages[4] == 0  # back to stage 0: its tree served again
    assert len({u for _, u, _ in served}) == len(served)  # every tree built, a UUID of its own
    assert 'name="stage_0"' in served[4][2] and 'name="stage_3"' in served[3][2]


def test_a_client_that_connects_before_the_first_tree_never_gets_an_empty_one(
    stage1: tuple[py_trees.behaviour.Behaviour, BTPlan], domain: Domain
) -> None:
    tree, plan = stage1
    with open_publisher(domain) as pub:
        client = zmq.Context.instance().socket(zmq.REQ)
        client.setsockopt(zmq.RCVTIMEO, 5000)
        client.setsockopt(zmq.LINGER, 0)
        try:
            client.connect(f"tcp://127.0.0.1:{pub.port}")
            client.send_multipart([_hdr("T")])  # early: the executor is still building the cell
            early = client.recv_multipart()
            assert early[0] == b"error" and b"no tree yet" in early[1]
            pub.stage(tree, plan, 1, domain)
            client.send_multipart([_hdr("T")])  # late: the real tree, every node numbered
            late = client.recv_multipart()
            assert late[0][:6] == _hdr("T") and "BehaviorTree" in late[1].decode()
            uids = {e.get("_uid") for e in ET.fromstring(late[1].decode()).iter()} - {None}
            assert {"1", "2", "3"} <= uids
        finally:
            client.close()
