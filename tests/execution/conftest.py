"""The gearset's five-step plan, shared by the executor tests (the domain and scene: tests/conftest.py)."""

from __future__ import annotations

import pytest

from bt.synthesize import synthesize_plan
from schemas import BTPlan, Domain, Scene
from specs import load_assembly


@pytest.fixture(scope="module")
def plan5(domain: Domain, scene: Scene) -> BTPlan:
    return synthesize_plan(load_assembly("gearset_5").steps, domain, scene)
