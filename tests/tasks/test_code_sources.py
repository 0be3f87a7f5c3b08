"""A stage's code key covers its module and every project module it imports, lazy imports included."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import pytest

from tasks import code_sources
from tasks.code_sources import Module, ModuleSources, closure, module_sources_sha256, project_packages

LIBX = frozenset({"libx"})


@pytest.fixture
def libx(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A tmp package: ``stage`` imports ``helper`` only inside a function; ``helper`` imports ``deep``
    relatively at its top; ``unrelated`` is imported by nobody."""
    pkg = tmp_path / "libx"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "stage.py").write_text("import json\n\n\ndef run():\n    from libx import helper\n\n    return helper.f()\n")
    (pkg / "helper.py").write_text("from .sub import deep\n\n\ndef f():\n    return deep.VALUE\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "deep.py").write_text("from ..unrelated_base import BASE\nVALUE = BASE + 1\n")
    (pkg / "unrelated_base.py").write_text("BASE = 1\n")
    (pkg / "unrelated.py").write_text("X = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    code_sources._package_root.cache_clear()
    yield pkg
    for name in [m for m in sys.modules if m == "libx" or m.startswith("libx.")]:
        del sys.modules[name]
    code_sources._package_root.cache_clear()


def _key(pkg: Path) -> str:
    # the per-process caches are the point in production (a process runs the code it loaded); a test
    # that edits sources in one process clears them
    module_sources_sha256.cache_clear()
    code_sources._imported_names.cache_clear()
    return module_sources_sha256("libx.stage", str(pkg / "stage.py"), LIBX)


def test_closure_follows_lazy_and_relative_imports_and_stops_at_other_packages(libx: Path) -> None:
    found = [m.name for m in closure(Module("libx.stage", libx / "stage.py", False), LIBX)]
    assert found == ["libx", "libx.helper", "libx.stage", "libx.sub", "libx.sub.deep", "libx.unrelated_base"]


def test_key_changes_when_a_lazily_imported_module_changes(libx: Path) -> None:
    before = _key(libx)
    assert _key(libx) == before
    (libx / "helper.py").write_text((libx / "helper.py").read_text() + "# edited\n")
    after_helper = _key(libx)
    assert after_helper != before
    (libx / "sub" / "deep.py").write_text("from ..unrelated_base import BASE\nVALUE = BASE + 2\n")
    assert _key(libx) not in (before, after_helper)


def test_key_ignores_modules_the_stage_does_not_import(libx: Path) -> None:
    before = _key(libx)
    (libx / "unrelated.py").write_text("X = 2\n")
    assert _key(libx) == before


def test_policy_keys_on_the_task_functions_module(libx: Path) -> None:
    import importlib

    stage = importlib.import_module("libx.stage")
    policy = ModuleSources(packages=LIBX)
    ctx = SimpleNamespace(task=SimpleNamespace(fn=stage.run))
    module_sources_sha256.cache_clear()
    before = policy.compute_key(ctx, {}, {})
    assert before == _key(libx)
    (libx / "sub" / "deep.py").write_text("VALUE = 3\n")
    module_sources_sha256.cache_clear()
    code_sources._imported_names.cache_clear()
    assert policy.compute_key(ctx, {}, {}) != before
    assert policy.compute_key(None, {}, {}) is None


def test_project_packages_are_found_not_listed() -> None:
    found = project_packages()
    assert {"tasks", "flows", "planning", "frontend", "schemas", "specs"} <= found
    assert not {"numpy", "prefect", "tests", "benchmarks"} & found


def test_stage_modules_import_what_they_call_and_no_more() -> None:
    import tasks.interpret
    import tasks.keyframes

    def names(module: object) -> set[str]:
        file = Path(module.__file__)  # type: ignore[attr-defined]
        return {m.name for m in closure(Module(module.__name__, file, False))}  # type: ignore[attr-defined]

    interpret = names(tasks.interpret)
    assert {"planning.interpret", "planning.model", "planning.refine", "specs.loader"} <= interpret  # lazy imports
    assert not any(n.startswith(("execution", "sim.")) for n in interpret)
    keyframes = names(tasks.keyframes)
    assert "frontend.keyframes" in keyframes
    assert not any(n.startswith(("evidence", "planning")) for n in keyframes)
