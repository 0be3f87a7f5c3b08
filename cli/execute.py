"""``video2bt execute PLAN.json`` and ``video2bt eval execution`` (the execution study, RQ3).

``register(sub)`` adds ``execute``; :func:`register_eval` adds ``execution`` to the ``eval`` group that
:mod:`cli.evaluate` makes. Handlers import the heavy parts; the flow process is the only DuckDB writer.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from cli.preflight import require_robot
from cli.targets import add_pipeline_argument, use_specs_beside

if TYPE_CHECKING:
    from schemas.execution import M1

DISTURBANCES = ("none", "I", "II", "III")
PERCEPTIONS = ("runtime", "oracle")
ROBOT_KINDS = ("mujoco", "franka")
M1_KINDS = ("depth", "segmentation")
"""``schemas.execution.M1_CHOICES`` (repeated here: building the parser imports no schema)."""


def add_m1_argument(p: argparse.ArgumentParser) -> None:
    """``--m1 depth|segmentation`` (and the deprecated ``--camera-only``, which is ``--m1 depth``)."""
    p.add_argument(
        "--m1", choices=M1_KINDS, default=None,
        help="where runtime perception's masks come from: depth (the camera's depth image alone, as on hardware) "
        "or segmentation (default until depth meets the execution study's bars: the renderer's segmentation "
        "buffer plus seeded errors)",
    )  # fmt: skip
    p.add_argument("--camera-only", action="store_true", help="deprecated: the same as --m1 depth")


def m1_from(args: argparse.Namespace) -> M1:
    """The M1 the arguments name (``schemas.execution.DEFAULT_M1`` when none); ``--camera-only`` is ``--m1 depth``
    with a deprecation note, and clashes with ``--m1 segmentation``; an M1 named for oracle perception is refused."""
    from execution.errors import ExecutionError
    from schemas.execution import DEFAULT_M1

    chosen = cast("M1 | None", args.m1)
    if getattr(args, "camera_only", False):
        if chosen == "segmentation":
            raise ExecutionError("--camera-only means --m1 depth: it cannot go with --m1 segmentation")
        print("video2bt: --camera-only is deprecated: say --m1 depth", file=sys.stderr)
        chosen = "depth"
    perception = getattr(args, "perception", "runtime")
    if chosen is not None and perception != "runtime":
        raise ExecutionError(f"--m1 {chosen} is runtime perception's; --perception {perception} has no M1")
    return chosen or DEFAULT_M1


def add_robot_arguments(p: argparse.ArgumentParser, *, host_help: str) -> None:
    """``--robot``, ``--host``, ``--simulated``, ``--control-port``: which robot the plan runs on."""
    p.add_argument(
        "--robot", choices=ROBOT_KINDS, help="mujoco: the simulated Panda (default); franka: an FR3 via franky"
    )
    p.add_argument("--host", help=host_help)
    p.add_argument(
        "--simulated", action="store_true", help="the host is `video2bt franka-sim` (real-time checks off, its camera)"
    )
    p.add_argument("--control-port", type=int, default=1339, help="franka-sim's control channel (default: 1339)")
    p.add_argument("--camera-calibration", type=Path, help="a real FR3 cell: the RealSense's pose file (README)")
    add_m1_argument(p)


def add_groot2_argument(p: argparse.ArgumentParser) -> None:
    """``--groot2 [[ADDRESS:]PORT]``: publish the running tree for Groot2 (default 127.0.0.1:1667)."""
    p.add_argument(
        "--groot2", nargs="?", const="1667", metavar="PORT",
        help="watch the running tree live in Groot2: serve it on 127.0.0.1:PORT and PORT+1 (default 1667; "
        "ADDRESS:PORT binds another address)",
    )  # fmt: skip


def robot_from(args: argparse.Namespace, *, host_required: bool = True) -> Any:
    """The :class:`schemas.RobotSpec` the arguments name (None: the simulated Panda, or the pipeline spec's)."""
    from execution.errors import ExecutionError
    from schemas import RobotSpec

    if args.robot != "franka":
        if args.host or args.simulated or args.camera_calibration:
            raise ExecutionError("--host, --simulated and --camera-calibration are for --robot franka")
        return None
    calibration = args.camera_calibration
    if calibration is not None and not calibration.is_file():
        raise ExecutionError(f"--camera-calibration {calibration}: no such file")
    if not args.host and host_required:
        raise ExecutionError(
            "--robot franka needs --host: the FR3's FCI address, or 127.0.0.1 --simulated for `video2bt franka-sim`"
        )
    return RobotSpec(
        kind="franka", host=args.host or "127.0.0.1", simulated=args.simulated or not args.host,
        control_port=args.control_port,
        camera_calibration=str(calibration.resolve()) if calibration is not None else None,
    )  # fmt: skip


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``execute``."""
    ex = sub.add_parser("execute", help="run a BT plan on the simulated Panda (or an FR3) with reactive recovery")
    ex.add_argument(
        "plan", type=Path,
        help="BT plan JSON (from `video2bt bt synthesize`), or an assembly name or YAML: its scene and domain "
        "come from the assembly",
    )  # fmt: skip
    ex.add_argument("--disturbance", choices=DISTURBANCES, default="none", help="disturbance type (default: none)")
    ex.add_argument("--seed", type=int, default=0, help="trial seed: perception noise and disturbance (default: 0)")
    ex.add_argument("--video", type=Path, help="write the robot camera as MP4 here")
    ex.add_argument("--no-recovery", action="store_true", help="the ablation: no rollback/replan, no state update")
    ex.add_argument("--perception", choices=PERCEPTIONS, default="runtime", help="perception backend")
    ex.add_argument("--tick-hz", type=float, default=10.0, help="BT tick rate f (default: 10)")
    ex.add_argument("--json", action="store_true", help="print the report as JSON")
    ex.add_argument(
        "--unchecked", action="store_true",
        help="run a plan that fails `bt check` (SVR/LCR) anyway; the stored run records that it was",
    )  # fmt: skip
    add_robot_arguments(ex, host_help="--robot franka: the FR3's address (127.0.0.1 with --simulated for franka-sim)")
    add_groot2_argument(ex)
    ex.set_defaults(handler=_execute)


def register_eval(eval_sub: argparse._SubParsersAction) -> None:
    """Add ``execution`` to an ``eval`` group's subparsers."""
    p = eval_sub.add_parser("execution", help="execution study: 1/3/5 subtasks x disturbances x seeds + ablation")
    p.add_argument("--trials", type=int, default=15, help="seeds per cell (default: 15)")
    p.add_argument("--seed", type=int, default=0, help="first seed (default: 0)")
    add_pipeline_argument(
        p, help="pipeline spec name or path: its domain, scene and that scene's assemblies (default: default)"
    )
    p.add_argument(
        "--subtasks", help="assembly sizes, comma-separated (default: every size the pipeline's scene has, e.g. 1,3,5)"
    )
    p.add_argument("--workers", type=int, default=2, help="parallel trial processes (default: 2)")
    p.add_argument("--perception", choices=PERCEPTIONS, default="runtime", help="perception backend")
    p.add_argument("--out", type=Path, default=Path("execution_study"), help="folder for the JSON and the figure")
    p.add_argument("--fresh", action="store_true", help="ignore cached trial results")
    p.add_argument("--json", action="store_true", help='print {"cells": [...], "figure": "...png"}')
    p.add_argument("--disturbances", default="none,I,II,III", help="cells to run, comma-separated (default: all)")
    p.add_argument(
        "--ablation", action=argparse.BooleanOptionalAction, default=None,
        help="add the ablation without recovery (default: on for mujoco, off for franka)",
    )  # fmt: skip
    add_robot_arguments(
        p, host_help="--robot franka: a running `video2bt franka-sim` (default: start one in a private network "
        "namespace, which needs root)",
    )  # fmt: skip
    p.set_defaults(handler=_eval_execution)


def _load_plan(arg: Path) -> Any:
    from execution.errors import ExecutionError
    from schemas import BTPlan

    if arg.suffix == ".json":
        if not arg.is_file():
            raise ExecutionError(f"no plan file {arg}")
        from schemas.bt import too_big, too_deep

        big = too_big(arg.stat().st_size)
        if big:
            raise ExecutionError(f"{arg} {big}")
        text = arg.read_text(encoding="utf-8", errors="replace")
        deep = too_deep(text)
        if deep:
            raise ExecutionError(f"{arg} {deep}")
        try:
            return BTPlan.model_validate_json(text)
        except ValueError as exc:
            raise ExecutionError(f"{arg} is not a BT plan: {str(exc).splitlines()[0]}") from None
    from bt.synthesize import synthesize_plan
    from cli.targets import use_specs_beside
    from specs import load_assembly, load_domain, load_scene

    use_specs_beside(arg)  # the plan names its scene and domain: the executor must find them where these were
    assembly = load_assembly(arg)
    scene = load_scene(assembly.scene)
    return synthesize_plan(assembly.steps, load_domain(scene.domain), scene)


def _execute(args: argparse.Namespace) -> int:
    from execution.errors import ExecutionError

    robot = robot_from(args)
    m1 = m1_from(args)
    if robot is not None and robot.kind == "franka" and not robot.simulated and args.m1 == "segmentation":
        raise ExecutionError("--m1 segmentation reads a simulator's segmentation: a real cell has only --m1 depth")
    if robot is not None and (args.video or args.perception != "runtime"):
        raise ExecutionError("--video and --perception oracle are the MuJoCo plant's; the FR3 has its own camera")
    if robot is None:
        require_robot()
    groot2 = groot2_from(args)
    from flows.prefect_env import configure

    configure()
    from prefect import flow

    from schemas import ExecutionReport
    from storage import Store
    from tasks.execute import execute_stage

    plan = _load_plan(args.plan)
    checked = _checked(plan, args.plan, unchecked=args.unchecked)
    inputs = {
        "plan": str(args.plan),
        "checked": checked,
        "disturbance": args.disturbance,
        "seed": args.seed,
        "recovery": not args.no_recovery,
        "perception": args.perception,
        "m1": m1,
        "robot": robot.model_dump() if robot is not None else "mujoco",
    }

    @flow(name="execute")
    def run() -> ExecutionReport:
        return execute_stage.with_options(refresh_cache=True)(
            plan,
            disturbance=args.disturbance,
            seed=args.seed,
            recovery=not args.no_recovery,
            video=str(args.video) if args.video else None,
            perception=args.perception,
            tick_hz=args.tick_hz,
            robot=robot,
            groot2=groot2,
            m1=m1,
        )

    with Store() as store:
        run_id = store.start_run("execute", inputs)
        try:
            report = run()
        except BaseException as exc:
            store.finish_run(run_id, "failed", str(exc))
            raise
        store.save_execution(run_id, f"{args.disturbance}-s{args.seed}", report)
        store.finish_run(run_id, "completed" if report.success else "failed", report.reason or None)
    if args.json:
        print(report.model_dump_json(indent=2))
        return 0 if report.success else 1
    _print_report(report, run_id)
    return 0 if report.success else 1


def _checked(plan: Any, source: Path, *, unchecked: bool) -> str:
    """``bt check`` before a robot moves: a plan that fails its syntax (SVR) or logic (LCR) checks runs only with
    ``--unchecked``; returns what the stored run records ("ok", or "unchecked: …")."""
    from bt import check_plan
    from execution.errors import ExecutionError
    from specs import load_domain, load_scene

    result = check_plan(plan, load_domain(plan.domain), load_scene(plan.scene))
    if result.ok:
        return "ok"
    found = [str(d) for d in result.diagnostics]
    shown = "; ".join(found[:3]) + (f"; … {len(found) - 3} more" if len(found) > 3 else "")
    if not unchecked:
        raise ExecutionError(
            f"{source} fails its checks (SVR {result.svr_rate:.0%}, LCR {result.lcr_rate:.0%}): {shown}. "
            f"See `video2bt bt check {source}`; pass --unchecked to run it anyway"
        )
    print(f"video2bt: running an unchecked plan ({len(found)} check failures): {shown}", file=sys.stderr)
    return f"unchecked: {len(found)} check failures"


def groot2_from(args: argparse.Namespace) -> str | None:
    """``--groot2`` checked before anything heavy starts (a bad port fails at once)."""
    if getattr(args, "groot2", None) is None:
        return None
    from bt.groot2 import parse_address

    address, port = parse_address(args.groot2)
    return f"{address}:{port}"


def _print_report(report: Any, run_id: str) -> None:
    drr = "-" if report.drr is None else f"{report.drr:.0%}"
    print(f"{'SUCCESS' if report.success else 'FAILURE'}  TS {report.ts:.0f}  CR {report.cr:.0%}  DRR {drr}")
    print(f"  {report.completed}/{report.subtasks} subtasks, {report.disturbances} disturbance(s), "
          f"{report.recovered} recovered; {report.ticks} ticks, {report.sim_time_s:.1f} s simulated, "
          f"{report.wall_time_s:.1f} s wall")  # fmt: skip
    if report.reason:
        print(f"  reason: {report.reason}")
    for e in report.events:
        if e.kind in ("stage", "disturbance", "recovery", "replan", "rollback", "failure"):
            print(f"  {e.t:7.2f}s  {e.kind:<11} {e.detail}")
    if report.video:
        print(f"  video: {report.video}")
    print(f"  stored as run {run_id}")


def _eval_execution(args: argparse.Namespace) -> int:
    from execution.errors import ExecutionError

    robot = robot_from(args, host_required=False)
    if robot is None:
        require_robot()
        return _study(args, None)
    if args.host:
        return _study(args, robot)
    from sim import netns

    if not netns.inside():
        why = netns.can_isolate()
        if why is not None:
            raise ExecutionError(
                f"--robot franka without --host starts the simulator in a private network namespace, but {why}; "
                "start `video2bt franka-sim` yourself and pass --host 127.0.0.1 --simulated"
            )
        print("video2bt: running the study in a private network namespace with its own franka-sim", file=sys.stderr)
        return netns.run_isolated([sys.executable, "-m", "cli.main", *args.argv])
    netns.loopback_up()
    from cli.targets import scene_name

    with netns.simulator(scene_name(args), control_port=args.control_port) as ready:
        print(f"video2bt: {ready}", file=sys.stderr, flush=True)
        return _study(args, robot)


def _study(args: argparse.Namespace, robot: Any) -> int:
    from flows.prefect_env import configure

    configure()
    from execution.errors import ExecutionError
    from execution.study import DISTURBANCES, assemblies_for
    from specs import load_pipeline

    use_specs_beside(args.pipeline)  # a pipeline file's own specs folder holds its assemblies
    named = assemblies_for(load_pipeline(args.pipeline).scene)
    try:
        sizes = tuple(int(x) for x in (args.subtasks or ",".join(map(str, named))).split(",") if x.strip())
    except ValueError:
        raise ExecutionError(f"--subtasks must be numbers like 1,3,5, got {args.subtasks!r}") from None
    bad = [n for n in sizes if n not in named]
    if bad or not sizes or args.trials < 1:
        raise ExecutionError(
            f"--subtasks {bad or args.subtasks!r}: the pipeline {args.pipeline!r} has assemblies of "
            f"{sorted(named)} subtasks {named}; or --trials < 1"
        )
    cells = tuple(d.strip() for d in args.disturbances.split(",") if d.strip())
    unknown = [d for d in cells if d not in DISTURBANCES]
    if unknown or not cells:
        raise ExecutionError(f"--disturbances {unknown or args.disturbances!r}: valid are {list(DISTURBANCES)}")
    ablation = args.ablation if args.ablation is not None else robot is None
    m1 = m1_from(args)
    from execution import study
    from flows.execution_study import run_study
    from specs.loader import DEFAULT_PIPELINE
    from storage import Store

    inputs = {
        "trials": args.trials, "seed": args.seed, "subtasks": list(sizes), "perception": args.perception, "m1": m1,
        "disturbances": list(cells), "ablation": ablation, "robot": robot.model_dump() if robot else "mujoco",
    } | ({"pipeline": args.pipeline} if args.pipeline != DEFAULT_PIPELINE else {})  # fmt: skip
    with Store() as store:
        run_id = store.start_run("eval-execution", inputs)
        try:
            results, wall = run_study(
                args.trials, first_seed=args.seed, subtasks=sizes, workers=args.workers,
                perception=args.perception, fresh=args.fresh, disturbances=cells, ablation=ablation, robot=robot,
                pipeline=args.pipeline, m1=m1,
            )  # fmt: skip
        except BaseException as exc:
            store.finish_run(run_id, "failed", str(exc))
            raise
        for spec, report in results:
            store.save_execution(run_id, spec.name, report)
        rows = study.cells(results)
        out = args.out
        perception = study.perception_record(args.perception, m1)
        json_path = study.write_json(out / "execution_study.json", rows, results, perception)
        png = study.figure(out / "execution_study.png", rows, results)
        store.save_metrics(run_id, {"wall_time_s": (wall, "s"), "trials": (float(len(results)), "count")})
        store.finish_run(run_id, "completed")
    if args.json:
        robot_name = robot.describe() if robot is not None else "the simulated Panda (MuJoCo)"
        print(json.dumps({"robot": robot_name, "perception": perception, "cells": [c.model_dump() for c in rows],
                          "figure": str(png), "wall_time_s": round(wall, 1)}))  # fmt: skip
        return 0
    print(study.table(rows))
    print(f"\n{len(results)} trials in {wall / 60:.1f} min wall; every trial: {json_path}; figure: {png}")
    print(f"stored as run {run_id}", file=sys.stderr)
    return 0
