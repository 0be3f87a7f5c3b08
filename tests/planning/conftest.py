"""Shared fixtures of the planning tests: the gearset domain and scene, loaded once."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

from schemas import Domain, Scene  # noqa: E402
from specs import load_domain, load_scene  # noqa: E402


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain()


@pytest.fixture(scope="session")
def scene() -> Scene:
    return load_scene()
