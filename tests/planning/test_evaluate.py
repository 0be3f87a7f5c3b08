"""TDA, SVR/LCR and the simulated reviewer."""

from __future__ import annotations

import pytest

from planning.evaluate import check_rates, simulated_feedback, tda
from planning.refine import refine_offline
from schemas import Domain, Scene, Subtask, TaskPlan
from specs import load_assembly

FULL = list(load_assembly("gearset_5").steps)
BAD = Subtask(skill="insert", part="gear1", target="shaft2")


def test_tda_counts_exact_steps_at_their_position_over_the_longer_list() -> None:
    assert tda(FULL, FULL) == 1.0
    assert tda(FULL[:4], FULL) == 0.8
    assert tda([*FULL, FULL[0]], FULL) == pytest.approx(5 / 6)
    assert tda([FULL[1], FULL[0]], FULL[:2]) == 0.0
    assert tda([], []) == 1.0


def test_check_rates_of_the_canonical_assembly_and_of_an_infeasible_step(scene: Scene, domain: Domain) -> None:
    good = check_rates(FULL, scene, domain)
    assert (good.svr, good.lcr, good.stages) == (1.0, 1.0, 5)
    bad = check_rates([BAD], scene, domain)
    assert bad.lcr == 0.0


@pytest.mark.parametrize("language", ["en", "de", "zh"])
def test_simulated_feedback_names_only_what_is_wrong_and_refines_to_the_truth(
    language: str, scene: Scene, domain: Domain
) -> None:
    assert simulated_feedback(FULL, FULL, language, scene, domain) is None
    predicted = [FULL[0], BAD, FULL[2], FULL[3], FULL[4], FULL[1]]
    feedback = simulated_feedback(predicted, FULL, language, scene, domain)
    assert feedback is not None
    assert "1" not in feedback.replace("第1", "")  # step 1 is right and not mentioned
    plan = TaskPlan(subtasks=tuple(predicted), language=language)
    assert list(refine_offline(plan, feedback, language, scene, domain).subtasks) == FULL


def test_simulated_feedback_speaks_the_narration_language(scene: Scene, domain: Domain) -> None:
    de = simulated_feedback([BAD], [FULL[0]], "de", scene, domain)
    zh = simulated_feedback([BAD], [FULL[0]], "zh", scene, domain)
    assert de is not None and "Schritt" in de and "Zahnrad" in de
    assert zh is not None and "齿轮" in zh


def test_evaluate_item_and_summary_have_the_report_shape(scene: Scene, domain: Domain) -> None:
    from planning.evaluate import evaluate_item, summarise

    initial = TaskPlan(subtasks=(FULL[0], BAD), language="en")
    item = evaluate_item(
        "x", "en", FULL[:2], initial, lambda p, f: refine_offline(p, f, "en", scene, domain), scene, domain
    )
    assert item["initial"]["TDA"] == 0.5 and item["refined"] == {"TDA": 1.0, "LCR": 1.0, "SVR": 1.0}
    assert item["truth"][1] == {"skill": "insert", "part": "compound_gear", "target": "shaft2"}
    report = summarise([item])
    assert report["overall"]["refined"]["TDA"] == 1.0 and set(report["by_language"]) == {"en"}
    assert report["by_language"]["en"]["initial"]["TDA"] == 0.5
