"""Answer formats for small models: the schemas admit exactly the domain's valid answers (checked with
jsonschema, the validator servers such as vLLM use) and size ``max_tokens`` to them."""

from __future__ import annotations

import json

import jsonschema
import pytest

from bt.synthesize import synthesize_subtree
from planning.answer_format import interpret_format, sentence_count, subtree_format, subtree_max_tokens
from planning.grounding import build
from planning.interpret import transcript_of
from schemas import Domain, Scene, Subtask

SAID = [
    "First, the large gear goes onto the left shaft.",
    "Then the double gear onto the middle one. Check that it sits flat!",
    "Finally the cover plate.",
]


def _schema(fmt: dict) -> dict:
    assert fmt["type"] == "json_schema" and fmt["json_schema"]["strict"] is True
    return fmt["json_schema"]["schema"]


def test_the_interpret_schema_admits_every_feasible_step_and_nothing_else(scene: Scene, domain: Domain) -> None:
    fmt, _ = interpret_format(scene, domain, transcript_of(SAID, "en"))
    schema = _schema(fmt)
    feasible = build(scene, domain).feasible
    for skill, part, target in feasible:
        jsonschema.validate({"subtasks": [{"skill": skill, "part": part, "target": target}]}, schema)
    infeasible = [
        {"skill": "insert", "part": "gear1", "target": "shaft3"},  # the scene forbids it
        {"skill": "insert", "part": "gear1", "target": "gear2"},  # no target insert takes
        {"skill": "self_destruct", "part": "gear1", "target": "shaft1"},  # no such skill
        {"skill": "insert", "part": "operator", "target": "shaft1"},  # no such part
    ]
    for step in infeasible:
        assert (step["skill"], step["part"], step["target"]) not in feasible
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({"subtasks": [step]}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"subtasks": []}, schema)  # a demonstration has a step
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"subtasks": [], "delete": "everything"}, schema)


def test_only_the_scenes_own_constraints_can_be_written(scene: Scene, domain: Domain) -> None:
    schema = _schema(interpret_format(scene, domain)[0])
    step = {"skill": "insert", "part": "gear1", "target": "shaft1"}
    real = scene.constraints[0]
    jsonschema.validate(
        {"subtasks": [step], "constraints": [{"predicate": real.predicate, "o1": real.args[0], "o2": real.args[1]}]},
        schema,
    )
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(
            {"subtasks": [step], "constraints": [{"predicate": real.predicate, "o1": "gear1", "o2": "operator"}]},
            schema,
        )


def test_the_list_is_bounded_by_the_sentences_and_the_parts(scene: Scene, domain: Domain) -> None:
    transcript = transcript_of(SAID, "en")
    assert sentence_count(transcript) == 4  # one segment holds two sentences
    fmt, tokens = interpret_format(scene, domain, transcript)
    assert _schema(fmt)["properties"]["subtasks"]["maxItems"] == 4
    many = transcript_of(["Step."] * 40, "en")
    fmt_many, tokens_many = interpret_format(scene, domain, many)
    assert _schema(fmt_many)["properties"]["subtasks"]["maxItems"] == len(scene.ids("part"))
    assert tokens < tokens_many  # max_tokens follows the bound
    assert sentence_count(transcript_of(["先把大齿轮装到左轴上。然后装小齿轮。"], "zh")) == 2


def test_the_offline_subtree_fits_the_subtree_schema_and_its_token_budget(scene: Scene, domain: Domain) -> None:
    schema = _schema(subtree_format(scene, domain))
    step = Subtask(skill="insert", part="gear1", target="shaft1")
    tree = synthesize_subtree(step, scene.initial_state, domain, scene)
    answer = {"tree": tree.model_dump(mode="json", exclude={"name"})}
    _drop_names(answer["tree"])
    jsonschema.validate(answer, schema)
    budget = subtree_max_tokens(step, scene.initial_state, scene, domain)
    assert budget > len(json.dumps(answer)) / 4  # room for the reference answer, at any sane tokenisation
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"tree": {"kind": "action", "action": "self_destruct", "args": ["gear1"]}}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"tree": {"kind": "action", "action": tree_action(answer), "args": ["rm -rf /"]}}, schema)


def _drop_names(node: dict) -> None:
    node.pop("name", None)
    for child in node.get("children", ()):
        _drop_names(child)


def tree_action(answer: dict) -> str:
    """The first action name in a subtree answer."""
    stack = [answer["tree"]]
    while stack:
        node = stack.pop()
        if node["kind"] == "action":
            return str(node["action"])
        stack.extend(node.get("children", ()))
    raise AssertionError("no action in the tree")
