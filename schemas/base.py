"""The base every contract inherits: frozen values that reject unknown fields."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict

Language = Literal["en", "de", "zh"]
"""Narration languages the product understands."""

LANGUAGES: tuple[Language, ...] = ("en", "de", "zh")


class Frozen(BaseModel):
    """Immutable pydantic model; unknown fields are an error, bytes travel as base64 in JSON."""

    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        ser_json_bytes="base64",
        val_json_bytes="base64",
    )
