"""Which matcher a name stands for: one factory for the CLI, the match stage and the study."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the CLI imports MATCHERS at start-up: keep this module light
    from matching.base import Matcher
    from schemas import Scene

MATCHERS = ("learned", "descriptor", "vlm", "manual")
"""Matcher names; a litellm model name (``provider/model``) also means the VLM matcher with that model."""


def make_matcher(
    name: str, scene: Scene, *, model: str | None = None, mapping: str | None = None, api_base: str | None = None
) -> Matcher:
    """The matcher called ``name`` (``mapping``: the manual matcher's MASK=NAME list or file; ``api_base``:
    where the VLM's OpenAI-compatible server answers)."""
    from matching.errors import MatchError

    if name == "learned":
        from matching.learned import LearnedMatcher

        return LearnedMatcher(scene)
    if name == "descriptor":
        from matching.descriptor import DescriptorMatcher

        return DescriptorMatcher()
    if name == "vlm" or "/" in name:
        from matching.vlm import VlmMatcher

        return VlmMatcher(model or (name if "/" in name else None), api_base=api_base)
    if name == "manual":
        from matching.manual import ManualMatcher, load_mapping

        # no mapping: the person annotates through the review (``match --manual``, or the flow's match review)
        return ManualMatcher(load_mapping(mapping) if mapping else {})
    raise MatchError(f"unknown matcher {name!r}; valid: {', '.join(MATCHERS)}, or a litellm model name")
