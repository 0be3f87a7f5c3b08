"""The audit of issue 19 (items 4-6) as a table: each row runs the real CLI on one hostile or careless input
and checks its exit code, its one ``video2bt: error:`` line (no traceback, no Prefect log line on the
terminal) and what the store holds afterwards (nothing, or one run that ended cleanly: never a half-stored
run). The serve rows (item 5) are in ``tests/flows/test_serve_failures.py``: they need a served deployment.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from specs.loader import SPECS_ROOT
from storage import Store

_SPEAKS = {
    # a demonstration in a language video2bt does not understand: Whisper is sure it is French
    "fr": "D'abord, je mets le grand engrenage sur l'arbre de gauche. Ensuite, la double roue dentée va sur "
    "l'arbre du milieu. Enfin, je pose la plaque de couverture sur la plaque de base.",
    # Whisper's best guess for this Russian is English, at p ~ 0.14: accepted as English before the bound
    "ru": "Сначала я надеваю большую шестерню на левый вал. Затем двойная шестерня идёт на средний вал. "
    "Наконец, я кладу крышку на основание.",
}


@dataclass(frozen=True)
class Case:
    """One audited input: the command (``{name}`` is an input made by :func:`inputs`), what it must exit
    with and say, and what the store must hold after it."""

    id: str
    argv: tuple[str, ...]
    code: int
    says: tuple[str, ...]
    runs: str = "none"
    """``none``: no run stored; ``failed`` / ``completed``: exactly one plan run, ended that way."""
    stages: tuple[str, ...] = ()
    """The stages with stored artifacts (exactly these)."""
    needs: tuple[str, ...] = field(default=())
    """Tools the row's input needs (``espeak-ng``, ``shared``)."""


CASES = (
    # item 4: one line, always
    Case("flow-fails-one-line", ("plan", "{text_as_mp4}"), 41, ("not an audio or video file",), "failed"),
    Case("specs-unknown-backend", ("specs", "check", "{bad_backend}"), 9,
         ("bad_backend.yaml:", "stages[3].backend", "unknown backend 'offlne'", "valid: 'offline'")),
    Case("specs-no-interpret", ("specs", "check", "{no_interpret}"), 9,
         ("no_interpret.yaml:", "stages: no 'interpret' stage", "every pipeline names")),
    Case("plan-pipeline-no-interpret", ("plan", "{text_as_mp4}", "--pipeline", "{no_interpret}"), 9,
         ("no 'interpret' stage",)),
    Case("bt-export-unknown-action", ("bt", "export", "{unknown_action}", "--format", "btcpp"), 10,
         ("unknown_action.json: action 'teleport' is not in the domain", "valid: ['change_tool'")),
    # item 6: audio and languages
    Case("plan-audio-only", ("plan", "{wav}"), 0, (), "completed",
         ("transcribe", "keyframes", "interpret", "synthesize"), ("shared",)),
    Case("plan-audio-at", ("plan", "{wav}", "--at", "1.5"), 45, ("is audio only", "drop --at"), "failed",
         ("transcribe",), ("shared",)),
    Case("plan-french", ("plan", "{fr}"), 46,
         ("sounds like 'fr'", "supported languages: en, de, zh", "--language"), "failed", (), ("espeak-ng",)),
    Case("plan-unsure-language", ("plan", "{ru}"), 46,
         ("cannot tell the narration's language", "supported languages: en, de, zh", "--language"), "failed", (),
         ("espeak-ng",)),
)  # fmt: skip


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    """One Prefect server for the module's flows (an ephemeral one per command costs seconds each)."""
    from flows.server import ensure_server, free_port

    saved = os.environ.pop("PREFECT_API_URL", None)
    srv = ensure_server(port=free_port(), timeout_s=180)
    os.environ.pop("PREFECT_API_URL", None)  # only the commands below talk to it
    if saved is not None:
        os.environ["PREFECT_API_URL"] = saved
    try:
        yield srv.url
    finally:
        srv.stop()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Every input the rows name (those that need an absent tool are left out)."""
    tmp = tmp_path_factory.mktemp("audit")
    out: dict[str, Path] = {}
    out["text_as_mp4"] = tmp / "notes.mp4"
    out["text_as_mp4"].write_text("this is a text file with a video's name\n")
    default = (SPECS_ROOT / "pipelines" / "default.yaml").read_text()
    pipelines = tmp / "specs" / "pipelines"
    pipelines.mkdir(parents=True)
    out["bad_backend"] = pipelines / "bad_backend.yaml"
    out["bad_backend"].write_text(
        default.replace("name: interpret, backend: offline", "name: interpret, backend: offlne")
    )
    out["no_interpret"] = pipelines / "no_interpret.yaml"
    out["no_interpret"].write_text("".join(line for line in default.splitlines(True) if "name: interpret" not in line))
    plan = subprocess.run([sys.executable, "-m", "cli.main", "bt", "synthesize", "gearset_1"],
                          capture_output=True, text=True, timeout=120, check=True).stdout  # fmt: skip
    out["unknown_action"] = tmp / "unknown_action.json"
    out["unknown_action"].write_text(plan.replace('"action": "change_tool"', '"action": "teleport"'))
    shared = Path(__file__).resolve().parents[2].parent / "shared" / "narrations" / "demo_01.wav"
    if shared.is_file():
        out["wav"] = tmp / "narration only.wav"  # a space in the name, as users have
        shutil.copy(shared, out["wav"])
    if shutil.which("espeak-ng"):
        for lang, text in _SPEAKS.items():
            out[lang] = tmp / f"{lang}.wav"
            subprocess.run(["espeak-ng", "-v", lang, "-w", str(out[lang]), text], check=True, timeout=60)
    return out


def _argv(case: Case, inputs: dict[str, Path]) -> list[str]:
    missing = [n for n in case.needs if n == "espeak-ng" and not shutil.which(n)]
    missing += [n for n in case.needs if n == "shared" and "wav" not in inputs]
    if missing:
        pytest.skip(f"{case.id} needs {missing}")
    return [re.sub(r"\{(\w+)\}", lambda m: str(inputs[m.group(1)]), a) for a in case.argv]


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_audit(case: Case, inputs: dict[str, Path], server: str, tmp_path: Path) -> None:
    db = tmp_path / "store.duckdb"
    env = {**os.environ, "VIDEO2BT_DB": str(db), "PREFECT_API_URL": server}
    proc = subprocess.run([sys.executable, "-m", "cli.main", *_argv(case, inputs)], capture_output=True, text=True,
                          env=env, timeout=600, cwd=tmp_path)  # fmt: skip
    assert proc.returncode == case.code, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("video2bt: error:")]
    assert len(errors) == (1 if case.code else 0), proc.stderr
    assert "Traceback" not in proc.stderr and " | ERROR " not in proc.stderr, proc.stderr
    for fragment in case.says:
        assert fragment in errors[0], (fragment, errors[0])
    if case.runs == "none":
        assert not db.exists() or not Store(db, read_only=True).runs()
        return
    with Store(db, read_only=True) as store:
        runs = store.runs()
        assert [r.status for r in runs] == [case.runs], runs
        stored = {a.stage for a in store.artifacts(runs[0].id)}
        keyframes = store.artifact(runs[0].id, "keyframes", "keyframes").json() if "keyframes" in stored else None
    assert stored == set(case.stages), stored
    if case.id == "plan-audio-only":  # no key frames, no visual evidence, a plan from the words alone
        assert keyframes == [] and "evidence" not in stored and "subtasks:" in proc.stdout
    if case.code:  # the tracebacks Prefect logged are in the run's log file, which the line names
        log = Path(errors[0].rsplit("(details: ", 1)[1].rstrip(")"))
        assert log == db.parent / "logs" / f"{runs[0].id}.log" and "Traceback" in log.read_text()


@pytest.mark.slow
def test_verbose_shows_what_the_log_keeps(inputs: dict[str, Path], server: str, tmp_path: Path) -> None:
    """``--verbose`` puts Prefect's lines and tracebacks back on the terminal (and the line names no file)."""
    env = {**os.environ, "VIDEO2BT_DB": str(tmp_path / "v.duckdb"), "PREFECT_API_URL": server}
    proc = subprocess.run([sys.executable, "-m", "cli.main", "--verbose", "plan", str(inputs["text_as_mp4"])],
                          capture_output=True, text=True, env=env, timeout=600)  # fmt: skip
    assert proc.returncode == 41
    assert "Traceback" in proc.stderr and "NotMediaError" in proc.stderr
    assert proc.stderr.rstrip().splitlines()[-1].startswith("video2bt: error:")
    assert "(details:" not in proc.stderr


def test_a_bug_is_one_line_too(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An exception no code raised on purpose still ends in one line (exit 1); its traceback is in the log."""
    import cli.specs
    from cli.main import main

    def broken(args: object) -> int:
        raise RuntimeError("boom")

    monkeypatch.setenv("VIDEO2BT_DB", str(tmp_path / "bug.duckdb"))
    monkeypatch.setattr(cli.specs, "_check", broken)
    assert main(["specs", "check"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("video2bt: error: unexpected RuntimeError: boom"), err
    assert "Traceback" not in err
    log = Path(err.rsplit("(details: ", 1)[1].strip().rstrip(")"))
    assert "RuntimeError: boom" in log.read_text() and "Traceback" in log.read_text()
