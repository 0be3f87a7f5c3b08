"""How much visual evidence weighs when the offline interpreter scores a step.

The offline interpreter uses it to fill what the narration leaves vague ("put this one there"):
a movement that overlaps a step's sentences in time adds weight to its part and target. The
perception stage (or a person) produces it; the interpreter never requires it.
"""

from __future__ import annotations

PART_WEIGHT = 2.5
NOT_SEEN = 6.0
"""Penalty for a part the video shows never moving: a bare fragment plus a verb ("…wheel, now it's in")
should not become a step for a part that stayed where it was; a clearly named step still outweighs it."""
TARGET_WEIGHT = 1.5
