"""Planning test fixtures: the vocabulary and the second assembly's specs (the default ones: tests/conftest.py)."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

from planning.vocabulary import Vocabulary, vocabulary
from schemas import Domain, Scene
from specs import load_domain, load_scene


@pytest.fixture(scope="session")
def vocab(scene: Scene, domain: Domain) -> Vocabulary:
    """The gearset's vocabulary: the planner's structure words, the scene's nouns, the domain's verbs."""
    return vocabulary(scene, domain)


@pytest.fixture(scope="session")
def cf_scene() -> Scene:
    """The second shipped assembly's scene (the Cranfield-style pendulum)."""
    return load_scene("cranfield")


@pytest.fixture(scope="session")
def cf_domain(cf_scene: Scene) -> Domain:
    return load_domain(cf_scene.domain)
