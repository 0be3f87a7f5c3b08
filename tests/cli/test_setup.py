"""``video2bt setup``: fetches and verifies the three items a run needs, reports ``cached`` the second time,
and fails offline as one line naming itself."""

from __future__ import annotations

import json
import socket
import urllib.error
from pathlib import Path

import pytest
from mujoco_menagerie import _cache

from cli.main import main
from frontend.whisper_model import UPSTREAM_SHA256, sha256_of
from matching import learned
from sim import menagerie
from sim.errors import SimError
from specs import load_scene


@pytest.fixture
def home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh data dir and package cache; MENAGERIE_ROOT unset; no network."""
    monkeypatch.setenv("VIDEO2BT_HOME", str(tmp_path / "home"))
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "menagerie-cache"))
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)

    def offline(*args: object, **kwargs: object) -> object:
        raise urllib.error.URLError(socket.gaierror(-3, "Temporary failure in name resolution"))

    monkeypatch.setattr(_cache.urllib.request, "urlopen", offline)
    monkeypatch.setattr(_cache.time, "sleep", lambda s: None)
    return tmp_path / "home"


@pytest.fixture
def trainings(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Replace the half-minute training run by a stub that records each call (load_or_train still caches)."""
    calls: list[str] = []

    def fake_train(scene: object, cfg: learned.TrainConfig | None = None) -> learned.TrainedModel:
        calls.append(str(cfg))
        return learned.TrainedModel(names=("stub",), state={}, meta={"code": learned.CODE_VERSION})

    monkeypatch.setattr(learned, "train", fake_train)
    return calls


def test_setup_prepares_everything_then_reports_it_cached(
    shared_dir: Path, home: Path, trainings: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["setup"]) == 0
    out, err = capsys.readouterr()
    rows = {line.split()[0]: line.split() for line in out.splitlines()}
    assert set(rows) == {"panda", "whisper", "matcher"}
    assert rows["panda"][1] == "cached"  # a symlinked ../shared may print either spelling of the same folder
    assert Path(rows["panda"][2]).resolve() == (shared_dir / "menagerie" / "franka_emika_panda").resolve()
    whisper = home / "cache" / "faster-whisper-base"
    assert rows["whisper"][1:3] == ["joined", str(whisper)]
    assert sha256_of(whisper / "model.bin") == UPSTREAM_SHA256["model.bin"]
    weights = learned.cache_path(load_scene(), learned.TrainConfig())  # where LearnedMatcher will look
    assert rows["matcher"][1:3] == ["trained", str(weights)] and weights.is_file()
    assert len(trainings) == 1
    for item in ("panda", "whisper", "matcher"):
        assert f"setup: {item}: checking" in err
    assert "setup: whisper: joined" in err and "setup: matcher: trained" in err

    assert main(["setup", "--json"]) == 0
    out, err = capsys.readouterr()
    report = json.loads(out)
    assert {item: entry["status"] for item, entry in report.items()} == dict.fromkeys(rows, "cached")
    assert report["panda"]["source"] == "../shared/menagerie"
    assert report["whisper"]["path"] == str(whisper) and report["matcher"]["path"] == str(weights)
    assert len(trainings) == 1  # nothing trained again
    assert "joined" not in err and "trained" not in err


def test_setup_retrains_unreadable_weights(
    shared_dir: Path, home: Path, trainings: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    weights = learned.cache_path(load_scene(), learned.TrainConfig())
    weights.write_bytes(b"truncated")
    assert main(["setup", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["matcher"]["status"] == "trained"
    assert len(trainings) == 1 and weights.stat().st_size > len(b"truncated")


def test_setup_offline_without_a_panda_is_one_line(
    home: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(menagerie, "SHARED_MENAGERIE", tmp_path / "no-shared" / "menagerie")
    assert main(["setup"]) == SimError.exit_code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if not line.startswith("setup: ")]
    assert len(lines) == 1
    assert lines[0].startswith("video2bt: error: the Menagerie Panda model (franka_emika_panda) is not in the cache")
    assert "run `video2bt setup` with internet access" in lines[0]
