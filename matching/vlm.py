"""The VLM matcher: annotated image + reference renders → mask→name JSON through litellm.

Every call goes through the shared client :func:`llm.complete` (retries with backoff on rate limits,
timeouts and lost connections; the JSON-schema → ``json_object`` fallback; scrubbed one-line
:class:`llm.LLMError` when the model cannot be asked). The answer is validated (JSON of
:class:`VlmAnswer`, names are scene parts, every mask named once, names one-to-one, reviewer pairs
kept); an invalid answer is sent back with the diagnostics and retried. Recorded answers
(``mock_responses``, one per call) go through the very same path via litellm's ``mock_response``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from pydantic import BaseModel

from llm import Recorded, complete, image_part, parse_model, render
from matching.annotate import annotate, png_bytes
from matching.base import assign, part_names
from matching.detect import Detection
from matching.errors import MatchError
from schemas.match import MatchResult
from schemas.scene import GearGeometry, Scene
from schemas.shapes import bounds, is_round

DEFAULT_MODEL = "openai/gpt-4o"


class _Pair(BaseModel):
    mask: int
    name: str


class VlmAnswer(BaseModel):
    """The JSON the model must return."""

    matches: list[_Pair]


class AnswerInvalid(MatchError):
    """One answer of the model broke the rules; ``problems`` lists why (sent back on retry)."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("; ".join(problems))
        self.problems = problems


NOUNS = {"plate": "flat plate", "bar": "flat bar", "box": "block", "mesh": "part", "cylinder": "cylinder"}
"""How :func:`describe` names each shape without gear-specific words (a gear, shaft, peg or pin is itself)."""


def describe(scene: Scene, name: str) -> str:
    """A one-line size, shape and finish description of a part from its spec (any shape of the schema)."""
    obj = scene.object(name)
    geo = obj.solid
    if isinstance(geo, GearGeometry):
        text = f"spur gear, {2000 * geo.radius:.0f} mm pitch diameter, {geo.teeth} teeth"
        text += f", {1000 * geo.thickness:.0f} mm thick"
        for r, t, n in geo.layers:
            text += f", with a second {2000 * r:.0f} mm gear ({n} teeth, {1000 * t:.0f} mm) stacked on top"
    elif is_round(geo):
        r, _, h = bounds(geo)
        text = f"{NOUNS.get(geo.shape, geo.shape)}, {2000 * r:.0f} mm diameter, {1000 * h:.0f} mm tall"
    else:
        hx, hy, h = bounds(geo)
        a, b = sorted((2000 * hx, 2000 * hy), reverse=True)
        text = f"{NOUNS[geo.shape]} {a:.0f} × {b:.0f} × {1000 * h:.0f} mm"
    holes = [f for f in obj.holes() if f.type == "hole"]  # a gear's bore is part of being a gear
    if holes or geo.shape in ("plate", "bar"):
        text += f" with {len(holes)} hole{'' if len(holes) == 1 else 's'}"
    return f"{text}; {obj.appearance.material.replace('_', ' ')} finish"


def same_looks(scene: Scene, saturation: float = 0.2) -> bool:
    """True when every part is a grey of about the same finish (no colour above ``saturation``): the model is
    told to go by size and shape; else colour is a cue as well."""
    for o in scene.objects:
        if o.kind == "part":
            r, g, b, _ = o.appearance.rgba
            if max(r, g, b) > 0 and (max(r, g, b) - min(r, g, b)) / max(r, g, b) > saturation:
                return False
    return True


def parse_answer(
    text: str, masks: Sequence[int], names: Sequence[str], constraints: Mapping[int, str]
) -> dict[int, str]:
    """The mask→name mapping in a model's answer; :class:`AnswerInvalid` lists every rule it breaks."""
    try:
        answer = parse_model(text, VlmAnswer)
    except ValueError as exc:
        short = str(exc)[:300]
        raise AnswerInvalid(
            [f'the answer is not JSON of the form {{"matches": [{{"mask": 1, "name": "..."}}]}}: {short}']
        ) from None
    problems: list[str] = []
    got: dict[int, str] = {}
    for pair in answer.matches:
        if pair.mask not in masks:
            problems.append(f"mask {pair.mask} does not exist; masks: {list(masks)}")
        elif pair.name not in names:
            problems.append(f"{pair.name!r} (mask {pair.mask}) is not a part of the scene; parts: {list(names)}")
        elif pair.mask in got:
            problems.append(f"mask {pair.mask} is named twice ({got[pair.mask]!r} and {pair.name!r})")
        else:
            got[pair.mask] = pair.name
    seen: dict[str, int] = {}
    for mask, name in got.items():
        if name in seen:
            problems.append(f"{name!r} is given to two masks ({seen[name]} and {mask}); each part is one mask")
        seen[name] = mask
    unnamed = [n for n in names if n not in got.values()]
    if unnamed and len(got) < len(masks):
        left = [m for m in masks if m not in got]
        problems.append(f"parts {unnamed} have no mask; give each part one of the masks {left}")
    for mask, name in constraints.items():
        if mask in got and got[mask] != name:
            problems.append(f"mask {mask} must be {name!r} (fixed by the reviewer), not {got[mask]!r}")
    if problems:
        raise AnswerInvalid(problems)
    return got


class VlmMatcher:
    """Asks a vision-language model through the shared litellm client; validated and retried.

    ``retries`` bounds the answers re-asked after a validation failure; ``call_retries`` and
    ``backoff_s`` the client's retries of transient errors within one ask (``sleep`` waits between).
    """

    name = "vlm"

    def __init__(
        self,
        model: str | None = None,
        *,
        retries: int = 2,
        views: int = 2,
        mock_responses: Sequence[str | BaseException] | None = None,
        api_base: str | None = None,
        timeout_s: float = 120.0,
        call_retries: int = 4,
        backoff_s: float = 1.0,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.model = model or os.environ.get("VIDEO2BT_VLM_MODEL", DEFAULT_MODEL)
        self.retries = retries
        self.views = views
        self.mock_responses = list(mock_responses) if mock_responses is not None else None
        self.api_base = api_base
        self.timeout_s = timeout_s
        self.call_retries = call_retries
        self.backoff_s = backoff_s
        self.sleep = sleep
        self.attempts: list[dict[str, Any]] = []
        """Every exchange of the last match: the answer text and the problems found (for the record)."""
        self.last_messages: list[dict[str, Any]] = []
        """The conversation as last sent (the retry turns carry the diagnostics)."""
        self._renders: dict[str, Any] = {}

    def messages(self, detection: Detection, scene: Scene, constraints: Mapping[int, str]) -> list[dict[str, Any]]:
        """The chat messages: instructions, the annotated image, then each part's renders."""
        from matching.renders import reference_renders

        names = part_names(scene)
        text = render(
            "match.j2",
            masks=list(detection.numbers),
            parts=[{"name": n, "description": describe(scene, n)} for n in names],
            constraints=dict(constraints),
            same_looks=same_looks(scene),
        )
        content: list[dict[str, Any]] = [{"type": "text", "text": text}]
        content.append({"type": "text", "text": "Camera image with numbered masks:"})
        content.append(image_part(png_bytes(annotate(detection))))
        key = scene.model_dump_json()
        if key not in self._renders:
            self._renders = {key: reference_renders(scene, size=192)}
        renders = self._renders[key]
        for n in names:
            content.append({"type": "text", "text": f"Reference renders of `{n}`:"})
            for img in renders[n][: self.views]:
                content.append(image_part(png_bytes(img)))
        return [{"role": "user", "content": content}]

    def _ask(self, messages: list[dict[str, Any]], recorded: Recorded | None) -> str:
        return complete(
            self.model,
            messages,
            VlmAnswer,
            api_base=self.api_base,
            timeout_s=self.timeout_s,
            retries=self.call_retries,
            backoff_s=self.backoff_s,
            sleep=self.sleep,
            completion=recorded,
        )

    def match(self, detection: Detection, scene: Scene, constraints: Mapping[int, str]) -> MatchResult:
        """Ask, validate, retry with the diagnostics; Hungarian over the validated pairs."""
        if not detection.masks:
            raise MatchError("no masks to match: the detector found no parts")
        names = part_names(scene)
        masks = detection.numbers
        messages = self.messages(detection, scene, constraints)
        self.attempts = []
        recorded = Recorded(self.mock_responses) if self.mock_responses is not None else None
        for _ in range(self.retries + 1):
            self.last_messages = messages
            text = self._ask(messages, recorded)
            try:
                got = parse_answer(text, masks, names, constraints)
            except AnswerInvalid as bad:
                self.attempts.append({"answer": text, "problems": bad.problems})
                messages = [
                    *messages,
                    {"role": "assistant", "content": text},
                    {
                        "role": "user",
                        "content": render("match_retry.j2", problems=bad.problems, names=names, masks=masks),
                    },
                ]
                continue
            self.attempts.append({"answer": text, "problems": []})
            import numpy as np

            p = np.full((len(masks), len(names)), 1e-3)
            for mask, name in got.items():
                p[masks.index(mask), names.index(name)] = 1.0
            return assign(p, masks, names, constraints, matcher=self.name)
        last = self.attempts[-1]["problems"] if self.attempts else []
        raise MatchError(f"the VLM {self.model!r} gave no valid match in {self.retries + 1} attempts; last: {last}")
