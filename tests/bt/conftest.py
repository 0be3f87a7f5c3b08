"""Shared fixtures for the BT tests: the synthesized 1-, 3- and 5-step plans (the specs: tests/conftest.py)."""

from __future__ import annotations

import pytest

from bt import synthesize_plan
from schemas import BTPlan, Domain, Scene
from specs import load_assembly


@pytest.fixture(scope="session")
def plans(domain: Domain, scene: Scene) -> dict[str, BTPlan]:
    """gearset_1/3/5 → synthesized plan."""
    return {
        name: synthesize_plan(load_assembly(name).steps, domain, scene)
        for name in ("gearset_1", "gearset_3", "gearset_5")
    }


@pytest.fixture(scope="session")
def plan5(plans: dict[str, BTPlan]) -> BTPlan:
    return plans["gearset_5"]
