"""Commands that need the robot say so at once, in one line, when the Panda model cannot be had."""

from __future__ import annotations

import socket
import time
import urllib.error
from pathlib import Path

import pytest

from cli.main import main
from schemas.errors import ExitCode


@pytest.fixture
def no_panda(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """No MENAGERIE_ROOT, no ../shared, an empty package cache and a network that is down."""
    from mujoco_menagerie import _cache

    from sim import menagerie

    def offline(*args: object, **kwargs: object) -> object:
        raise urllib.error.URLError(socket.gaierror(-3, "Temporary failure in name resolution"))

    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(menagerie, "SHARED_MENAGERIE", tmp_path / "no-shared" / "menagerie")
    monkeypatch.setattr(_cache.urllib.request, "urlopen", offline)
    monkeypatch.setattr(_cache.time, "sleep", lambda s: None)
    return tmp_path


@pytest.mark.parametrize(
    "argv",
    [
        ["demo", "--out", "{tmp}/demo"],
        ["run", "{video}", "--out", "{tmp}/run"],
        ["execute", "gearset_1"],
        ["match", "--seed", "1"],
        ["eval", "matching", "--trials", "1"],
        ["eval", "execution", "--trials", "1"],
    ],
)
def test_commands_that_need_the_robot_fail_first_in_one_line(
    argv: list[str], no_panda: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    video = no_panda / "v.mp4"
    video.write_bytes(b"\0" * 16)  # the robot check comes before anything reads it
    args = [a.format(tmp=no_panda, video=video) for a in argv]
    start = time.perf_counter()
    assert main(args) == ExitCode.SIM
    assert time.perf_counter() - start < 30  # before any stage ran (a demo run takes minutes)
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and err[0].startswith("video2bt: error: the Menagerie Panda model")
    assert "`video2bt setup`" in err[0] and "MENAGERIE_ROOT" in err[0]
    assert not (no_panda / "demo").exists() and not (no_panda / "run").exists()  # nothing half-written
