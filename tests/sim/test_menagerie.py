"""Where the Panda model comes from: MENAGERIE_ROOT, ../shared, the package cache, a download, or a one-line error.

Every test gets an empty package cache in ``tmp_path`` and no network; the download test serves an
archive built here from ``../shared/menagerie`` through a ``file://`` base URL, so the package's own
download, digest check, extraction and publishing run unchanged.
"""

from __future__ import annotations

import dataclasses
import os
import socket
import tarfile
import urllib.error
from pathlib import Path

import mujoco_menagerie
import pytest
from mujoco_menagerie import _cache
from mujoco_menagerie._archive import sha256_file

from sim import menagerie
from sim.errors import SimError
from sim.menagerie import PANDA, resolve_panda, verify_panda

DEFAULT_SHARED = menagerie.SHARED_MENAGERIE
"""The module's own ../shared location, taken before any fixture hides it."""
REAL_URLOPEN = _cache.urllib.request.urlopen
"""The real urlopen: the download test lets it open file:// URLs of the local mirror."""


def _offline(*args: object, **kwargs: object) -> object:
    raise urllib.error.URLError(socket.gaierror(-3, "Temporary failure in name resolution"))


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty package cache, no MENAGERIE_ROOT, no ../shared, and a network that is down."""
    cache = tmp_path / "menagerie-cache"
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    monkeypatch.delenv("MENAGERIE_BASE_URL", raising=False)
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(cache))
    monkeypatch.setattr(menagerie, "SHARED_MENAGERIE", tmp_path / "no-shared" / "menagerie")
    monkeypatch.setattr(_cache.urllib.request, "urlopen", _offline)
    monkeypatch.setattr(_cache.time, "sleep", lambda s: None)  # the package retries with back-off
    return cache


@pytest.fixture
def mirror(shared_dir: Path, tmp_path: Path) -> Path:
    """A folder laid out like the release-assets URL, holding the Panda archive built from ../shared."""
    folder = tmp_path / "mirror"
    folder.mkdir()
    asset = folder / mujoco_menagerie.get(PANDA).asset
    # gzip, not the release's xz: 0.2 s instead of 16 s; the package opens either with tarfile's autodetect
    with tarfile.open(asset, "w:gz", compresslevel=1) as tf:
        tf.add(shared_dir / "menagerie" / PANDA, arcname=PANDA)
    return folder


@pytest.fixture
def served(mirror: Path, cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The package downloads from ``mirror`` (file://), with the registry digest of the local archive."""
    real = mujoco_menagerie.get(PANDA)
    asset = mirror / real.asset
    local = dataclasses.replace(real, sha256=sha256_file(asset), download_size=asset.stat().st_size)
    real_get = mujoco_menagerie.get
    monkeypatch.setattr(mujoco_menagerie, "get", lambda name: local if name == PANDA else real_get(name))
    monkeypatch.setattr(_cache.urllib.request, "urlopen", REAL_URLOPEN)
    monkeypatch.setenv("MENAGERIE_BASE_URL", mirror.as_uri())
    return mirror


def _loads(source_xml: Path) -> None:
    """The whole gearset world compiles from this source (meshes included)."""
    from sim.model import build_model

    model = build_model()
    assert model.nbody > 20 and model.nu >= 8  # the arm, hand and gearset are all there
    assert source_xml.is_file()


def test_a_user_root_wins_over_shared_and_is_used_as_given(
    shared_dir: Path, cache_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    mine = tmp_path / "my-menagerie"
    mine.mkdir()
    (mine / PANDA).symlink_to(shared_dir / "menagerie" / PANDA, target_is_directory=True)
    monkeypatch.setattr(menagerie, "SHARED_MENAGERIE", shared_dir / "menagerie")  # present, yet the user wins
    monkeypatch.setenv("MENAGERIE_ROOT", str(mine))
    source = resolve_panda()
    assert source.kind == "user"
    assert source.path == mine.resolve() / PANDA
    assert source.xml == mine.resolve() / PANDA / "panda.xml"
    assert verify_panda(source) == []
    _loads(source.xml)
    assert os.environ["MENAGERIE_ROOT"] == str(mine)
    assert not cache_dir.exists()  # nothing downloaded


def test_a_user_root_without_the_panda_is_a_one_line_error(
    shared_dir: Path, cache_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    monkeypatch.setattr(menagerie, "SHARED_MENAGERIE", shared_dir / "menagerie")  # no silent fallback to it
    monkeypatch.setenv("MENAGERIE_ROOT", str(empty))
    with pytest.raises(SimError) as err:
        resolve_panda()
    message = str(err.value)
    assert "\n" not in message
    assert f"MENAGERIE_ROOT={empty.resolve()} has no {PANDA}/" in message
    assert "video2bt setup" in message


def test_shared_copy_is_found_without_touching_the_environment(
    shared_dir: Path, cache_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert (shared_dir / "menagerie").resolve() == DEFAULT_SHARED.resolve()  # ../shared next to the repository
    monkeypatch.setattr(menagerie, "SHARED_MENAGERIE", DEFAULT_SHARED)  # undo the fixture's hiding
    source = resolve_panda()
    assert source.kind == "shared"
    assert source.path == DEFAULT_SHARED / PANDA
    _loads(source.xml)
    assert "MENAGERIE_ROOT" not in os.environ
    assert not cache_dir.exists()


def test_download_publishes_into_the_cache_and_the_next_run_uses_it(served: Path, cache_dir: Path) -> None:
    first = resolve_panda(progress=None)
    assert first.kind == "download"
    assert first.path.parent == cache_dir / "models"
    assert (first.path / ".complete").is_file()  # the package's own publish step ran
    assert (first.path / "assets").is_dir() and first.xml.is_file()
    assert verify_panda(first) == []
    for asset in served.iterdir():
        asset.unlink()  # from now on a download would fail: the cache alone must serve
    again = resolve_panda(progress=None)
    assert again == dataclasses.replace(first, kind="cache")
    _loads(again.xml)
    assert "MENAGERIE_ROOT" not in os.environ


def test_verify_names_a_changed_cached_file(served: Path) -> None:
    source = resolve_panda(progress=None)
    source.xml.write_text("<mujoco/>")
    assert verify_panda(dataclasses.replace(source, kind="cache")) == ["panda.xml"]


def test_offline_with_nothing_cached_is_one_line_naming_setup(cache_dir: Path) -> None:
    with pytest.raises(SimError) as err:
        resolve_panda(progress=None)
    message = str(err.value)
    assert "\n" not in message
    assert f"({PANDA}) is not in the cache {cache_dir}" in message
    assert "Temporary failure in name resolution" in message
    assert "run `video2bt setup`" in message and "MENAGERIE_ROOT" in message
    assert not (cache_dir / "models").exists()
    from sim.model import build_model

    with pytest.raises(SimError, match="video2bt setup"):
        build_model()
