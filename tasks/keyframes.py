"""Stage ``keyframes``: the frames that stand for the steps."""

from __future__ import annotations

from pathlib import Path

from schemas import KeyFrame, Transcript
from tasks.conventions import stage_task
from tasks.spec_contents import Sidecar


def audio_only(media: str) -> bool:
    """Whether ``media`` is an audio file (no video stream): it has no key frames and no visual evidence."""
    from frontend.media import probe

    return not probe(media).has_video


def keyframe_sidecar(video: str) -> Path | None:
    """The manual key-frame file the stage reads next to ``video`` (its contents key the cache)."""
    from frontend.keyframes import sidecar_path

    return sidecar_path(video)


@stage_task("keyframes", reads=(Sidecar("video", keyframe_sidecar),), uncached=("video",))
def keyframes_stage(
    video: str, video_sha256: str, transcript: Transcript | None = None, at: tuple[float, ...] = ()
) -> tuple[KeyFrame, ...]:
    """Automatic + narration-aligned key frames, or the manual times (``at``, else a sidecar YAML next to the video);
    none for an audio file (a narration alone plans from its words)."""
    from frontend.errors import NoVideoFramesError
    from frontend.keyframes import load_sidecar, select_keyframes
    from frontend.transcribe import stderr_progress

    manual: list[float] | None = list(at) if at else None
    if manual is None:
        sidecar = keyframe_sidecar(video)
        manual = load_sidecar(sidecar) if sidecar is not None else None
    if audio_only(video):
        if manual is not None:  # asked-for frames of a file that has none: say so rather than drop them
            raise NoVideoFramesError(f"{video}: is audio only, so it has no key frames at {manual} s; drop --at")
        return ()
    frames = select_keyframes(video, transcript=transcript, manual=manual, progress=stderr_progress("keyframes"))
    return tuple(frames)
