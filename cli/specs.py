"""``video2bt specs check [PATH…]``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``specs`` group."""
    specs = sub.add_parser("specs", help="validate spec files")
    inner = specs.add_subparsers(dest="specs_command", metavar="SUBCOMMAND", required=True)
    check = inner.add_parser("check", help="validate shipped specs, or the given files")
    check.add_argument("paths", nargs="*", type=Path, help="spec files (default: every shipped spec)")
    check.add_argument("--json", action="store_true", help="print the checked files as JSON")
    check.set_defaults(handler=_check)


def _check(args: argparse.Namespace) -> int:
    from specs import check_files, shipped_files

    paths = list(args.paths) or shipped_files()
    checked = check_files(paths)
    if args.json:
        print(json.dumps({"ok": True, "checked": checked}))
    else:
        for path in checked:
            print(f"ok  {path}")
    return 0
