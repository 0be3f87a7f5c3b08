"""A cache policy over the contents of the files a stage reads: specs, prompts, a video's key-frame sidecar.

Prefect's INPUTS hashes a stage's arguments, and a spec argument is a name (``scene="gearset"``) or a
path: editing the file behind it changed no key, and a rerun returned results computed from the old
spec. :class:`SpecContents` hashes the bytes of each file instead, found from the task's inputs by its
:data:`Source` list, which the stage declares (:func:`tasks.conventions.stage_task`):

- :class:`SpecArg`: the spec a parameter names, plus the specs that spec refers to (a scene's domain,
  an assembly's scene, a pipeline's domain and scene), resolved the way :mod:`specs.loader` resolves them;
- :class:`PlanSpecs`: the domain and scene a plan argument names (``BTPlan.domain`` / ``.scene``);
- :class:`Shipped`: a spec the stage loads by its default name (``load_scene()``);
- :class:`Prompts`: every prompt template, only when the stage asks a model;
- :class:`Sidecar`: a file beside a path argument (the key-frame sidecar next to the video);
- :class:`Model`: the model a parameter names, a local GGUF by its contents.

Parameters named in :data:`SPEC_PARAMETERS` get a :class:`SpecArg` without being declared; a stage
declares one itself to read only part of a spec (a ``view``), e.g. transcription reads only the names.
Files are hashed on every key computation (a few small files): an edit is seen even by a long-lived
process such as ``video2bt serve``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml
from prefect.cache_policies import CachePolicy

from schemas.errors import Video2BTError
from specs.loader import YAML_LOADER

SPEC_PARAMETERS: Mapping[str, str] = MappingProxyType(
    {
        "domain": "domains",
        "scene": "scenes",
        "assembly": "assemblies",
        "disturbance": "disturbances",
        "pipeline": "pipelines",
    }
)
"""The one naming rule: a stage parameter with one of these names holds a spec name or path of that kind."""


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _resolve(kind: str, name: str | Path) -> Path | None:
    """:func:`specs.loader.resolve`, None when it cannot (the stage itself then fails with the reason)."""
    from specs.loader import SpecError, resolve

    try:
        return resolve(kind, name)
    except SpecError:
        return None


def _related(kind: str, name: str, referrer: Path) -> Path | None:
    """:func:`specs.loader.related_path`, None when it cannot (the stage itself then fails with the reason)."""
    from specs.loader import SpecError, related_path

    try:
        return related_path(kind, name, referrer)
    except SpecError:
        return None


def _field(data: Any, key: str, default: str | None = None) -> str:
    """``data[key]``; missing: ``default``, else the default pipeline's spec of that kind (as the loader does)."""
    value = data.get(key) if isinstance(data, dict) else None
    if value is None:
        value = default if default is not None else _default_name(f"{key}s")
    return str(value)


def _unnamed(field: str) -> str:
    """What a pipeline that does not name its ``field`` works on: the schema's default, as the loader reads it."""
    from schemas import PipelineSpec

    return str(PipelineSpec.model_fields[field].default)


def _default_name(kind: str) -> str:
    """:func:`specs.loader.default_name` (a stage called without its domain or scene loads that one)."""
    from specs.loader import SpecError, default_name

    try:
        return default_name(kind)
    except SpecError:
        return f"unresolved-default-{kind}"


def _references(kind: str, path: Path, data: Any) -> list[tuple[str, Path | None]]:
    """The specs a spec file refers to, where the loader would load them from when it loads this one."""
    if kind == "scenes":
        return [("domains", _related("domains", _field(data, "domain"), path))]
    if kind == "assemblies":
        scene = _related("scenes", _field(data, "scene"), path)
        refs: list[tuple[str, Path | None]] = [("scenes", scene)]
        if scene is not None:  # the loader checks an assembly against its scene's domain found beside it
            refs.append(("domains", _related("domains", _field(_yaml(scene), "domain"), path)))
        return refs
    if kind == "pipelines":  # a file beside the pipeline, or a name beside it first, as the loader reads them
        return [
            ("domains", _related("domains", _field(data, "domain", _unnamed("domain")), path)),
            ("scenes", _related("scenes", _field(data, "scene", _unnamed("scene")), path)),
        ]
    return []


def _yaml(path: Path) -> Any:
    try:
        return yaml.load(path.read_bytes(), Loader=YAML_LOADER)
    except (OSError, yaml.YAMLError):
        return None  # an unreadable spec contributes its bytes only; loading it fails in the stage


def spec_digests(kind: str, path: Path | None, label: str = "") -> list[str]:
    """``kind:sha256`` of a spec file and, recursively, of the specs it refers to (each file once)."""
    out: list[str] = []
    seen: set[Path] = set()

    def visit(kind: str, path: Path | None, label: str) -> None:
        if path is None:
            out.append(f"{kind}:unresolved:{label}")
            return
        where = path.resolve()
        if where in seen:
            return
        seen.add(where)
        try:
            data = path.read_bytes()
        except OSError:
            out.append(f"{kind}:unreadable:{label}")
            return
        out.append(f"{kind}:{_sha(data)}")
        for ref_kind, ref_path in _references(kind, path, _yaml(path)):
            visit(ref_kind, ref_path, "")

    visit(kind, path, label)
    return out


@dataclass(frozen=True)
class SpecArg:
    """The spec that parameter ``parameter`` names (or points to), of ``kind`` (``scenes`` …).

    ``view``: the part of the spec the stage reads, as bytes (then only that is hashed, and the specs it
    refers to are not); default: the file and the specs it refers to.
    """

    parameter: str
    kind: str
    view: Callable[[Path], bytes] | None = None

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        value = inputs.get(self.parameter)
        if value is None and self.kind in ("domains", "scenes"):  # the stage loads the default pipeline's
            value = _default_name(self.kind)
        if value is None:
            return []
        path = _resolve(self.kind, value)  # "none" (no disturbance) resolves to nothing, and stays stable
        if self.view is None or path is None:
            return spec_digests(self.kind, path, str(value))
        try:
            return [f"{self.kind}-view:{_sha(self.view(path))}"]
        except (Video2BTError, OSError):  # a spec the view cannot load fails in the stage, with the reason
            return [f"{self.kind}-view:unreadable:{value}"]


@dataclass(frozen=True)
class PlanSpecs:
    """The domain and scene that a plan argument (a :class:`schemas.BTPlan`) names."""

    parameter: str

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        plan = inputs.get(self.parameter)
        out: list[str] = []
        for kind, name in (("domains", getattr(plan, "domain", None)), ("scenes", getattr(plan, "scene", None))):
            if name is not None:
                out += spec_digests(kind, _resolve(kind, name), str(name))
        return out


@dataclass(frozen=True)
class Shipped:
    """A spec the stage loads by a fixed name, not from an argument (default: ``load_scene()`` → the default
    pipeline's scene)."""

    kind: str
    name: str | None = None

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        name = self.name or _default_name(self.kind)
        return spec_digests(self.kind, _resolve(self.kind, name), name)


@dataclass(frozen=True)
class Prompts:
    """Every prompt template (``specs/prompts/*.j2``), when parameter ``parameter`` names a model.

    ``offline``: the values that mean no model is asked (then the prompts are not read, nor hashed).
    """

    parameter: str
    offline: tuple[str, ...] = ("offline",)

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        if inputs.get(self.parameter) in (None, *self.offline):
            return []
        from specs import loader  # the module attribute, so that a patched specs root is seen

        return [f"prompt:{p.name}:{_sha(p.read_bytes())}" for p in sorted((loader.SPECS_ROOT / "prompts").glob("*.j2"))]


@dataclass(frozen=True)
class Sidecar:
    """A file found beside a path argument, e.g. the key-frame sidecar (``VIDEO.keyframes.yaml``).

    ``locate``: the stage's own rule for where that file is (None: there is none), so that rule has one home.
    """

    parameter: str
    locate: Callable[[str], Path | None]

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        value = inputs.get(self.parameter)
        if value is None:
            return []
        found = self.locate(str(value))
        if found is None:
            return [f"sidecar:{self.parameter}:none"]
        try:
            return [f"sidecar:{self.parameter}:{_sha(found.read_bytes())}"]
        except OSError:
            return [f"sidecar:{self.parameter}:unreadable"]


@dataclass(frozen=True)
class Model:
    """The model that parameter ``parameter`` names: the name itself, or for a local GGUF (``local:PATH``) the
    file's sha256, so that the same model found at another path (another host, a moved file) hits the cache and
    a replaced file does not. The stage lists ``parameter`` as ``uncached`` so its raw value keys nothing."""

    parameter: str

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        from llm.errors import LLMError
        from llm.local import gguf_sha256, is_local

        value = inputs.get(self.parameter)
        if not isinstance(value, str) or not is_local(value):
            return [f"model:{value}"]
        try:
            return [f"model:gguf:{gguf_sha256(value)}"]
        except (LLMError, OSError):  # no such file: the stage fails with the reason, the key stays stable
            return [f"model:unreadable:{value}"]


Source = SpecArg | PlanSpecs | Shipped | Prompts | Sidecar | Model
"""What a stage can read besides its arguments' values."""


def sources_for(parameters: Iterable[str], declared: Iterable[Source] = ()) -> tuple[Source, ...]:
    """The sources of a stage with these parameters: ``declared``, plus a :class:`SpecArg` for each
    parameter named in :data:`SPEC_PARAMETERS` that ``declared`` does not already cover."""
    declared = tuple(declared)
    covered = {s.parameter for s in declared if isinstance(s, SpecArg)}
    implied = tuple(SpecArg(p, SPEC_PARAMETERS[p]) for p in parameters if p in SPEC_PARAMETERS and p not in covered)
    return implied + declared


@dataclass
class SpecContents(CachePolicy):
    """Cache key part: the contents of every file the ``sources`` find from the task's inputs."""

    sources: tuple[Source, ...] = field(default_factory=tuple)

    def digests(self, inputs: Mapping[str, Any]) -> list[str]:
        """The ``label:sha256`` lines the key is made of (readable, for tests and debugging)."""
        return [line for source in self.sources for line in source.digests(inputs)]

    def compute_key(self, task_ctx: Any, inputs: Any, flow_parameters: Any, **kwargs: Any) -> str | None:
        lines = self.digests(inputs or {})
        return _sha("\n".join(lines).encode()) if lines else None
