"""A pipeline spec is checked whole in the loader: every backend one its stage can run, every stage the flows
read present; `specs check` names the file, line, field and the valid values."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from specs import SpecError, load_pipeline
from specs.loader import SPECS_ROOT
from specs.semantics import MATCHERS, REQUIRED_STAGES, backend_ok

DEFAULT = (SPECS_ROOT / "pipelines" / "default.yaml").read_text()


def _pipeline(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "pipelines" / "p.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(text)
    return path


def _line(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


@pytest.mark.parametrize(
    ("stage", "backend", "ok"),
    [
        ("interpret", "offline", True),
        ("interpret", "openai/gpt-4o", True),
        ("synthesize", "ollama_chat/llama3.1", True),
        ("interpret", "local:smollm2", True),
        ("interpret", "offlne", False),
        ("interpret", "gpt 4o", False),
        ("interpret", "local:", False),
        ("match", "learned", True),
        ("match", "gemini/gemini-2.0-flash", True),
        ("match", "offline", False),
        ("transcribe", "faster-whisper-base", True),
        ("transcribe", "whisper-large", False),
        ("execute", "openai/gpt-4o", False),
    ],
)
def test_backends_each_stage_can_run(stage: str, backend: str, ok: bool) -> None:
    assert backend_ok(stage, backend) is ok


def test_the_matchers_are_the_registrys() -> None:
    """specs may not import matching (layers): the copy of its names must not drift."""
    from matching.registry import MATCHERS as REGISTRY

    assert MATCHERS == REGISTRY


def test_an_unknown_backend_is_refused_at_its_line(tmp_path: Path) -> None:
    path = _pipeline(tmp_path, DEFAULT.replace("name: synthesize, backend: offline", "name: synthesize, backend: gpt4"))
    with pytest.raises(SpecError) as caught:
        load_pipeline(path)
    err = caught.value
    assert err.line == _line(path, "backend: gpt4") and err.field == "stages[4].backend"
    assert "unknown backend 'gpt4' for stage synthesize" in str(err) and "'offline'" in str(err)


@pytest.mark.parametrize("stage", REQUIRED_STAGES)
def test_a_pipeline_without_a_required_stage_is_refused(tmp_path: Path, stage: str) -> None:
    path = _pipeline(tmp_path, "".join(line for line in DEFAULT.splitlines(True) if f"name: {stage}," not in line
                                       and not line.rstrip().endswith(f"name: {stage}}}")))  # fmt: skip
    with pytest.raises(SpecError, match=f"no '{stage}' stage") as caught:
        load_pipeline(path)
    assert caught.value.line == _line(path, "stages:")


def test_specs_check_says_it_in_one_line(tmp_path: Path) -> None:
    path = _pipeline(tmp_path, DEFAULT.replace("name: match, backend: learned", "name: match, backend: learnt"))
    proc = subprocess.run([sys.executable, "-m", "cli.main", "specs", "check", str(path)], capture_output=True,
                          text=True, timeout=120)  # fmt: skip
    assert proc.returncode == SpecError.exit_code and proc.stderr.count("\n") == 1, proc.stderr
    assert f"{path}:{_line(path, 'learnt')}: stages[5].backend: unknown backend 'learnt'" in proc.stderr
    assert "'learned', 'descriptor', 'vlm', 'manual'" in proc.stderr


def test_a_match_stage_without_a_backend_says_it_needs_one(tmp_path: Path) -> None:
    """A match stage's default backend, ``offline``, is no matcher: the flow would fail at the match."""
    path = _pipeline(tmp_path, DEFAULT.replace("{name: match, backend: learned, review: auto}", "{name: match}"))
    with pytest.raises(SpecError, match=r"stage match needs a backend .*valid: 'learned'"):
        load_pipeline(path)
