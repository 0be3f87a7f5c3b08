"""Stage ``transcribe``: narration → :class:`schemas.Transcript` (faster-whisper, offline)."""

from __future__ import annotations

import json
from pathlib import Path

from schemas import LANGUAGES, Transcript
from tasks.conventions import stage_task
from tasks.spec_contents import SpecArg


def scene_vocabulary(path: Path) -> bytes:
    """What transcription reads of a scene: the names it primes Whisper with, in every language.

    So an edit elsewhere in the scene (a pose, a tool's alias, a constraint) keeps the transcript cached.
    """
    from frontend.transcribe import vocabulary
    from specs import load_scene

    scene = load_scene(path)
    return json.dumps({lang: vocabulary(scene, lang) for lang in LANGUAGES}, ensure_ascii=False).encode()


@stage_task("transcribe", reads=(SpecArg("scene", "scenes", view=scene_vocabulary),), uncached=("media",))
def transcribe_stage(
    media: str, media_sha256: str, scene: str | None = None, language: str | None = None, model_dir: str | None = None
) -> Transcript:
    """Transcribe ``media`` primed with the scene's vocabulary. ``media_sha256`` keys the cache on the content."""
    from frontend.transcribe import TranscribeOptions, stderr_progress, transcribe
    from frontend.transcribe import check_language as _check
    from specs import load_scene

    options = TranscribeOptions(
        language=_check(language) if language else None, model_dir=Path(model_dir) if model_dir else None
    )
    return transcribe(media, options, scene=load_scene(scene), progress=stderr_progress("transcribe"))
