"""Stage ``transcribe``: narration → :class:`schemas.Transcript` (faster-whisper, offline)."""

from __future__ import annotations

from pathlib import Path

from schemas import Transcript
from tasks.conventions import stage_task


@stage_task("transcribe", code=("schemas", "specs", "perception"))
def transcribe_stage(
    media: str, media_sha256: str, scene: str = "gearset", language: str | None = None, model_dir: str | None = None
) -> Transcript:
    """Transcribe ``media`` primed with the scene's vocabulary. ``media_sha256`` keys the cache on the content."""
    from frontend.transcribe import TranscribeOptions, stderr_progress, transcribe
    from frontend.transcribe import check_language as _check
    from specs import load_scene

    options = TranscribeOptions(
        language=_check(language) if language else None, model_dir=Path(model_dir) if model_dir else None
    )
    return transcribe(media, options, scene=load_scene(scene), progress=stderr_progress("transcribe"))
