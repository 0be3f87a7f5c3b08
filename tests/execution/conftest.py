"""The gearset's domain, scene and five-step plan, shared by the executor tests."""

from __future__ import annotations

import pytest

from bt.synthesize import synthesize_plan
from schemas import BTPlan, Domain, Scene
from specs import load_assembly, load_domain, load_scene


@pytest.fixture(scope="module")
def domain() -> Domain:
    return load_domain()


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def plan5(domain: Domain, scene: Scene) -> BTPlan:
    return synthesize_plan(load_assembly("gearset_5").steps, domain, scene)
