"""Answer formats a small model can keep to: JSON schemas whose strings are enums of this scene's ids.

A server that turns the schema into a grammar (llama.cpp, vLLM, OpenAI's strict mode) then cannot write an
unknown skill, part or predicate at all, only a wrong choice among the valid ones — which the validation in
:mod:`planning.model` catches. ``maxItems`` bounds the list by what the narration can hold, and ``max_tokens``
is sized to the largest answer the schema allows, so a model that rambles is cut off early instead of
filling the context. Servers that ignore the schema still get the same validation.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from typing import Any

from schemas import Domain, Scene, Subtask, Transcript, WorldState

TOKENS_PER_SUBTASK = 40
"""``{"skill": "insert", "part": "compound_gear", "target": "shaft2"}`` with its comma is ~25 tokens."""
TOKENS_PER_CONSTRAINT = 40
ANSWER_OVERHEAD_TOKENS = 32
SUBTREE_SLACK = 1.5
"""A subtree answer may be 1.5× as long as the offline planner's subtree for the same subtask (other
correct trees nest differently or restate preconditions)."""
_SENTENCE_END = re.compile(r"[.!?。！？;；]+")


def _enum(values: list[str]) -> dict[str, Any]:
    return {"type": "string", "enum": sorted(set(values))}


def _object(properties: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "type": "object",
        "properties": dict(properties),
        "required": list(properties),
        "additionalProperties": False,
    }


def sentence_count(transcript: Transcript) -> int:
    """How many sentences the narration has (at least one per segment): no narration demonstrates more steps
    than it has sentences, so the answer's subtask list is bounded by it."""
    counted = 0
    for segment in transcript.segments:
        pieces = [p for p in _SENTENCE_END.split(segment.text) if p.strip()]
        counted += max(1, len(pieces))
    return max(1, counted)


def interpret_format(scene: Scene, domain: Domain, transcript: Transcript | None = None) -> tuple[dict[str, Any], int]:
    """Stage A's response format (OpenAI ``json_schema``) and its ``max_tokens``.

    Subtasks: one ``anyOf`` branch per subtask the scene's constraints allow (skill, part and target each a
    one-value enum), so a server that enforces the schema can only let the model choose among feasible steps
    — wrong choices, order and repeats are still the validation's to catch. At most one per sentence of
    ``transcript`` and no more than the scene has parts (without a transcript — a refinement may add a step
    nobody narrated — only the latter). Constraints: only the scene's own (one branch each)."""
    from planning.grounding import build

    parts = list(scene.ids("part"))
    most = len(parts) if transcript is None else min(sentence_count(transcript), len(parts))
    triples = sorted(build(scene, domain).feasible)
    subtask = {
        "anyOf": [
            _object({"skill": {"enum": [skill]}, "part": {"enum": [part]}, "target": {"enum": [target]}})
            for skill, part, target in triples
        ]
    }
    constraint_branches = [
        _object({"predicate": {"enum": [c.predicate]}, "o1": {"enum": [c.args[0]]}, "o2": {"enum": [c.args[1]]}})
        for c in scene.constraints
        if len(c.args) == 2
    ]
    properties: dict[str, Any] = {"subtasks": {"type": "array", "items": subtask, "minItems": 1, "maxItems": most}}
    if constraint_branches:
        properties["constraints"] = {
            "type": "array",
            "items": {"anyOf": constraint_branches},
            "maxItems": len(constraint_branches),
        }
    schema = {"type": "object", "properties": properties, "required": ["subtasks"], "additionalProperties": False}
    max_tokens = ANSWER_OVERHEAD_TOKENS + most * TOKENS_PER_SUBTASK + len(constraint_branches) * TOKENS_PER_CONSTRAINT
    return _named("interpret_answer", schema), max_tokens


def subtree_format(scene: Scene, domain: Domain) -> dict[str, Any]:
    """Stage B's response format: ``{"tree": node}``, a node being a condition or action over the domain's
    predicates, actions and the scene's object ids, or a sequence/selector of nodes (recursive)."""
    ids = _enum([o.id for o in scene.objects])
    args = {"type": "array", "items": ids}
    node_ref = {"$ref": "#/$defs/node"}
    children = {"type": "array", "items": node_ref, "minItems": 1}
    branches = [
        _object(
            {"kind": {"enum": ["condition"]}, "predicate": _enum([p.name for p in domain.predicates]), "args": args}
        ),
        _object({"kind": {"enum": ["action"]}, "action": _enum([a.name for a in domain.actions]), "args": args}),
        _object({"kind": {"enum": ["sequence"]}, "children": children}),
        _object({"kind": {"enum": ["selector"]}, "children": children}),
    ]
    schema = {
        "type": "object",
        "properties": {"tree": node_ref},
        "required": ["tree"],
        "additionalProperties": False,
        "$defs": {"node": {"anyOf": branches}},
    }
    return _named("subtree_answer", schema)


def subtree_max_tokens(subtask: Subtask, state: WorldState, scene: Scene, domain: Domain) -> int:
    """``max_tokens`` for one subtree: :data:`SUBTREE_SLACK` × the size of the offline planner's subtree for
    the same subtask and state (the domain's own measure of how big a correct answer is)."""
    from bt.errors import BTError
    from bt.synthesize import synthesize_subtree
    from llm.endpoints import CHARS_PER_TOKEN

    try:
        reference = synthesize_subtree(subtask, state, domain, scene)
    except BTError:  # no offline subtree for it (it is unreachable from ω): allow a generous answer
        return 2048
    chars = len(json.dumps({"tree": reference.model_dump(mode="json")}))
    return ANSWER_OVERHEAD_TOKENS + int(SUBTREE_SLACK * chars / CHARS_PER_TOKEN)


def _named(name: str, schema: dict[str, Any]) -> dict[str, Any]:
    return {"type": "json_schema", "json_schema": {"name": name, "schema": schema, "strict": True}}
