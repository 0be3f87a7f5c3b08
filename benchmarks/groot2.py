"""What publishing to Groot2 costs the executor's tick loop. Prints one JSON object.

Runs the 5-step plan on the symbolic plant (actions take ``--ticks-per-action`` ticks, so a run is about a
thousand ticks), alternating in one process: runs without an observer, and runs with our Groot2 publisher
while a separate process plays Groot2 (status 20 Hz, transitions and blackboard 5 Hz: the blackboard is then
refreshed every tick). Reports wall time per tick of both (the fastest round), the difference, and the time
the publisher itself took on the executor's thread (``stage`` + ``ticked``; target: ≤ 5 % of the tick loop).
The XML of a new tree is made on the publisher's thread when the client asks for it.

    .venv/bin/python benchmarks/groot2.py [--rounds 5] [--ticks-per-action 60] [--mujoco]

``--mujoco`` adds one 1-step run on the simulated Panda each way, where physics dominates the loop.
"""

from __future__ import annotations

import argparse
import json
import platform
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

GROOT2 = """
import struct, sys, time, zmq
sock = zmq.Context().socket(zmq.REQ)
sock.connect("tcp://127.0.0.1:" + sys.argv[1])
def ask(kind, *body):
    sock.send_multipart([struct.pack("<BcI", 2, kind, 1), *body])
    return sock.recv_multipart()
while ask(b"T")[0] == b"error":  # "no tree yet" until the first stage starts
    time.sleep(0.01)
print("connected", flush=True)
ask(b"r", b"start")
k, tree = 0, b""
while True:
    header = ask(b"S")[0]
    if header[6:] != tree:  # a new tree (each stage): fetch it, as Groot2 does
        tree = header[6:]
        ask(b"T")
    if k % 4 == 0:
        ask(b"t"); ask(b"B", b"main")
    k += 1
    time.sleep(0.05)
"""


def main() -> None:
    """Measure, print the JSON object."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--ticks-per-action", type=int, default=60)
    parser.add_argument("--mujoco", action="store_true", help="also one 1-step run on MuJoCo each way (~15 s)")
    args = parser.parse_args()

    from bt import synthesize_plan
    from bt.groot2 import Groot2Error, Groot2Publisher
    from execution.config import ExecutorConfig
    from execution.executor import execute
    from execution.plant import Profile
    from execution.symbolic_plant import SymbolicPlant
    from specs import load_assembly, load_domain, load_scene

    domain, scene = load_domain(), load_scene()
    assembly = load_assembly("gearset_5")
    plan = synthesize_plan(assembly.steps, domain, scene)
    first_step = assembly.steps[0]  # the MuJoCo run: its first subtask alone
    config = ExecutorConfig(settle_s=0.0)

    def run(publisher: Groot2Publisher | None) -> tuple[float, int, Profile]:
        plant = SymbolicPlant(domain, scene, ticks_per_action=args.ticks_per_action)
        profile = Profile()
        start = time.perf_counter()
        report = execute(plan, plant, domain, scene, config, profile=profile, observer=publisher)
        wall = time.perf_counter() - start
        assert report.success, report.reason
        return wall, report.ticks, profile

    def mujoco(publisher: Groot2Publisher | None) -> tuple[float, int, Profile]:
        import os

        os.environ.setdefault("MUJOCO_GL", "egl")
        from execution.sim_plant import SimPlant

        one = synthesize_plan([first_step], domain, scene)
        plant = SimPlant(domain, scene, seed=0, perception="oracle")
        profile = Profile()
        try:
            start = time.perf_counter()
            report = execute(one, plant, domain, scene, profile=profile, observer=publisher)
            wall = time.perf_counter() - start
        finally:
            plant.close()
        assert report.success, report.reason
        return wall, report.ticks, profile

    publisher = None
    for _ in range(20):
        try:
            publisher = Groot2Publisher(random.randrange(20000, 60000, 2), domain=domain)
            break
        except Groot2Error:
            continue
    assert publisher is not None
    client = subprocess.Popen([sys.executable, "-c", GROOT2, str(publisher.port)], stdout=subprocess.PIPE, text=True)
    try:
        run(None)  # warm-up (imports, caches)
        run(publisher)
        assert client.stdout is not None and client.stdout.readline().strip() == "connected"
        without, with_, observer, loop, ticks = [], [], [], [], 0
        for _ in range(args.rounds):
            wall, ticks, _ = run(None)
            without.append(wall / ticks)
            wall, ticks, profile = run(publisher)
            with_.append(wall / ticks)
            observer.append(profile.seconds["observer"] / ticks)
            loop.append(wall / ticks)
        sim: dict[str, float | int] = {}
        if args.mujoco:
            wall0, ticks0, _ = mujoco(None)
            wall1, ticks1, profile = mujoco(publisher)
            sim = {
                "ticks": ticks1,
                "tick_loop_ms_without": round(1e3 * wall0 / ticks0, 3),
                "tick_loop_ms_with_publisher": round(1e3 * wall1 / ticks1, 3),
                "publisher_us_per_tick": round(1e6 * profile.seconds["observer"] / ticks1, 2),
                "publisher_pct_of_loop": round(100 * profile.seconds["observer"] / wall1, 3),
            }
    finally:
        client.kill()
        client.wait(10)
        publisher.close()
    # the fastest round of each: other processes on the machine only ever add time
    base, watched = min(without), min(with_)
    own = statistics.median(observer)
    print(
        json.dumps(
            {
                "benchmark": "groot2",
                "plan": "gearset_5 on the symbolic plant",
                "ticks_per_run": ticks,
                "rounds": args.rounds,
                "tick_loop_us_without": round(base * 1e6, 1),
                "rounds_us_without": [round(x * 1e6, 1) for x in without],
                "rounds_us_with_publisher": [round(x * 1e6, 1) for x in with_],
                "tick_loop_us_with_publisher": round(watched * 1e6, 1),
                "overhead_pct": round(100 * (watched - base) / base, 2),
                "publisher_us_per_tick": round(own * 1e6, 2),
                "publisher_pct_of_loop": round(100 * own / statistics.median(loop), 2),
                "client": "separate process: S at 20 Hz (T when the tree changes), t and B at 5 Hz",
                **({"mujoco_1_step": sim} if sim else {}),
                "target_pct": 5.0,
                "python": platform.python_version(),
            }
        )
    )


if __name__ == "__main__":
    main()
