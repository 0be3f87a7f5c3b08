"""BT tick speed and synthesis time. Prints one JSON object.

Ticks the extended 5-step tree ``Sequence(r_0 … r_3, b_4)`` on the symbolic world and, in the same
run, a bare py_trees tree of exactly the same shape whose leaves are py_trees' constant
behaviours (``Success``/``Failure``/``Running``, chosen so both trees visit the same nodes).
The ratio ours / bare is the per-tick overhead of our leaves and world (target: ≤ 1.5).
Scenarios: the first action of b_4 running (change_tool: the deepest visit, every guard above
it re-checked), the last action running (place: the achieved sub-units short-circuit at their
targets), and the goal already reached (only the guards and the root target).
Also: synthesis time of the 5-step plan and the time of its SVR+LCR check.

    .venv/bin/python benchmarks/bt_tick.py [--ticks 3000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from collections.abc import Callable

import py_trees
from py_trees.common import Status

BIG = 10**9


def _bare(node: py_trees.behaviour.Behaviour) -> py_trees.behaviour.Behaviour:
    """Same shape, constant leaves that return what ``node``'s leaves returned on the last tick."""
    if isinstance(node, py_trees.composites.Sequence):
        return py_trees.composites.Sequence(node.name, memory=False, children=[_bare(c) for c in node.children])
    if isinstance(node, py_trees.composites.Selector):
        return py_trees.composites.Selector(node.name, memory=False, children=[_bare(c) for c in node.children])
    leaf = {Status.FAILURE: py_trees.behaviours.Failure, Status.RUNNING: py_trees.behaviours.Running}
    return leaf.get(node.status, py_trees.behaviours.Success)(name=node.name)


def _visit(tree: py_trees.behaviour.Behaviour) -> list[tuple[str, str]]:
    """Tick once; (name, status) of every node the tick visited, in order."""
    return [(b.name, b.status.name) for b in tree.tick()]


def _per_tick(tree: py_trees.behaviour.Behaviour, ticks: int) -> float:
    tick = tree.tick_once
    start = time.perf_counter()
    for _ in range(ticks):
        tick()
    return (time.perf_counter() - start) / ticks


def _scenario(make: Callable[[], py_trees.behaviour.Behaviour], ticks: int, rounds: int) -> dict[str, float | int]:
    ours = make()
    for _ in range(50):  # reach the steady state (actions started, recovery done)
        ours.tick_once()
    bare = _bare(ours)
    seen = _visit(ours)
    assert _visit(bare) == seen, "the bare tree must visit the same nodes with the same results"
    visited = len(seen)
    t_ours, t_bare = [], []
    for _ in range(rounds):  # interleaved, best of N: the machine is shared
        t_ours.append(_per_tick(ours, ticks))
        t_bare.append(_per_tick(bare, ticks))
    best_ours, best_bare = min(t_ours), min(t_bare)
    return {
        "nodes": sum(1 for _ in ours.iterate()),
        "visited_per_tick": visited,
        "ours_ticks_per_s": round(1 / best_ours),
        "bare_ticks_per_s": round(1 / best_bare),
        "ours_us_per_tick": round(best_ours * 1e6, 1),
        "bare_us_per_tick": round(best_bare * 1e6, 1),
        "ratio": round(best_ours / best_bare, 3),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()

    from bt import SymbolicWorld, build, check_plan, extend, synthesize_plan
    from specs import load_assembly, load_domain, load_scene

    domain, scene = load_domain(), load_scene()
    steps = load_assembly("gearset_5").steps
    synth = []
    for _ in range(7):
        start = time.perf_counter()
        plan = synthesize_plan(steps, domain, scene)
        synth.append(time.perf_counter() - start)
    checks = []
    for _ in range(5):
        start = time.perf_counter()
        assert check_plan(plan, domain, scene).ok
        checks.append(time.perf_counter() - start)

    tree = extend(plan, 4, domain)

    def first_running() -> py_trees.behaviour.Behaviour:
        return build(tree, SymbolicWorld(domain, scene, plan.states[4], ticks_per_action=BIG))

    def last_running() -> py_trees.behaviour.Behaviour:
        return build(tree, SymbolicWorld(domain, scene, plan.states[4], durations={"place": BIG}))

    def satisfied() -> py_trees.behaviour.Behaviour:
        return build(tree, SymbolicWorld(domain, scene, plan.states[5]))

    scenarios = {
        "first_action_running": _scenario(first_running, args.ticks, args.rounds),
        "last_action_running": _scenario(last_running, args.ticks, args.rounds),
        "goal_reached": _scenario(satisfied, args.ticks, args.rounds),
    }
    worst = max(s["ratio"] for s in scenarios.values())
    print(
        json.dumps(
            {
                "benchmark": "bt_tick",
                "python": platform.python_version(),
                "py_trees": py_trees.version.__version__,
                "tree": "extend(gearset_5, 4) = Sequence(r_0..r_3, b_4)",
                "scenarios": scenarios,
                "worst_ratio": worst,
                "within_1_5x": worst <= 1.5,
                "synthesize_gearset_5_ms": round(statistics.median(synth) * 1e3, 2),
                "check_plan_gearset_5_ms": round(statistics.median(checks) * 1e3, 2),
            }
        )
    )


if __name__ == "__main__":
    main()
