"""The one loader for every spec: YAML → schema, with file/line/field in every error.

A spec is named by a path or by a name. A name resolves, in order: beside the spec file that names it (the
specs folder that file sits in), in the user specs folders (``--specs DIR``, or ``$VIDEO2BT_SPECS`` read at
each call; each has the layout of ``specs/``), then in the installed ``specs/``; an unknown name's error lists
what every folder searched holds. A command that names no domain or scene works on the default pipeline's.

Schema errors come from pydantic; semantic errors (an unknown predicate in a precondition, a
skill whose relation no action achieves, an alias two objects share …) come from the checks in
:mod:`specs.semantics`. Both are reported against the YAML node they concern.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from schemas import Assembly, DisturbanceSpec, Domain, PipelineSpec, Scene
from schemas.errors import ExitCode, Video2BTError
from schemas.shapes import MeshGeometry
from specs import semantics
from specs.precedence import check_constants
from specs.yaml_lines import Loc, dotted, fields_at, line_of

SPECS_ROOT = Path(__file__).resolve().parent
"""Folder of the shipped specs (domains/, scenes/, assemblies/, disturbances/, pipelines/, prompts/)."""

KINDS: dict[str, type[BaseModel]] = {
    "domains": Domain,
    "scenes": Scene,
    "assemblies": Assembly,
    "disturbances": DisturbanceSpec,
    "pipelines": PipelineSpec,
}
"""Spec folders and the schema each holds."""

M = TypeVar("M", bound=BaseModel)

SPECS_ENV = "VIDEO2BT_SPECS"
"""Environment variable: user specs folders (``os.pathsep``-separated), searched before the installed specs."""

DEFAULT_PIPELINE = "default"
"""The pipeline whose domain and scene a command works on when it is not told (``pipelines/default.yaml``)."""


class SpecError(Video2BTError):
    """A spec file is unreadable, invalid against its schema, or semantically wrong."""

    exit_code = ExitCode.SPEC

    def __init__(self, path: Path | str, message: str, line: int | None = None, field: str = "") -> None:
        self.path = str(path)
        self.line = line
        self.field = field
        self.message = message
        where = f"{self.path}:{line}" if line else self.path
        super().__init__(f"{where}: {field + ': ' if field else ''}{message}")


def search_path(user: Sequence[str | Path] | None = None) -> tuple[Path, ...]:
    """The folders a spec name is looked up in, in order: ``user`` (else the folders in
    ``$VIDEO2BT_SPECS``, separated by ``os.pathsep``, read now), then the installed :data:`SPECS_ROOT`.

    Each folder has the layout of ``specs/`` (``domains/``, ``scenes/``, ``assemblies/`` …)."""
    given = user if user is not None else [f for f in os.environ.get(SPECS_ENV, "").split(os.pathsep) if f]
    folders: list[Path] = []
    for folder in (*(Path(f).expanduser().resolve() for f in given), SPECS_ROOT):
        if folder not in folders:
            folders.append(folder)
    return tuple(folders)


def user_folders(given: Sequence[str | Path]) -> list[Path]:
    """``--specs DIR`` folders checked (each must be a folder), absolute, followed by ``$VIDEO2BT_SPECS``'s."""
    out = []
    for folder in given:
        path = Path(folder).expanduser()
        if not path.is_dir():
            raise SpecError(path, "--specs: no such folder (give a folder with domains/, scenes/, assemblies/ …)")
        out.append(path.resolve())
    return out + [p for p in search_path()[:-1] if p not in out]


def resolve(
    kind: str, name_or_path: str | Path, search: Sequence[str | Path] | None = None, *, beside: Path | None = None
) -> Path:
    """A spec by path, or by name: in ``beside`` (the specs folder of the file that names it), then in each
    folder of :func:`search_path` (``search``: the user folders; default ``$VIDEO2BT_SPECS``), then the
    installed specs. An unknown name's error lists the names found in every folder searched."""
    if kind not in KINDS:
        raise SpecError(str(name_or_path), f"unknown spec kind {kind!r}; valid: {sorted(KINDS)}")
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        if not candidate.is_file():
            raise SpecError(candidate, "no such file")
        return candidate
    folders = search_path(search)
    if beside is not None and beside.resolve() not in folders:
        folders = (beside.resolve(), *folders)
    for folder in folders:
        found = folder / kind / f"{name_or_path}.yaml"
        if found.is_file():
            return found
    searched = "; ".join(
        f"{folder / kind}: {sorted(p.stem for p in (folder / kind).glob('*.yaml'))}" for folder in folders
    )
    raise SpecError(
        str(name_or_path),
        f"no {_singular(kind)} spec named {str(name_or_path)!r}; searched (folder: names found) {searched}"
        + ("" if len(folders) > 1 else f"; add a specs folder with --specs DIR or ${SPECS_ENV}"),
    )


def _singular(kind: str) -> str:
    """``assemblies`` → ``assembly``, ``scenes`` → ``scene``."""
    return kind[:-3] + "y" if kind.endswith("ies") else kind[:-1]


def default_name(kind: str) -> str:
    """The ``domain`` or ``scene`` of the default pipeline (``pipelines/default.yaml``, found like any spec,
    so a user's specs folder may bring its own): what a command works on when it is not told."""
    path = resolve("pipelines", DEFAULT_PIPELINE)
    data, _ = _read(path)
    field = kind[:-1]
    name = data.get(field, PipelineSpec.model_fields[field].default)
    return anchor(kind, str(name), path)


def load(path: str | Path, model: type[M]) -> M:
    """Parse ``path`` and validate it as ``model``; every failure is a :class:`SpecError`."""
    path = Path(path)
    data, root = _read(path)
    try:
        value = model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]
        loc: Loc = tuple(first["loc"])
        message = first["msg"]
        if first["type"] == "extra_forbidden":
            valid = fields_at(model, loc[:-1])
            if valid:
                message += f"; valid fields here: {valid}"
        raise SpecError(path, message, line_of(root, loc), dotted(loc)) from None
    value = _anchored(value, path)
    problems = _semantic_problems(value, path)
    if problems:
        loc, message = problems[0]
        raise SpecError(path, message, line_of(root, loc), dotted(loc))
    return value


def load_domain(name_or_path: str | Path | None = None) -> Domain:
    """The domain spec (P, C, R, A, S); None: the default pipeline's."""
    return load(resolve("domains", name_or_path or default_name("domains")), Domain)


def load_scene(name_or_path: str | Path | None = None) -> Scene:
    """The scene spec, checked against its domain; None: the default pipeline's."""
    return load(resolve("scenes", name_or_path or default_name("scenes")), Scene)


def load_assembly(name_or_path: str | Path) -> Assembly:
    """An assembly (a list of steps) checked against its scene and domain."""
    return load(resolve("assemblies", name_or_path), Assembly)


def load_pipeline(name_or_path: str | Path = DEFAULT_PIPELINE) -> PipelineSpec:
    """A pipeline spec."""
    return load(resolve("pipelines", name_or_path), PipelineSpec)


def load_disturbance(name_or_path: str | Path) -> DisturbanceSpec:
    """A disturbance spec (``I``, ``II``, ``III`` are shipped)."""
    return load(resolve("disturbances", name_or_path), DisturbanceSpec)


def _semantic_problems(value: BaseModel, path: Path) -> list[semantics.Problem]:
    """The semantic checks of ``value``, with the specs it refers to loaded from beside ``path`` first."""
    if isinstance(value, Domain):
        return semantics.check_domain(value)
    if isinstance(value, Scene):
        where = _find("domains", value.domain, path)
        if isinstance(where, str):
            return [(("domain",), where)]
        domain = load(where, Domain)
        constants = check_constants(domain, value)
        if constants:  # the domain names an object this scene lacks: the domain's line is the one to fix
            loc, message = constants[0]
            raise SpecError(where, f"{message} (read with scene {path})", line_of(_read(where)[1], loc), dotted(loc))
        return semantics.check_scene(value, domain)
    if isinstance(value, Assembly):
        where = _find("scenes", value.scene, path)
        if isinstance(where, str):
            return [(("scene",), where)]
        scene = load(where, Scene)
        return semantics.check_assembly(value, scene, _related("domains", scene.domain, where, Domain))
    if isinstance(value, PipelineSpec):
        problems = semantics.check_pipeline(value)
        for field, kind, name, model in (
            ("domain", "domains", value.domain, Domain),
            ("scene", "scenes", value.scene, Scene),
        ):
            try:
                load(related_path(kind, name, path), model)
            except SpecError as exc:
                problems.append(((field,), str(exc)))
        return problems
    return []


def pipeline_reference(name: str, pipeline_path: Path) -> str:
    """A pipeline's ``domain``/``scene`` as it is read: a relative YAML file beside the pipeline becomes its
    absolute path (a pipeline names its specs from where it lives, so a run from any folder reads the same
    files); a name, or a file not found there, stays as written."""
    candidate = Path(name)
    if candidate.suffix in (".yaml", ".yml") and not candidate.is_absolute():
        beside = pipeline_path.resolve().parent / candidate
        if beside.is_file():
            return str(beside)
    return name


def specs_root_of(path: Path) -> Path:
    """The specs folder a spec file sits in: ``DIR`` of ``DIR/scenes/x.yaml`` or ``DIR/scenes/sub/x.yaml``."""
    resolved = path.resolve()
    kind = next((p for p in resolved.parents if p.name in KINDS), resolved.parent)
    return kind.parent


def related_path(kind: str, name: str, referrer: Path) -> Path:
    """Where the spec ``name`` of ``kind`` that the spec file ``referrer`` refers to is read from (a scene's
    domain, an assembly's scene, a pipeline's scene): a relative YAML path from ``referrer``'s folder, a name
    from the specs folder ``referrer`` sits in first, then from :func:`search_path`."""
    return resolve(kind, pipeline_reference(name, referrer), beside=specs_root_of(referrer))


def anchor(kind: str, name: str, referrer: Path) -> str:
    """A reference as a later reader resolves it without ``referrer``: the name when the name alone finds the
    same file (portable), else the absolute path of the file found beside ``referrer``."""
    found = related_path(kind, name, referrer)
    if Path(name).suffix in (".yaml", ".yml") or Path(name).is_absolute():  # a file: absolute, whatever the cwd
        return name if Path(name).is_absolute() else str(found.resolve())
    try:
        if resolve(kind, name).resolve() == found.resolve():
            return name
    except SpecError:
        pass
    return str(found.resolve())


def _anchored(value: M, path: Path) -> M:
    """``value`` with its references (a pipeline's domain and scene, a scene's domain, an assembly's scene) as
    :func:`anchor` reads them; a reference that resolves nowhere stays as written (the checks report it)."""
    fields = {PipelineSpec: (("domain", "domains"), ("scene", "scenes")), Scene: (("domain", "domains"),),
              Assembly: (("scene", "scenes"),)}.get(type(value), ())  # fmt: skip
    update = {}
    for field, kind in fields:
        written = getattr(value, field)
        try:
            anchored = anchor(kind, written, path)
        except SpecError:
            continue
        if anchored != written:
            update[field] = anchored
    value = value.model_copy(update=update) if update else value
    return _meshes_anchored(value, path) if isinstance(value, Scene) else value


def _meshes_anchored(scene: M, path: Path) -> M:
    """A scene whose mesh files are absolute: a relative ``file`` is read beside the scene spec."""
    assert isinstance(scene, Scene)
    objects = []
    for obj in scene.objects:
        g = obj.geometry
        if isinstance(g, MeshGeometry) and not Path(g.file).is_absolute():
            g = g.model_copy(update={"file": str((path.resolve().parent / g.file).resolve())})
            obj = obj.model_copy(update={"geometry": g})
        objects.append(obj)
    return scene.model_copy(update={"objects": tuple(objects)})


def _find(kind: str, name: str, referrer: Path) -> Path | str:
    """:func:`related_path`, or why it found nothing (reported at the referring field of ``referrer``)."""
    try:
        return related_path(kind, name, referrer)
    except SpecError as exc:
        return exc.message


def _related(kind: str, name: str, path: Path, model: type[M]) -> M:
    """The spec ``name`` of ``kind`` that the spec at ``path`` refers to, loaded from :func:`related_path`."""
    return load(related_path(kind, name, path), model)


def assemblies_on(scene: str | Path) -> list[tuple[str, Path]]:
    """Every assembly of the search path whose scene is the file ``scene`` resolves to, as (name, file), by
    name; a user folder's assembly shadows an installed one of the same name, as :func:`resolve` does."""
    target = resolve("scenes", scene).resolve()
    found: dict[str, Path] = {}
    for folder in search_path():
        for path in sorted((folder / "assemblies").glob("*.yaml")):
            if path.stem in found:
                continue
            try:
                data, _ = _read(path)
                if related_path("scenes", str(data.get("scene", "")), path).resolve() == target:
                    found[path.stem] = path
            except SpecError:
                continue  # not this scene's (`specs check` reports it)
    return sorted(found.items())


def kind_of(path: Path) -> str:
    """The spec kind of a file, from the folder it sits in."""
    for parent in path.resolve().parents:
        if parent.name in KINDS:
            return parent.name
    raise SpecError(path, f"cannot tell the spec kind: put the file in one of {sorted(KINDS)}/")


def check_files(paths: Sequence[Path]) -> list[str]:
    """Load each file as the kind its folder names; return the loaded names (raises on the first error)."""
    loaded = []
    for path in paths:
        load(path, KINDS[kind_of(path)])
        loaded.append(str(path))
    return loaded


def shipped_files() -> list[Path]:
    """Every shipped spec file, in a stable order."""
    return folder_files(SPECS_ROOT)


def folder_files(folder: Path) -> list[Path]:
    """Every spec file of a specs folder (``DIR/domains/**/*.yaml`` … for each kind), in a stable order;
    a folder that holds none of the kinds' folders is a :class:`SpecError` naming them."""
    if not folder.is_dir():
        raise SpecError(folder, "no such folder")
    kinds = [folder / kind for kind in KINDS if (folder / kind).is_dir()]
    if not kinds:
        raise SpecError(folder, f"not a specs folder: it has none of {sorted(KINDS)}/")
    return sorted(p for d in kinds for suffix in ("*.yaml", "*.yml") for p in d.rglob(suffix) if p.is_file())


YAML_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""PyYAML's safe loader in C (libyaml) when it was built with it: the same values and marks, ~10× faster than the
Python one (a plan reads its specs a dozen times). Every reader of spec files uses it."""


def _read(path: Path) -> tuple[Any, yaml.Node | None]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(path, f"cannot read: {exc}") from None
    parser = YAML_LOADER(text)
    try:  # parsed once: the values are constructed from the node tree whose marks give file:line
        root = parser.get_single_node()
        data = None if root is None else parser.construct_document(root)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise SpecError(path, f"not valid YAML: {problem}", mark.line + 1 if mark else None) from None
    finally:
        parser.dispose()
    if not isinstance(data, dict):
        raise SpecError(path, f"expected a mapping at the top level, got {type(data).__name__}", 1)
    return data, root
