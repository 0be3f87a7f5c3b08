"""``video2bt bt synthesize|check|export``: offline BT synthesis, SVR/LCR checks, interchange formats."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

FORMATS = ("btcpp", "dot", "ascii")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``bt`` group."""
    group = sub.add_parser("bt", help="behaviour trees: synthesize, check, export")
    inner = group.add_subparsers(dest="bt_command", metavar="SUBCOMMAND", required=True)
    syn = inner.add_parser("synthesize", help="backchain a BT plan for an assembly (a YAML file or a shipped name)")
    syn.add_argument("assembly", help="assembly spec: path to YAML, or a shipped name such as gearset_5")
    syn.add_argument("--out", type=Path, help="write the plan JSON here (default: stdout)")
    syn.set_defaults(handler=_synthesize)
    check = inner.add_parser("check", help="SVR and LCR of every subtree of a plan; non-zero exit on any problem")
    check.add_argument("plan", type=Path, help="plan JSON (from `bt synthesize`)")
    check.add_argument("--json", action="store_true", help="print the full check as JSON")
    check.set_defaults(handler=_check)
    export = inner.add_parser("export", help="export a plan as BT.CPP v4 XML, Graphviz dot or ascii")
    export.add_argument("plan", type=Path, help="plan JSON")
    export.add_argument("--format", choices=FORMATS, required=True)
    export.add_argument("--out", type=Path, help="write here (default: stdout)")
    export.set_defaults(handler=_export)


def _synthesize(args: argparse.Namespace) -> int:
    from bt import synthesize_plan
    from schemas import TaskPlan
    from specs import load_assembly, load_domain, load_scene

    assembly = load_assembly(args.assembly)
    scene = load_scene(assembly.scene)
    domain = load_domain(scene.domain)
    plan = synthesize_plan(TaskPlan(subtasks=assembly.steps, source="offline"), domain, scene)
    _emit(plan.model_dump_json(indent=2) + "\n", args.out)
    if args.out:
        print(f"wrote {args.out}: {len(plan.subtrees)} subtrees for {assembly.name}")
    return 0


def _check(args: argparse.Namespace) -> int:
    from bt import check_plan

    data = _read_json(args.plan)
    domain, scene = _specs_for(data)
    result = check_plan(data, domain, scene)
    if args.json:
        print(result.model_dump_json(indent=2))
        return 0 if result.ok else 1
    for d in result.plan:
        print(f"plan  {d}")
    for stage in result.stages:
        svr = "ok" if stage.svr_ok else f"FAIL ({len(stage.svr)})"
        lcr = "ok" if stage.lcr_ok else f"FAIL ({len(stage.lcr)})"
        print(f"b{stage.index}  {stage.subtask or '?'}  SVR {svr}  LCR {lcr}")
        for d in (*stage.svr, *stage.lcr):
            print(f"    {d}")
    print(f"SVR {result.svr_rate:.0%}  LCR {result.lcr_rate:.0%}  {'ok' if result.ok else 'FAILED'}")
    return 0 if result.ok else 1


def _export(args: argparse.Namespace) -> int:
    from bt import BTError, to_ascii, to_btcpp_xml, to_dot

    plan = _load_plan(args.plan)
    if args.format == "btcpp":
        from specs import load_domain

        domain = load_domain(plan.domain)
        try:
            text = to_btcpp_xml(plan, domain)
        except BTError as exc:
            raise BTError(f"{args.plan}: {exc}") from None
    elif args.format == "dot":
        text = to_dot(plan)
    else:
        text = to_ascii(plan)
    _emit(text, args.out)
    return 0


def _read_json(path: Path) -> Any:
    from bt import BTError
    from schemas.bt import too_big, too_deep

    try:
        big = too_big(path.stat().st_size)
        if big:
            raise BTError(f"{path} {big}")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BTError(f"cannot read plan {path}: {exc}") from None
    deep = too_deep(text)
    if deep:
        raise BTError(f"{path} {deep}")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise BTError(f"{path} is not JSON: {exc}") from None


def _specs_for(data: Any) -> tuple[Any, Any]:
    from specs import load_domain, load_scene

    names = data if isinstance(data, dict) else {}
    domain, scene = names.get("domain"), names.get("scene")  # a plan without them: the default pipeline's
    return load_domain(str(domain) if domain else None), load_scene(str(scene) if scene else None)


def _load_plan(path: Path) -> Any:
    from pydantic import ValidationError

    from bt import BTError
    from schemas import BTPlan

    data = _read_json(path)
    try:
        return BTPlan.model_validate(data)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]
        where = ".".join(str(x) for x in first["loc"])
        raise BTError(f"{path} is not a BT plan: {where}: {first['msg']}") from None


def _emit(text: str, out: Path | None) -> None:
    if out is None:
        print(text, end="")
        return
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
