"""Matching: Hungarian with reviewer constraints, descriptor baseline, manual mapping, refinement,
the review summary, the study and the CLI — on real rendered and detected views."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from cli.main import main
from matching.base import assign
from matching.descriptor import DescriptorMatcher
from matching.detect import Detection, detect
from matching.errors import MatchError
from matching.layouts import Capture, TrialWorld, truth
from matching.manual import ManualMatcher, load_mapping, parse_mapping
from matching.refine import SimulatedReviewer, refine
from matching.study import format_table, run_study
from matching.summary import annotated_png, match_summary_markdown
from schemas.errors import ExitCode
from schemas.match import MatchResult
from schemas.scene import Scene
from specs import load_scene

View = tuple[Capture, Detection, dict[int, str | None]]


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def world(scene: Scene) -> Iterator[TrialWorld]:
    tw = TrialWorld(scene)
    yield tw
    tw.close()


@pytest.fixture(scope="module")
def views(world: TrialWorld, scene: Scene) -> list[View]:
    out = []
    for seed in (0, 1, 2):
        cap = world.capture(seed)
        det = detect(cap.rgb, cap.depth, cap.camera, scene)
        out.append((cap, det, truth(tuple((m.number, m.pixels) for m in det.masks), cap)))
    return out


def test_assign_is_hungarian_not_greedy() -> None:
    # greedy row-by-row would give mask 1 -> a (0.6) and mask 2 -> b (0.1); the optimum swaps them
    p = np.array([[0.6, 0.4], [0.5, 0.1]])
    r = assign(p, (1, 2), ("a", "b"), {}, matcher="t")
    assert r.as_dict() == {1: "b", 2: "a"}
    assert [m.score for m in r.pairs] == [0.4, 0.5]


def test_constraints_are_hard_and_checked() -> None:
    p = np.array([[0.9, 0.1, 0.0], [0.1, 0.8, 0.1], [0.0, 0.1, 0.9]])
    r = assign(p, (1, 2, 3), ("a", "b", "c"), {1: "c"}, matcher="t")
    assert r.as_dict()[1] == "c" and len(set(r.as_dict().values())) == 3
    assert r.pairs[0].score == 1.0
    with pytest.raises(MatchError, match="mask 9"):
        assign(p, (1, 2, 3), ("a", "b", "c"), {9: "a"}, matcher="t")
    with pytest.raises(MatchError, match="'z'"):
        assign(p, (1, 2, 3), ("a", "b", "c"), {1: "z"}, matcher="t")
    with pytest.raises(MatchError, match="two masks"):
        assign(p, (1, 2, 3), ("a", "b", "c"), {1: "a", 2: "a"}, matcher="t")


def test_descriptor_matches_unoccluded_views(views: list[View], scene: Scene) -> None:
    dm = DescriptorMatcher()
    for cap, det, gt in views:
        if cap.occluded is None:
            assert dm.match(det, scene, {}).as_dict() == gt
    p = dm.scores(views[0][1], scene)
    assert p.shape == (5, 5) and np.allclose(p.sum(axis=1), 1.0)


def test_descriptor_honours_a_reviewer_constraint(views: list[View], scene: Scene) -> None:
    _, det, gt = views[0]
    wrong = {1: next(n for n in scene.ids("part") if n != gt[1])}
    r = DescriptorMatcher().match(det, scene, wrong)
    assert r.as_dict()[1] == wrong[1]
    assert sorted(r.as_dict().values()) == sorted(scene.ids("part"))


def test_manual_mapping_forms(tmp_path: Path) -> None:
    assert parse_mapping("1=gear1, 2=gear3") == {1: "gear1", 2: "gear3"}
    assert parse_mapping("{1: gear1, 2: gear3}") == {1: "gear1", 2: "gear3"}
    f = tmp_path / "m.json"
    f.write_text(json.dumps({"1": "gear2"}))
    assert load_mapping(f) == {1: "gear2"}
    y = tmp_path / "m.yaml"
    y.write_text("1: cover_plate\n2: gear1\n")
    assert load_mapping(str(y)) == {1: "cover_plate", 2: "gear1"}
    with pytest.raises(MatchError, match="MASK=NAME"):
        parse_mapping("1:gear1")
    with pytest.raises(MatchError, match="not a number"):
        parse_mapping("x=gear1")


def test_manual_matcher_checks_and_merges(views: list[View], scene: Scene) -> None:
    _, det, gt = views[0]
    full = {m: str(n) for m, n in gt.items()}
    assert ManualMatcher(full).match(det, scene, {}).as_dict() == full
    with pytest.raises(MatchError, match="names no mask for"):
        ManualMatcher({1: full[1]}).match(det, scene, {})
    with pytest.raises(MatchError, match="not a part"):
        ManualMatcher({**full, 1: "hammer"}).match(det, scene, {})


def test_assign_leaves_the_likeliest_distractor_unnamed() -> None:
    # mask 3 looks like gear b as much as mask 2 does, but the matcher is sure it shows no part at all
    p = np.array([[0.9, 0.1], [0.2, 0.8], [0.1, 0.9]])
    closed = assign(p, (1, 2, 3), ("a", "b"), {}, matcher="t")
    assert closed.as_dict() == {1: "a", 3: "b"}
    opened = assign(p, (1, 2, 3), ("a", "b"), {}, matcher="t", none=np.array([0.05, 0.1, 0.95]))
    assert opened.as_dict() == {1: "a", 2: "b"}
    with pytest.raises(MatchError, match="none scores"):
        assign(p, (1, 2, 3), ("a", "b"), {}, matcher="t", none=np.array([0.5]))


def _rotated(gt: dict[int, str | None]) -> dict[int, str]:
    masks = sorted(gt)
    return {m: str(gt[masks[(i + 1) % len(masks)]]) for i, m in enumerate(masks)}


def test_refinement_one_pair_per_round(views: list[View], scene: Scene) -> None:
    cap, det, gt = views[0]
    bad = ManualMatcher(_rotated(gt))  # every pair wrong, a 5-cycle
    history = refine(bad, det, scene, SimulatedReviewer(cap.labels, cap.names, "one", seed=3), rounds=5)
    wrong = [sum(1 for m, n in h.result.as_dict().items() if gt[m] != n) for h in history]
    assert wrong[0] == 5
    assert wrong == sorted(wrong, reverse=True)
    assert wrong[4] == 0 and wrong[5] == 0  # four fixed pairs force the fifth
    assert [h.result.round for h in history] == [0, 1, 2, 3, 4, 5]


def test_refinement_multiple_pairs_per_round(views: list[View], scene: Scene) -> None:
    cap, det, gt = views[0]
    reviewer = SimulatedReviewer(cap.labels, cap.names, "multiple", seed=3)
    first = ManualMatcher(_rotated(gt)).match(det, scene, {})
    asked = reviewer.corrections(first, det, 1)
    assert len(asked.pairs) == 3 and not asked.edits
    history = refine(DescriptorMatcher(), det, scene, reviewer, rounds=1, constraints={})
    assert history[1].result.as_dict() == gt
    assert not reviewer.corrections(history[1].result, det, 2)  # correct match: approved


def test_summary_markdown_and_png(views: list[View], scene: Scene) -> None:
    _, det, _ = views[0]
    r = DescriptorMatcher().match(det, scene, {})
    md = match_summary_markdown(r, det)
    assert "| mask | name | score | pixels |" in md
    for p in r.pairs:
        assert f"| {p.mask} | `{p.name}` | {p.score:.3f} |" in md
    assert annotated_png(r, det)[:4] == b"\x89PNG"


def test_study_cells_and_table(scene: Scene) -> None:
    res = run_study(scene, {"descriptor": DescriptorMatcher()}, trials=2, rounds=(0, 1), seed_base=0)
    out = res.to_json()
    cells = out["cells"]
    assert isinstance(cells, list) and len(cells) == 4
    keys = {"matcher", "rounds", "density", "success", "trials", "detection_failures", "naming_failures"}
    assert all(set(c) == keys for c in cells)
    assert all(c["trials"] == 2 and c["success"] + c["detection_failures"] + c["naming_failures"] == 2 for c in cells)
    assert res.detection_ok == 2 and out["detection"] == {"correct": 2, "trials": 2} and out["clutter"] is False
    by = {(c["density"], c["rounds"]): c["success"] for c in cells}
    assert by[("multiple", 1)] >= by[("multiple", 0)]
    table = format_table(res)
    assert "descriptor" in table and "1 rounds" in table


def test_cli_match_and_eval(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    img = tmp_path / "m.png"
    assert main(["match", "--matcher", "descriptor", "--seed", "1", "--json", "--image", str(img)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["matcher"] == "descriptor" and out["correct"] == 5 and len(out["pairs"]) == 5
    assert img.read_bytes()[:4] == b"\x89PNG"
    assert main(["eval", "matching", "--trials", "1", "--matchers", "descriptor", "--json"]) == 0
    cells = json.loads(capsys.readouterr().out)["cells"]
    assert len(cells) == 8 and {c["rounds"] for c in cells} == {0, 1, 3, 5}
    assert main(["match", "--matcher", "manual", "--seed", "1", "--feedback", "1=gear1"]) == ExitCode.MATCH
    assert "names no mask for" in capsys.readouterr().err


def test_match_result_score_is_optional() -> None:
    r = MatchResult.model_validate({"pairs": [{"mask": 1, "name": "gear1"}], "matcher": "x"})
    assert r.pairs[0].score is None
