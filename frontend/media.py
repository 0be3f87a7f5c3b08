"""Decoding with PyAV: video frames with timestamps, and the audio track as 16 kHz mono float32.

Accepts what people record (mp4/H.264/AAC, mov, mkv/webm with VP8/VP9/Opus, a phone's variable frame
rate) and plain audio files (wav, mp3, flac, ogg …). Every failure is a :class:`MediaError` subclass
that says what was wrong with which file.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from frontend.errors import CorruptMediaError, NoAudioError, NotMediaError, NoVideoFramesError

SAMPLE_RATE = 16000
ProgressFn = Callable[[float, float], None]
"""Called with (seconds decoded, total seconds)."""

_MAGIC: tuple[tuple[int, bytes], ...] = (
    (4, b"ftyp"),  # mp4 / mov / m4a
    (4, b"moov"),
    (4, b"mdat"),
    (4, b"wide"),
    (4, b"free"),
    (0, b"\x1a\x45\xdf\xa3"),  # Matroska / WebM
    (0, b"RIFF"),  # wav / avi
    (0, b"RF64"),
    (0, b"fLaC"),
    (0, b"OggS"),
    (0, b"ID3"),  # mp3 with tags
    (0, b"\xff\xfb"),  # mp3 frame sync
    (0, b"\xff\xf3"),
    (0, b"\xff\xf2"),
    (0, b"\xff\xf1"),  # ADTS AAC
    (0, b"\xff\xf9"),
    (0, b"FORM"),  # aiff
    (0, b"\x00\x00\x01\xba"),  # MPEG-PS
    (0, b"\x47"),  # MPEG-TS sync byte
)
"""File signatures of media containers: such a file that fails to open is corrupt, not 'not media'."""


@dataclass(frozen=True)
class MediaInfo:
    """What a media file holds."""

    path: str
    format: str
    duration_s: float
    has_audio: bool
    has_video: bool
    width: int = 0
    height: int = 0
    fps: float = 0.0


@dataclass(frozen=True)
class Frame:
    """One decoded video frame: its index in decode order, its presentation time and RGB pixels (H×W×3)."""

    index: int
    time_s: float
    image: npt.NDArray[np.uint8]


def _looks_like_media(path: Path) -> bool:
    try:
        with path.open("rb") as handle:
            head = handle.read(16)
    except OSError:
        return False
    return any(head[offset : offset + len(magic)] == magic for offset, magic in _MAGIC)


@contextlib.contextmanager
def open_container(path: Path | str) -> Iterator[Any]:
    """Open ``path`` with PyAV; a missing or non-media file is :class:`NotMediaError`, a damaged one corrupt."""
    import av

    path = Path(path)
    if not path.is_file():
        raise NotMediaError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise NotMediaError(f"{path}: the file is empty")
    try:
        container = av.open(str(path), mode="r")
    except av.FFmpegError as exc:
        if _looks_like_media(path):
            raise CorruptMediaError(f"{path}: damaged or truncated media file ({exc.strerror or exc})") from exc
        raise NotMediaError(
            f"{path}: not an audio or video file; expected a video (mp4, mov, mkv, webm …) or audio (wav, mp3, flac)"
        ) from exc
    try:
        if not container.streams.audio and not container.streams.video:
            raise NotMediaError(f"{path}: holds no audio or video stream")
        yield container
    finally:
        container.close()


def _duration(container: Any, stream: Any) -> float:
    if stream.duration is not None and stream.time_base is not None:
        return float(stream.duration * stream.time_base)
    if container.duration is not None:
        return float(container.duration) / 1_000_000
    return 0.0


def probe(path: Path | str) -> MediaInfo:
    """Container format, duration and streams of a media file, without decoding it."""
    with open_container(path) as container:
        video = container.streams.video[0] if container.streams.video else None
        duration = float(container.duration) / 1_000_000 if container.duration is not None else 0.0
        fps = 0.0
        if video is not None:
            rate = video.average_rate or video.guessed_rate
            fps = float(rate) if rate else 0.0
            duration = duration or _duration(container, video)
        return MediaInfo(
            path=str(path),
            format=str(container.format.name),
            duration_s=duration,
            has_audio=bool(container.streams.audio),
            has_video=video is not None,
            width=int(video.codec_context.width) if video is not None else 0,
            height=int(video.codec_context.height) if video is not None else 0,
            fps=fps,
        )


def _riff_shortfall(path: Path | str) -> int:
    """Bytes a RIFF/WAVE file is missing against the size its header declares (0 when complete or not RIFF)."""
    path = Path(path)
    with path.open("rb") as handle:
        head = handle.read(12)
    if len(head) < 12 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
        return 0
    declared = int.from_bytes(head[4:8], "little") + 8
    if declared in (8, 0xFFFFFFFF + 8):  # streamed WAV: size unknown
        return 0
    return max(0, declared - path.stat().st_size)


def _check_complete(path: Path | str, decoded_end: float, expected: float, what: str) -> None:
    if expected > 1.0 and decoded_end < 0.9 * expected - 0.5:
        raise CorruptMediaError(
            f"{path}: truncated {what}: decoded {decoded_end:.2f} s of the {expected:.2f} s the file declares"
        )


def decode_audio(
    path: Path | str, sample_rate: int = SAMPLE_RATE, *, progress: ProgressFn | None = None
) -> npt.NDArray[np.float32]:
    """The first audio stream, resampled to ``sample_rate`` Hz mono float32 in [-1, 1]."""
    import av

    chunks: list[npt.NDArray[np.float32]] = []
    with open_container(path) as container:
        if not container.streams.audio:
            raise NoAudioError(f"{path}: has no audio stream, so there is no narration to transcribe")
        stream = container.streams.audio[0]
        expected = _duration(container, stream)
        resampler = av.AudioResampler(format="flt", layout="mono", rate=sample_rate)
        decoded = 0
        try:
            for frame in container.decode(stream):
                for out in resampler.resample(frame):
                    chunks.append(np.asarray(out.to_ndarray(), dtype=np.float32).reshape(-1))
                decoded += frame.samples / (frame.sample_rate or sample_rate)
                if progress and expected:
                    progress(min(decoded, expected), expected)
            for out in resampler.resample(None):
                chunks.append(np.asarray(out.to_ndarray(), dtype=np.float32).reshape(-1))
        except av.FFmpegError as exc:
            raise CorruptMediaError(f"{path}: the audio stream is damaged ({exc.strerror or exc})") from exc
        _check_complete(path, decoded, expected, "audio")
        missing = _riff_shortfall(path)
        if missing:
            raise CorruptMediaError(f"{path}: truncated WAV file: {missing} bytes of the declared size are missing")
    audio = np.concatenate(chunks) if chunks else np.zeros(0, dtype=np.float32)
    return np.clip(audio, -1.0, 1.0).astype(np.float32, copy=False)


def iter_video_frames(path: Path | str, *, progress: ProgressFn | None = None) -> Iterator[tuple[int, float, Any]]:
    """``(index, time_s, av.VideoFrame)`` for every frame of the first video stream, times from 0.

    Raises :class:`NoVideoFramesError` when there is no video stream or it yields no frame, and
    :class:`CorruptMediaError` when decoding fails or the stream ends well before its declared duration.
    """
    import av

    with open_container(path) as container:
        if not container.streams.video:
            raise NoVideoFramesError(f"{path}: has no video stream")
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        expected = _duration(container, stream)
        base = stream.time_base or Fraction(1, 1)
        start = float(stream.start_time * base) if stream.start_time is not None else 0.0
        rate = float(stream.average_rate or stream.guessed_rate or 30)
        index = -1
        last = 0.0
        try:
            for frame in container.decode(stream):
                index += 1
                t = float(frame.pts * base) - start if frame.pts is not None else index / rate
                last = max(last, t)
                if progress and expected and index % 30 == 0:
                    progress(min(t, expected), expected)
                yield index, max(t, 0.0), frame
        except av.FFmpegError as exc:
            raise CorruptMediaError(f"{path}: the video stream is damaged ({exc.strerror or exc})") from exc
        if index < 0:
            raise NoVideoFramesError(f"{path}: the video stream has zero frames")
        _check_complete(path, last + 1.0 / rate, expected, "video")


def iter_frames(
    path: Path | str, *, width: int | None = None, height: int | None = None, progress: ProgressFn | None = None
) -> Iterator[Frame]:
    """Every frame as RGB :class:`Frame` (optionally scaled to ``width``×``height`` by swscale)."""
    for index, t, frame in iter_video_frames(path, progress=progress):
        yield Frame(index, t, frame.to_ndarray(format="rgb24", width=width, height=height))
