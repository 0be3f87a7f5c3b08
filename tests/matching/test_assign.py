"""matching.base.assign and its checks, on hand-made score matrices: what a constraint forces, what each refusal
says, how scores are clipped and rounded, and what the result carries (matcher, round, pairs by mask)."""

from __future__ import annotations

import numpy as np
import pytest

from matching.base import assign, check_constraints, part_names, round_score
from matching.errors import MatchError
from specs import load_scene


def test_a_constraint_forces_even_the_least_likely_pair_and_scores_it_1() -> None:
    p = np.array([[0.9, 0.05, 0.05], [0.1, 0.8, 0.1], [0.05, 0.05, 0.9]])
    r = assign(p, (4, 7, 9), ("a", "b", "c"), {9: "a"}, matcher="m", round=2)
    assert r.as_dict() == {4: "c", 7: "b", 9: "a"}  # with a taken, 4 → c and 7 → b is the likelier rest
    assert [m.mask for m in r.pairs] == [4, 7, 9]  # pairs come sorted by mask number
    assert dict((m.mask, m.score) for m in r.pairs)[9] == 1.0
    assert r.matcher == "m" and r.round == 2
    unconstrained = [m.score for m in r.pairs if m.mask != 9]
    assert unconstrained == [round_score(float(p[0, 2])), round_score(float(p[1, 1]))]


def test_a_zero_probability_is_clipped_not_infinite() -> None:
    p = np.array([[0.0, 1.0], [1.0, 0.0]])
    r = assign(p, (1, 2), ("a", "b"), {}, matcher="t")
    assert r.as_dict() == {1: "b", 2: "a"} and [m.score for m in r.pairs] == [1.0, 1.0]
    forced = assign(p, (1, 2), ("a", "b"), {1: "a"}, matcher="t")  # a pair the matcher gave 0, forced anyway
    assert forced.as_dict() == {1: "a", 2: "b"}
    assert [m.score for m in forced.pairs] == [1.0, 0.0]  # 1e-9 rounds to 0


def test_more_names_than_masks_leaves_the_least_likely_names_out() -> None:
    p = np.array([[0.1, 0.7, 0.2], [0.6, 0.3, 0.1]])
    r = assign(p, (1, 2), ("a", "b", "c"), {}, matcher="t")
    assert r.as_dict() == {1: "b", 2: "a"}


def test_refusals_say_what_does_not_fit() -> None:
    p = np.array([[0.5, 0.5], [0.5, 0.5]])
    with pytest.raises(MatchError, match=r"^score matrix \(2, 2\) does not fit 3 masks × 2 names$"):
        assign(p, (1, 2, 3), ("a", "b"), {}, matcher="t")
    with pytest.raises(MatchError, match=r"^none scores \(3,\) do not fit 2 masks$"):
        assign(p, (1, 2), ("a", "b"), {}, matcher="t", none=np.array([0.1, 0.2, 0.3]))
    with pytest.raises(MatchError, match=r"^constraint names mask 5, which does not exist; masks: \[1, 2\]$"):
        check_constraints({5: "a"}, (1, 2), ("a", "b"))
    with pytest.raises(
        MatchError, match=r"^constraint names 'z' for mask 1, not a part of the scene; parts: \['a', 'b'\]$"
    ):
        check_constraints({1: "z"}, (1, 2), ("a", "b"))
    with pytest.raises(MatchError, match=r"^constraints give \['a'\] to two masks: \{1: 'a', 2: 'a'\}$"):
        check_constraints({1: "a", 2: "a"}, (1, 2), ("a", "b"))
    check_constraints({1: "b", 2: "a"}, (1, 2), ("a", "b"))  # one-to-one and known: no complaint


def test_round_score_clips_to_0_1_with_4_decimals() -> None:
    assert round_score(1.00004) == 1.0 and round_score(1.5) == 1.0
    assert round_score(-0.2) == 0.0
    assert round_score(0.123456) == 0.1235
    assert round_score(0.5) == 0.5


def test_part_names_are_the_scenes_movable_parts_in_spec_order() -> None:
    scene = load_scene()
    assert part_names(scene) == scene.ids("part") and len(part_names(scene)) > 0
