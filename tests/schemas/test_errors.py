"""One exit-code catalogue: every error kind takes its code from ``ExitCode`` and no two kinds share one.

A *kind* is a :class:`Video2BTError` subclass that sets ``exit_code`` in its own class body; a subclass
that does not (``AnswerInvalid`` under ``MatchError``) belongs to its parent's kind.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
from collections import defaultdict
from pathlib import Path

import pytest

from schemas.errors import MEANING, ExitCode, Video2BTError

REPO = Path(__file__).resolve().parents[2]
PACKAGES = (
    "cli", "flows", "tasks", "bt", "sim", "demo", "frontend", "evidence", "matching", "perception",
    "planning", "execution", "specs", "storage", "schemas", "llm",
)  # fmt: skip
RESERVED = {ExitCode.OK, ExitCode.USAGE, ExitCode.INTERRUPTED}
"""Codes the command uses without an error class: success, argparse's usage error, Ctrl-C."""


def _subclasses(cls: type) -> set[type]:
    found: set[type] = set()
    for sub in cls.__subclasses__():
        found |= {sub, *_subclasses(sub)}
    return found


def error_kinds() -> dict[type[Video2BTError], object]:
    """Every error kind of every package module → the ``exit_code`` its own body sets."""
    failed: list[str] = []
    for name in PACKAGES:
        package = importlib.import_module(name)
        for info in pkgutil.walk_packages(package.__path__, f"{name}.", onerror=failed.append):
            try:
                importlib.import_module(info.name)
            except Exception as exc:  # pragma: no cover - reported below
                failed.append(f"{info.name}: {type(exc).__name__}: {exc}")
    assert not failed, f"modules that do not import: {failed}"
    classes = {Video2BTError, *_subclasses(Video2BTError)}
    ours = (c for c in classes if c.__module__.split(".")[0] in PACKAGES)
    return {c: c.__dict__["exit_code"] for c in ours if "exit_code" in c.__dict__}


@pytest.fixture(scope="module")
def kinds() -> dict[type[Video2BTError], object]:
    return error_kinds()


def _name(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def test_every_kind_takes_its_code_from_the_catalogue(kinds: dict[type[Video2BTError], object]) -> None:
    loose = sorted(f"{_name(c)} = {code!r}" for c, code in kinds.items() if not isinstance(code, ExitCode))
    assert not loose, f"exit codes not taken from schemas.errors.ExitCode: {loose}"


def test_no_two_kinds_share_a_code(kinds: dict[type[Video2BTError], object]) -> None:
    by_code: dict[object, list[str]] = defaultdict(list)
    for cls, code in kinds.items():
        by_code[code].append(_name(cls))
    shared = {code: sorted(names) for code, names in by_code.items() if len(names) > 1}
    assert not shared, f"kinds sharing an exit code (give each its own ExitCode member): {shared}"


def test_no_kind_uses_a_reserved_code(kinds: dict[type[Video2BTError], object]) -> None:
    clashes = sorted(f"{_name(c)} = {code!r}" for c, code in kinds.items() if code in RESERVED)
    assert not clashes, f"codes 0, 2 (argparse usage) and 130 (Ctrl-C) are not for error classes: {clashes}"


def test_every_catalogue_entry_is_used_and_explained(kinds: dict[type[Video2BTError], object]) -> None:
    used = set(kinds.values())
    stale = sorted(c.name for c in ExitCode if c not in used and c not in RESERVED)
    assert not stale, f"ExitCode members no error class uses: {stale}"
    assert set(MEANING) == set(ExitCode)
    assert all(text and "\n" not in text for text in MEANING.values())


def test_the_readme_table_lists_every_code() -> None:
    readme = (REPO / "README.md").read_text()
    start = readme.index("Every error is one line")
    table = readme[start : readme.index("\n\n**", start)]
    listed = {int(n) for n in re.findall(r"\|\s*(\d+)\s*\|", table)}
    assert listed == {int(c) for c in ExitCode}


def test_argparse_usage_errors_exit_with_the_usage_code(capsys: pytest.CaptureFixture[str]) -> None:
    from cli.main import main

    with pytest.raises(SystemExit) as info:
        main(["no-such-command"])
    assert info.value.code == ExitCode.USAGE
    assert "usage:" in capsys.readouterr().err
