"""The approved match drives execution: its names seed perception by 3-D position, and a wrong name makes
the robot act on the wrong part (real matching stage, real MuJoCo, runtime perception)."""

from __future__ import annotations

import numpy as np
import pytest

from bt.synthesize import synthesize_plan
from execution.sim_plant import SimPlant
from execution.trial import run_trial
from perception.masks import PerceptionError
from schemas import BTPlan, Domain, MatchResult, Scene, Subtask, WorldState
from specs import load_scene
from tasks.match import match_stage

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def approved() -> MatchResult:
    """The match stage's answer on the cell's first view (the descriptor matcher, no training needed)."""
    outcome = match_stage.fn("gearset", "descriptor", (), 0)
    assert sorted(outcome.result.as_dict().values()) == sorted(load_scene().ids("part"))
    return outcome.result


def swapped(match: MatchResult, a: str, b: str) -> MatchResult:
    """The same masks with two names exchanged (a reviewer's mistake)."""
    names = {a: b, b: a}
    return match.model_copy(
        update={"pairs": tuple(p.model_copy(update={"name": names.get(p.name, p.name)}) for p in match.pairs)}
    )


def _estimates(domain: Domain, scene: Scene, match: MatchResult) -> dict[str, np.ndarray | None]:
    plant = SimPlant(domain, scene, match=match)
    try:
        plant.perception.update(WorldState(facts=scene.initial_state.facts), None, frozenset())
        return {n: (None if (p := plant.perception.poses.pose(n)) is None else p[0]) for n in scene.ids("part")}
    finally:
        plant.close()


def test_named_masks_become_the_tracks_by_position(domain: Domain, scene: Scene, approved: MatchResult) -> None:
    est = _estimates(domain, scene, approved)
    for name in scene.ids("part"):
        assert est[name] is not None, name
        assert np.linalg.norm(est[name][:2] - np.asarray(scene.object(name).pose.position[:2])) < 0.01, name
    wrong = _estimates(domain, scene, swapped(approved, "gear1", "compound_gear"))
    seen = wrong["compound_gear"]
    assert seen is not None  # perception now places "compound_gear" where gear1 really lies
    assert np.linalg.norm(seen[:2] - np.asarray(scene.object("gear1").pose.position[:2])) < 0.01


def test_a_match_from_another_layout_is_refused(domain: Domain, scene: Scene, approved: MatchResult) -> None:
    moved = approved.model_copy(
        update={"pairs": tuple(p.model_copy(update={"position": (0.7, 0.5, 0.0)}) for p in approved.pairs)}
    )
    with pytest.raises(PerceptionError, match="match again"):
        SimPlant(domain, scene, match=moved)
    unplaced = tuple(p.model_copy(update={"position": None}) for p in approved.pairs)
    blind = approved.model_copy(update={"pairs": unplaced})
    with pytest.raises(PerceptionError, match="no position"):
        SimPlant(domain, scene, match=blind)


def _one_stage(domain: Domain, scene: Scene) -> BTPlan:
    return synthesize_plan([Subtask(skill="insert", part="compound_gear", target="shaft2")], domain, scene)


def test_swapped_names_make_the_robot_grasp_the_wrong_part(domain: Domain, scene: Scene, approved: MatchResult) -> None:
    plan = _one_stage(domain, scene)
    right = run_trial(plan, match=approved)
    assert right.success, right.reason
    assert right.match == approved
    assert right.events[0].kind == "info" and "match by descriptor" in right.events[0].detail

    wrong_match = swapped(approved, "gear1", "compound_gear")
    wrong = run_trial(plan, match=wrong_match)
    assert wrong.match == wrong_match  # the stored report says which match it started from
    misses = [e for e in wrong.events if e.kind == "status" and "without 'compound_gear' between them" in e.detail]
    assert misses, [e.detail for e in wrong.events if e.kind != "tick"]
    assert not wrong.success and "did not succeed" in wrong.reason
