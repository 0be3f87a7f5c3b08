"""Editing the library code behind a stage changes its cache key; untouched packages keep theirs."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from tasks.code_version import CodeVersion, package_sha256


def test_key_follows_the_package_sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = tmp_path / "libx"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("VALUE = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    policy = CodeVersion(packages=("libx", "schemas"))
    package_sha256.cache_clear()
    before = policy.compute_key(None, {}, {})
    schemas_before = package_sha256("schemas")
    (pkg / "__init__.py").write_text("VALUE = 2\n")
    package_sha256.cache_clear()
    after = policy.compute_key(None, {}, {})
    assert before != after
    assert package_sha256("schemas") == schemas_before
    assert package_sha256("no_such_package_here") == "missing"
    sys.modules.pop("libx", None)
