"""A cache policy over the project code a stage can run: its module and everything that module imports.

Prefect's TASK_SOURCE hashes only the task function's own lines, but a stage's result depends on the
library code it calls. :class:`ModuleSources` hashes the source of the task's module and of every module
of this project that it imports, transitively, found by reading the import statements (``ast``) — also
the ones inside functions, since stages import their libraries lazily. Nothing is imported to find them.

Limits: a dynamic import (``importlib.import_module("x")``) is invisible, and the unit is the module, so
two stages of one module share their code key.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import sys
from dataclasses import dataclass, field
from importlib.util import find_spec
from pathlib import Path
from typing import Any

from prefect.cache_policies import CachePolicy


@functools.cache
def project_packages() -> frozenset[str]:
    """This project's top-level packages; imports of anything else (numpy, prefect …) are not followed.

    Computed, so a new package counts without a list to keep up to date: in a source checkout (a
    ``pyproject.toml`` beside the packages, editable installs included) every package folder beside
    ``tasks/``; in an installed wheel, the distribution's ``top_level.txt``.
    """
    root = Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file():
        return frozenset(p.name for p in root.iterdir() if (p / "__init__.py").is_file())
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        listed = distribution("video2bt").read_text("top_level.txt") or ""
    except PackageNotFoundError:
        listed = ""
    return frozenset(listed.split()) | {"tasks"}


@dataclass(frozen=True)
class Module:
    """A module of the project: its dotted name, its file, and whether it is a package (``__init__.py``)."""

    name: str
    path: Path
    is_package: bool


@functools.cache
def _package_root(top: str) -> Path | None:
    """The folder of a top-level package, found without importing it (None when it is not installed)."""
    try:
        spec = find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations)))


def locate(name: str, packages: frozenset[str] | None = None) -> Module | None:
    """The project module called ``name`` (``planning.interpret``), or None (not ours, or no such file)."""
    top, *rest = name.split(".")
    if top not in (project_packages() if packages is None else packages):
        return None
    root = _package_root(top)
    if root is None:
        return None
    base = root.joinpath(*rest)
    if (base / "__init__.py").is_file():
        return Module(name, base / "__init__.py", True)
    if rest and base.with_suffix(".py").is_file():
        return Module(name, base.with_suffix(".py"), False)
    return None


def _absolute(module: Module, level: int, target: str | None) -> str:
    """The absolute name of a relative import (``from .x import y`` inside ``module``)."""
    parts = module.name.split(".")
    package = parts if module.is_package else parts[:-1]
    base = package[: len(package) - (level - 1)] if level > 1 else package
    return ".".join([*base, *([target] if target else [])])


@functools.cache
def _imported_names(path: Path) -> tuple[tuple[int, str | None, tuple[str, ...]], ...]:
    """Every import statement of a file, at any depth: (level, module, imported names)."""
    tree = ast.parse(path.read_bytes(), filename=str(path))
    found: list[tuple[int, str | None, tuple[str, ...]]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(0, alias.name, ()) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            found.append((node.level, node.module, tuple(alias.name for alias in node.names)))
    return tuple(found)


def direct_imports(module: Module, packages: frozenset[str] | None = None) -> set[Module]:
    """The project modules ``module`` imports directly, with the packages above them (their
    ``__init__.py`` runs first) and the submodules a ``from package import submodule`` names."""
    out: set[Module] = set()
    for level, target, names in _imported_names(module.path):
        absolute = _absolute(module, level, target) if level else (target or "")
        candidates = [absolute, *(f"{absolute}.{n}" for n in names if n != "*")]
        for candidate in candidates:
            parts = candidate.split(".")
            for i in range(1, len(parts) + 1):
                found = locate(".".join(parts[:i]), packages)
                if found is not None:
                    out.add(found)
    out.discard(module)
    return out


def closure(root: Module, packages: frozenset[str] | None = None) -> list[Module]:
    """``root`` and every project module it imports, transitively, sorted by name."""
    seen: dict[str, Module] = {root.name: root}
    todo = [root]
    while todo:
        for found in direct_imports(todo.pop(), packages):
            if found.name not in seen:
                seen[found.name] = found
                todo.append(found)
    return [seen[name] for name in sorted(seen)]


@functools.cache
def module_sources_sha256(name: str, file: str, packages: frozenset[str] | None = None) -> str:
    """sha256 over the module ``name`` (at ``file``) and every project module it imports (names and bytes).

    Cached per process on purpose: a process runs the code it imported at start, so a source edited later
    does not change what this process computes — a new process sees the edit.
    """
    path = Path(file)
    root = Module(name, path, path.name == "__init__.py")
    digest = hashlib.sha256()
    for module in closure(root, packages):
        digest.update(module.name.encode() + b"\0")
        digest.update(hashlib.sha256(module.path.read_bytes()).digest())
    return digest.hexdigest()


def function_sources_sha256(fn: Any, packages: frozenset[str] | None = None) -> str:
    """The code key of a task function: :func:`module_sources_sha256` of the module that defines it."""
    module = sys.modules.get(fn.__module__)
    file = getattr(module, "__file__", None)
    if file is None:  # defined in a REPL or a notebook: only the function itself is known
        return hashlib.sha256(fn.__code__.co_code).hexdigest()
    return module_sources_sha256(fn.__module__, str(Path(file).resolve()), packages)


@dataclass
class ModuleSources(CachePolicy):
    """Cache key part: the sources of the task's module and of every project module it imports."""

    packages: frozenset[str] | None = field(default=None)
    """The packages whose imports are followed (None: :func:`project_packages`)."""

    def compute_key(self, task_ctx: Any, inputs: Any, flow_parameters: Any, **kwargs: Any) -> str | None:
        if task_ctx is None:
            return None
        return function_sources_sha256(task_ctx.task.fn, self.packages)
