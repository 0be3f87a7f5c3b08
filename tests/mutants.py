"""`make mutants`: mutation testing of the core modules, each against its own package's fast tests.

    python tests/mutants.py [MODULE_OR_GROUP ...]      # all groups when none is named
    python tests/mutants.py --report                   # the table of the last run, run nothing

A group is one package's core modules and its fast tests (``tests/<package> -m "not slow"``). Naming a
module (``bt/svr.py``) runs its group's tests on that module only. Each group has its own mutmut folder
(``mutants/<group>``, git-ignored), so a second run reuses every verdict whose function and tests are
unchanged. Equivalent mutants are listed, one line of reasoning each, in ``tests/mutants_equivalent.md``;
the rate is killed / (killed + survived), equivalents left out.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EQUIVALENT = REPO / "tests" / "mutants_equivalent.md"
GROUPS: dict[str, list[str]] = {
    "bt": [
        "bt/binding.py",
        "bt/build.py",
        "bt/checks.py",
        "bt/diagnostics.py",
        "bt/failure.py",
        "bt/model.py",
        "bt/svr.py",
        "bt/symbolic.py",
        "bt/synthesize.py",
        "bt/virtual_tick.py",
        "bt/world.py",
    ],
    "planning": ["planning/feasible.py", "planning/discourse.py", "planning/keep.py"],
    "matching": ["matching/edits.py", "matching/base.py"],
    "perception": ["perception/update_state.py"],
    "execution": ["execution/executor.py"],
    "storage": ["storage/store.py"],
    "specs": ["specs/semantics.py"],
    "flows": ["flows/plan.py", "flows/review.py"],
}
KILLED = {1, 3, 36, 24, -24, 152, 255, 37}  # a failing test, pytest's internal error, a timeout, the type check
SURVIVED = {0, 5, 33}  # the tests passed, or none of them reaches the mutated function
NOT_RUN = {None, 2}  # a partial run: counted apart, never as killed


def _mutants_dir(group: str) -> Path:
    return Path("mutants") / group


def _configure(group: str, modules: list[str]) -> None:
    """mutmut's configuration for one group (mutmut keeps it, and its state, in globals: one group a process)."""
    os.chdir(REPO)
    from mutmut import configuration

    base = configuration._load_config()
    mutants_dir = _mutants_dir(group)
    configuration._config = dataclasses.replace(
        base,
        only_mutate=modules,
        mutants_dir=mutants_dir,
        resolved_mutated_source_paths=[(REPO / mutants_dir / p).resolve() for p in base.source_paths],
        pytest_add_cli_args_test_selection=[f"tests/{group}"],
        # Test ids as they are written: pytest escapes a non-ASCII id (``[zh-\u5220\u9664]``) and then finds no
        # such test when pytest.main runs a second time in the same process (mutmut's clean run, each mutant), exits
        # 4 and mutmut counts the mutant "suspicious" (exit 35), unrun: 623 of feasible.py's 691 mutants were lost so.
        pytest_add_cli_args=[
            *base.pytest_add_cli_args,
            "-o",
            "disable_test_id_escaping_and_forfeit_all_rights_to_community_support=true",
        ],
        # Mutants are forked from a fork server, not from the process that ran the stats: that one's tests left
        # children of their own (the Prefect test server), and ForkRunner's os.wait() reaped one of them as if it
        # were a mutant (``KeyError: <pid>``, the flows run crashed). The fork server ignores children it did not fork.
        process_isolation=configuration.ProcessIsolation.FORKSERVER,
        # A mutant's time limit is (its tests' call time + this) × timeout_multiplier; the stats time only the calls,
        # not the fixtures, and a module fixture that renders a view (matching) takes seconds on 2 shared cores: with
        # mutmut's 1 s, 26 of edits.py's first 170 mutants "timed out" in the fixture, counted killed untested.
        timeout_constant=10.0,
        log_file_path=str(mutants_dir / "mutmut-debug.log"),
    )


def _run_group(group: str, modules: list[str], jobs: int) -> None:
    from mutmut.__main__ import _run

    _configure(group, modules)
    _run((), jobs)


def show(names: list[str]) -> int:
    """The diff of each named mutant (``bt.svr.x_check_svr__mutmut_3``), or of every survivor of the selection."""
    from mutmut.mutation.diff_apply import get_diff_for_mutant

    wanted = []
    for name in names:
        if "__mutmut_" in name:
            module = name.rpartition(".")[0].replace(".", "/") + ".py"
            group = next(g for g, ms in GROUPS.items() if module in ms)
            wanted.append((group, module, name, 0))
    for group, modules in _select([n for n in names if "__mutmut_" not in n] if not wanted else []).items():
        if wanted:
            break
        equivalent = _equivalent()
        for module, key, line, code in _results(group, modules):
            if code in SURVIVED and key not in equivalent:
                wanted.append((group, module, key, line))
    for group, module, name, line in wanted:
        _configure(group, GROUPS[group])
        print(f"# {name} ({module}:{line})\n{get_diff_for_mutant(name, path=module)}", flush=True)
    return 0


def _equivalent() -> dict[str, str]:
    """``mutant name`` → the reason it is equivalent, from the reviewed list."""
    found = {}
    for line in EQUIVALENT.read_text(encoding="utf-8").splitlines():
        m = re.match(r"^- `([\w.]+__mutmut_\d+)` \([^)]*\): (.+)$", line)
        if m:
            found[m.group(1)] = m.group(2)
    return found


def _results(group: str, modules: list[str]) -> list[tuple[str, str, int, int | None]]:
    """(module, mutant name, line, exit code) of each mutant of the group's modules."""
    rows = []
    for module in modules:
        meta = REPO / _mutants_dir(group) / (module + ".meta")
        if not meta.exists():
            continue
        for attempt in range(10):  # a run in progress rewrites the file now and then
            try:
                data = json.loads(meta.read_text(encoding="utf-8"))
                break
            except json.JSONDecodeError:
                if attempt == 9:
                    raise
                time.sleep(0.5)
        spans = data.get("source_span_by_key", {})
        for key, code in data["exit_code_by_key"].items():
            rows.append((module, key, spans.get(key, [0])[0], code))
    return rows


def report(selected: dict[str, list[str]], markdown: bool = False) -> int:
    equivalent = _equivalent()
    totals = [0, 0, 0, 0]

    def row(*cells: object) -> None:
        if markdown:
            print("| " + " | ".join(f"`{c}`" if str(c).endswith(".py") else str(c) for c in cells) + " |")
        else:
            print(f"{cells[0]:32} {cells[1]:>7} {cells[2]:>9} {cells[3]:>11} {cells[4]:>6} {cells[5]:>7}")

    print()
    row("module", "killed", "survived", "equivalent", "unrun", "rate")
    if markdown:
        print("| --- | ---: | ---: | ---: | ---: | ---: |")
    survivors = []
    for group, modules in selected.items():
        for module in modules:
            if not (REPO / _mutants_dir(group) / (module + ".meta")).exists():
                row(module, "-", "-", "-", "-", "not run")
                continue
            rows = _results(group, [module])
            k = s = e = o = 0
            for _m, key, line, code in rows:
                if key in equivalent:
                    e += 1
                elif code in KILLED:
                    k += 1
                elif code in SURVIVED:
                    s += 1
                    survivors.append(f"{module}:{line}  {key}")
                else:
                    o += 1  # not run yet (a partial run), a crash: counted apart
                    if code not in NOT_RUN:
                        survivors.append(f"{module}:{line}  {key}  (exit {code}: not counted)")
            rate = f"{100 * k / (k + s):.1f}%" if k + s else "-"
            row(module, k, s, e, o, rate)
            for i, n in enumerate((k, s, e, o)):
                totals[i] += n
    k, s, e, o = totals
    rate = f"{100 * k / (k + s):.1f}%" if k + s else "-"
    row("total", k, s, e, o, rate)
    if survivors and not markdown:
        print("\nsurvivors (`python tests/mutants.py --show MODULE_OR_NAME` prints their diffs):")
        print("\n".join(f"  {line}" for line in survivors))
    stale = set(equivalent) - {key for g, ms in selected.items() for _m, key, _l, _c in _results(g, ms)}
    if stale and selected == GROUPS:
        print(f"\n{len(stale)} listed equivalent mutants no longer exist: {sorted(stale)[:5]} …")
    return 0


def check_survivors(selected: dict[str, list[str]], tests: list[str] | None = None) -> int:
    """Try each survivor of the last run against the tests as they are now, without a whole run: the tests (the
    group's fast tests, or ``tests``) are copied into the group's mutants folder and run there with ``-x``, once
    per survivor, the survivor switched on as mutmut does (``MUTANT_UNDER_TEST``). The working tree is not
    touched, so this is safe beside a run. Answers whether the tests written since the run kill it; a full run
    stays the measure."""
    import shutil

    equivalent = _equivalent()
    still = 0
    for group, modules in selected.items():
        names = [
            (module, key, line)
            for module, key, line, code in _results(group, modules)
            if code in SURVIVED and key not in equivalent
        ]
        if not names:
            continue
        chosen = tests or [f"tests/{group}"]
        folder = REPO / _mutants_dir(group)
        for path in chosen:  # the tests as they are now, beside the mutated sources
            src, dst = REPO / path, folder / path
            if src.is_dir():
                shutil.copytree(src, dst, dirs_exist_ok=True)
            else:
                shutil.copy2(src, dst)
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-m", "not slow", "-p", "no:cacheprovider"]
        cmd += [
            "-p",
            "no:randomly",
            "-o",
            "disable_test_id_escaping_and_forfeit_all_rights_to_community_support=true",
            *chosen,
        ]
        env = {**os.environ, "PYTHONPATH": str(folder)}
        env.setdefault("VIDEO2BT_SHARED", str(REPO.parent / "shared"))
        if subprocess.run(cmd, cwd=folder, env=env, capture_output=True, check=False).returncode != 0:
            print(f"{group}: the tests fail without a mutant; nothing checked", flush=True)
            continue
        for module, key, line in names:
            done = subprocess.run(
                cmd, cwd=folder, env={**env, "MUTANT_UNDER_TEST": key}, capture_output=True, check=False
            )
            killed = done.returncode != 0
            still += not killed
            print(f"{'killed  ' if killed else 'survives'}  {module}:{line}  {key}", flush=True)
    print(f"{still} still survive")
    return 0


def _select(names: list[str]) -> dict[str, list[str]]:
    if not names:
        return dict(GROUPS)
    selected: dict[str, list[str]] = {}
    for name in names:
        if name in GROUPS:
            selected[name] = GROUPS[name]
            continue
        group = next((g for g, ms in GROUPS.items() if name in ms), None)
        if group is None:
            sys.exit(f"mutants: {name!r} is neither a group ({', '.join(GROUPS)}) nor one of their modules")
        selected.setdefault(group, []).append(name)
    return selected


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("modules", nargs="*", help="groups or modules (default: all)")
    parser.add_argument("--report", action="store_true", help="print the last run's table, run nothing")
    parser.add_argument("--markdown", action="store_true", help="print the table as markdown (for the README)")
    parser.add_argument("--check-survivors", action="store_true", help="try the survivors against today's tests")
    parser.add_argument("--tests", nargs="+", help="with --check-survivors: these test files or folders only")
    parser.add_argument("--show", action="store_true", help="print the diff of each named mutant or survivor")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--group", help=argparse.SUPPRESS)  # the child process of one group
    args = parser.parse_args()
    if args.group:
        _run_group(args.group, args.modules, args.jobs)
        return 0
    if args.show:
        return show(args.modules)
    selected = _select(args.modules)
    if args.check_survivors:
        return check_survivors(selected, args.tests)
    if not args.report:
        shared, link = REPO.parent / "shared", REPO / "mutants" / "shared"
        if shared.is_dir() and not link.exists():  # ../shared of each mutants/<group> copy (the menagerie, data)
            link.parent.mkdir(exist_ok=True)
            link.symlink_to(shared)
        env = {**os.environ, "PYTHONPATH": str(REPO)}
        env.setdefault("VIDEO2BT_SHARED", str(REPO.parent / "shared"))
        began = time.monotonic()
        for group, modules in selected.items():
            start = time.monotonic()
            print(f"== {group}: {' '.join(modules)} against tests/{group} (fast)", flush=True)
            cmd = [sys.executable, __file__, "--group", group, "--jobs", str(args.jobs), *modules]
            done = subprocess.run(cmd, cwd=REPO, env=env, check=False)
            print(f"== {group}: {time.monotonic() - start:.0f} s (exit {done.returncode})", flush=True)
        print(f"== all: {time.monotonic() - began:.0f} s", flush=True)
    return report(selected, args.markdown)


if __name__ == "__main__":
    sys.exit(main())
