"""A Groot2 breakpoint during a real MuJoCo execution: the PUB notice arrives, simulated time stands still
while the publisher keeps answering, and after the release the run completes."""

from __future__ import annotations

import json
import threading
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import msgpack
import pytest
import zmq

from bt.groot2 import Groot2Error, Groot2Publisher
from bt.groot2.protocol import decode_status
from bt.synthesize import synthesize_plan
from execution.executor import execute
from execution.sim_plant import SimPlant
from schemas import Domain, ExecutionReport, Subtask
from specs import load_domain, load_scene

pytestmark = pytest.mark.slow


def open_publisher(domain: Domain) -> Groot2Publisher:
    """A publisher on a random even port pair (retry when one is taken)."""
    import random

    for _ in range(20):
        try:
            return Groot2Publisher(random.randrange(20000, 60000, 2), domain=domain)
        except Groot2Error:
            continue
    raise RuntimeError("no free port pair")


class Client:
    """Groot2's two sockets: REQ for requests, SUB for breakpoint notices."""

    def __init__(self, port: int) -> None:
        self.context = zmq.Context()
        self.req = self.context.socket(zmq.REQ)
        self.req.setsockopt(zmq.RCVTIMEO, 5000)
        self.req.connect(f"tcp://127.0.0.1:{port}")
        self.sub = self.context.socket(zmq.SUB)
        self.sub.setsockopt(zmq.SUBSCRIBE, b"")
        self.sub.connect(f"tcp://127.0.0.1:{port + 1}")

    def ask(self, kind: str, *body: bytes) -> list[bytes]:
        self.req.send_multipart([b"\x02" + kind.encode() + b"\x07\x00\x00\x00", *body])
        return list(self.req.recv_multipart())

    def notice(self, timeout_s: float) -> list[bytes] | None:
        return list(self.sub.recv_multipart()) if self.sub.poll(int(timeout_s * 1000)) else None

    def close(self) -> None:
        self.context.destroy(linger=0)


def gated(pub: Groot2Publisher, first: threading.Event, go: threading.Event) -> Any:
    """The publisher, but the executor waits at its first tree until the test has set its breakpoint."""

    class Gate:
        def stage(self, *args: Any) -> None:
            pub.stage(*args)
            first.set()
            go.wait(30)

        def ticked(self, *args: Any) -> None:
            pub.ticked(*args)

    return Gate()


@dataclass
class _Run:
    """An execution of ``insert gear1 shaft1`` on MuJoCo that Groot2 watches, with a hook on its insert node."""

    client: Client
    runner: threading.Thread
    plant: SimPlant
    uid: int
    reports: list[ExecutionReport]


@contextmanager
def _insert_with_hook(**hook: object) -> Iterator[_Run]:
    """Run the insert on a thread; its executor waits at its first tree until ``hook`` (a Groot2 hook JSON,
    the insert node's uid filled in) is set on the publisher, then goes on."""
    domain, scene = load_domain(), load_scene()
    plan = synthesize_plan([Subtask(skill="insert", part="gear1", target="shaft1")], domain, scene)
    plant = SimPlant(domain, scene, seed=0, perception="oracle")
    first, go = threading.Event(), threading.Event()
    reports: list[ExecutionReport] = []
    try:
        with open_publisher(domain) as pub:
            client = Client(pub.port)
            try:
                runner = threading.Thread(
                    target=lambda: reports.append(execute(plan, plant, domain, scene, observer=gated(pub, first, go))),
                    daemon=True,
                )
                runner.start()
                assert first.wait(60)
                xml = client.ask("T")[1].decode()
                uid = next(int(e.get("_uid", 0)) for e in ET.fromstring(xml).iter()
                           if e.get("name", "").startswith("insert("))  # fmt: skip
                assert len(client.ask("I", json.dumps({"enabled": True, "uid": uid, **hook}).encode())) == 1
                time.sleep(0.2)  # the SUB socket's subscription reaches the publisher
                go.set()
                yield _Run(client, runner, plant, uid, reports)
            finally:
                go.set()
                client.close()
    finally:
        plant.close()


BREAKPOINT = {"mode": 0, "once": False, "desired_status": "SKIPPED"}


def test_a_breakpoint_on_insert_pauses_the_simulation_until_released() -> None:
    with _insert_with_hook(**BREAKPOINT, position=0) as run:
        notice = _notice_keeping_alive(run.client, 240)
        assert notice[0][:2] == b"\x02N" and notice[1] == str(run.uid).encode()
        held = run.plant.now()
        assert held > 1.0  # the arm picked the gear up before it reached insert
        for _ in range(4):  # Groot2 polls; the executor's loop waits
            time.sleep(0.4)
            assert run.client.ask("S")[0][:2] == b"\x02S"
            assert run.plant.now() == held and run.runner.is_alive()
        board: Any = msgpack.unpackb(run.client.ask("B", b"main")[1])["main"]
        assert "hold(wide_gripper, gear1)" in board["world"] and board["stage"] == 0
        unlock = {"uid": run.uid, "position": 0, "desired_status": "SKIPPED", "remove_when_done": True}
        assert len(run.client.ask("U", json.dumps(unlock).encode())) == 1
        _join_keeping_alive(run.client, run.runner, 240)
        assert run.reports and run.reports[0].success, run.reports and run.reports[0].reason
        assert run.reports[0].sim_time_s > held
        assert json.loads(run.client.ask("D")[1]) == []  # remove_when_done


def test_a_breakpoint_after_insert_ticks_holds_the_running_insert_until_released() -> None:
    with _insert_with_hook(**BREAKPOINT, position=1) as run:  # after the node's tick
        notice = _notice_keeping_alive(run.client, 240)
        assert notice[0][:2] == b"\x02N" and notice[1] == str(run.uid).encode()
        held = run.plant.now()
        assert held > 1.0  # the arm picked the gear up before insert ticked
        board: Any = msgpack.unpackb(run.client.ask("B", b"main")[1])["main"]
        assert "hold(wide_gripper, gear1)" in board["world"] and board["stage"] == 0
        assert dict(decode_status(run.client.ask("S")[1]))  # Groot2's polling is answered meanwhile
        for _ in range(3):
            time.sleep(0.4)
            assert run.plant.now() == held and run.runner.is_alive()
        unlock = {"uid": run.uid, "position": 1, "desired_status": "SKIPPED", "remove_when_done": True}
        assert len(run.client.ask("U", json.dumps(unlock).encode())) == 1
        _join_keeping_alive(run.client, run.runner, 240)
        assert run.reports and run.reports[0].success, run.reports and run.reports[0].reason
        assert run.reports[0].sim_time_s > held


def test_a_replace_hook_fails_insert_once_and_the_executor_recovers() -> None:
    # replace: insert's first tick fails without running
    with _insert_with_hook(mode=1, once=True, desired_status="FAILURE", position=0) as run:
        _join_keeping_alive(run.client, run.runner, 240)
    assert run.reports and run.reports[0].success, run.reports and run.reports[0].reason
    kinds = [e.kind for e in run.reports[0].events]
    assert kinds.count("replan") == 1  # the replaced result made the stage fail once; an undisturbed run has none


def _notice_keeping_alive(client: Any, timeout_s: float) -> list[bytes]:
    """Wait for the breakpoint notice, asking for the status now and then (a heartbeat, as Groot2 does)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        notice = client.notice(1.0)
        if notice is not None:
            return notice
        client.ask("S")
    raise AssertionError(f"no breakpoint notice in {timeout_s} s")


def _join_keeping_alive(client: Any, runner: threading.Thread, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while runner.is_alive() and time.monotonic() < deadline:
        runner.join(1.0)
        client.ask("S")
    assert not runner.is_alive(), f"the run did not finish in {timeout_s} s after the release"
