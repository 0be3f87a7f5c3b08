"""The layout's promises: layers as import contracts, no import cycles, no machine's own paths."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import grimp

REPO = Path(__file__).resolve().parents[1]
PACKAGES = (
    "cli", "flows", "tasks", "bt", "sim", "demo", "frontend", "evidence", "matching", "perception",
    "planning", "execution", "llm", "specs", "storage", "schemas",
)  # fmt: skip


def _strongly_connected(graph: grimp.ImportGraph) -> list[set[str]]:
    """Tarjan's components of more than one module: each is an import cycle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.find_modules_directly_imported_by(v):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(component)

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return found


def test_no_import_cycles_between_our_modules() -> None:
    """Lazy (function-level) imports count too: a cycle there is still a tangle of two concerns."""
    graph = grimp.build_graph(*PACKAGES)
    assert _strongly_connected(graph) == []


def test_the_cycle_finder_sees_a_cycle(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    pkg = tmp_path / "cyc"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from cyc import b\n")
    (pkg / "b.py").write_text("from cyc import a\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert _strongly_connected(grimp.build_graph("cyc")) == [{"cyc.a", "cyc.b"}]


def test_layer_contracts_are_kept() -> None:
    """``lint-imports`` reads the contracts from pyproject.toml (cli → flows → tasks → libraries → schemas)."""
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    assert exe, "import-linter is a dev dependency"
    done = subprocess.run([exe], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-3000:]
    assert "0 broken" in done.stdout
    assert re.search(r"Contracts: [1-9]\d* kept", done.stdout)


def test_no_path_of_one_particular_machine_in_the_repository() -> None:
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True)
    pattern = re.compile(r"(?<![\w.])/(work|root|home/\w+)/")
    offenders = []
    for name in tracked.stdout.splitlines():
        path = REPO / name
        if path.suffix not in (".py", ".yaml", ".toml", ".md", ".cfg", ".txt") and path.name not in ("Makefile", "run"):
            continue
        if path.is_file() and path.resolve() != Path(__file__).resolve():
            for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                if pattern.search(line):
                    offenders.append(f"{name}:{lineno}: {line.strip()}")
    assert offenders == []
