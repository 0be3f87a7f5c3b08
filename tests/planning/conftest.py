"""Shared fixtures of the planning tests: the gearset domain and scene, loaded once."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

from schemas import Domain, Scene
from specs import load_domain, load_scene


@pytest.fixture(scope="session")
def domain() -> Domain:
    return load_domain()


@pytest.fixture(scope="session")
def scene() -> Scene:
    return load_scene()
