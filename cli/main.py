"""The ``video2bt`` command line: an explicit list of command groups, one error path.

Every error raised on purpose derives from :class:`schemas.errors.Video2BTError`; it is printed as
one line (``video2bt: error: …``) with the error's exit code, never as a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from cli import bt as bt_commands
from cli import demo as demo_commands
from cli import evaluate as evaluate_commands
from cli import execute as execute_commands
from cli import franka as franka_commands
from cli import match as match_commands
from cli import media as media_commands
from cli import model as model_commands
from cli import pipeline as pipeline_commands
from cli import runs as runs_commands
from cli import server as server_commands
from cli import setup as setup_commands
from cli import sim as sim_commands
from cli import specs as specs_commands
from cli import team as team_commands
from schemas.errors import Video2BTError

COMMAND_GROUPS = (
    pipeline_commands,
    setup_commands,
    specs_commands,
    runs_commands,
    demo_commands,
    bt_commands,
    execute_commands,
    sim_commands,
    franka_commands,
    match_commands,
    media_commands,
    evaluate_commands,
    model_commands,
    server_commands,
    team_commands,
)
"""Modules that add subcommands, in help order. Add a module here to add its commands."""


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser."""
    parser = argparse.ArgumentParser(
        prog="video2bt",
        description="Narrated assembly demonstration -> verified reactive behaviour tree -> simulated Panda.",
    )
    parser.add_argument(
        "--db", metavar="PATH|URL",
        help="artifact store: a DuckDB file, or postgresql://user:password@host:port/db for a store shared by "
        "several hosts (default: $VIDEO2BT_DB or the per-user data dir)",
    )  # fmt: skip
    parser.add_argument(
        "--specs", action="append", default=[], metavar="DIR",
        help="a specs folder of your own (domains/, scenes/, assemblies/, pipelines/ …), searched for spec names "
        "before the installed specs; repeat for several (also: $VIDEO2BT_SPECS, folders separated by "
        f"{os.pathsep!r})",
    )  # fmt: skip
    parser.add_argument(
        "-v", "--verbose", action="store_true",
        help="show Prefect's logs and tracebacks on the terminal too (they always go to the run's log file)",
    )  # fmt: skip
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for group in COMMAND_GROUPS:
        group.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # a command may run itself again (cli.execute)
    if args.db:
        os.environ["VIDEO2BT_DB"] = args.db
    from flows.prefect_env import configure

    configure(capture_logs=True, verbose=args.verbose)  # before anything imports prefect or litellm
    try:
        if args.specs:
            use_specs(args.specs)
        code = args.handler(args)
    except Video2BTError as exc:
        _error_line(str(exc))
        return exc.exit_code
    except KeyboardInterrupt:
        print("video2bt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `video2bt runs | head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit's flush
        return 0
    except Exception as exc:  # a bug: still one line for the user, the traceback in the log (or shown: -v)
        from flows.team_server import as_server_error

        server = as_server_error(exc)  # a Prefect client call that the server refused, or found no server for
        if server is not None:
            _error_line(str(server))
            return server.exit_code
        if args.verbose:
            raise
        import traceback

        from flows.run_log import STREAM

        STREAM.write("".join(traceback.format_exception(exc)))
        _error_line(f"unexpected {type(exc).__name__}: {exc} (please report it)")
        return 1
    return int(code or 0)


def use_specs(folders: Sequence[str]) -> None:
    """``--specs DIR``: the folders join ``$VIDEO2BT_SPECS`` (first), the one channel by which the loader, the
    stage tasks in their worker processes and a command run again (``cli.execute``) all find them; the loader
    reads it at each call."""
    from specs.loader import SPECS_ENV, user_folders

    os.environ[SPECS_ENV] = os.pathsep.join(str(f) for f in user_folders(folders))


def _error_line(message: str) -> None:
    """The one line a failure prints, naming the log file when Prefect's lines (tracebacks) went there."""
    from flows.run_log import STREAM

    text = " ".join(message.split("\n"))
    log = STREAM.spill() if STREAM.captures() and not STREAM.verbose else None
    print(f"video2bt: error: {text}" + (f" (details: {log})" if log else ""), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
