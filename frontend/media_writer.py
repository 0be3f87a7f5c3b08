"""Encoding with PyAV: write RGB frames (constant or variable frame rate) and mono audio to a media file.

Used to make demonstration clips (the simulator's renders, test fixtures, benchmarks). The file is
written under a temporary name and renamed when complete, so a failure leaves nothing behind.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

AUDIO_CODECS: dict[str, str] = {".wav": "pcm_s16le", ".mp3": "libmp3lame", ".flac": "flac", ".ogg": "libopus"}
"""Audio codec by file suffix for :func:`write_audio`."""


def _audio_stream(container: Any, sample_rate: int, codec: str) -> Any:
    rate = 48000 if codec in ("libopus", "opus") else sample_rate
    stream = container.add_stream(codec, rate=rate)
    stream.layout = "mono"
    stream.time_base = Fraction(1, rate)
    return stream


def _encode_audio(container: Any, stream: Any, audio: npt.NDArray[np.float32], sample_rate: int) -> None:
    import av

    resampler = av.AudioResampler(
        format=stream.format.name, layout="mono", rate=stream.rate, frame_size=stream.codec_context.frame_size or None
    )
    samples = np.ascontiguousarray(np.clip(audio, -1, 1), dtype=np.float32).reshape(1, -1)
    frame = av.AudioFrame.from_ndarray(samples, format="flt", layout="mono")
    frame.sample_rate = sample_rate
    frame.pts = 0
    frame.time_base = Fraction(1, sample_rate)
    for chunk in [*resampler.resample(frame), *resampler.resample(None)]:
        container.mux(stream.encode(chunk))
    container.mux(stream.encode(None))


def write_video(
    path: Path | str,
    frames: Iterable[npt.NDArray[np.uint8]],
    *,
    fps: float = 30.0,
    times: Sequence[float] | None = None,
    audio: npt.NDArray[np.float32] | None = None,
    sample_rate: int = 16000,
    video_codec: str = "libx264",
    audio_codec: str = "aac",
    options: dict[str, str] | None = None,
) -> Path:
    """Encode RGB frames (H×W×3 uint8, even sizes) and optional mono audio; ``times`` gives a variable frame rate."""
    import av

    path = Path(path)
    tmp = path.with_name(f".{path.name}.part{os.getpid()}{path.suffix}")
    try:
        with av.open(str(tmp), mode="w") as container:
            stream: Any = container.add_stream(video_codec, rate=Fraction(fps).limit_denominator(1001))
            stream.pix_fmt = "yuv420p"
            stream.time_base = Fraction(1, 1000)
            stream.codec_context.time_base = Fraction(1, 1000)  # millisecond pts: variable frame rate works
            if options:
                stream.options = options
            sound = _audio_stream(container, sample_rate, audio_codec) if audio is not None else None
            for i, image in enumerate(frames):
                if i == 0:
                    stream.height, stream.width = int(image.shape[0]), int(image.shape[1])
                frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="rgb24")
                frame.pts = round(1000 * (times[i] if times is not None else i / fps))
                frame.time_base = Fraction(1, 1000)
                container.mux(stream.encode(frame))
            container.mux(stream.encode(None))
            if audio is not None:
                _encode_audio(container, sound, audio, sample_rate)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_audio(
    path: Path | str, audio: npt.NDArray[np.float32], sample_rate: int = 16000, codec: str | None = None
) -> Path:
    """Write mono audio; the codec follows the suffix (``.wav`` ``.mp3`` ``.flac`` ``.ogg``) unless given."""
    import av

    path = Path(path)
    codec = codec or AUDIO_CODECS.get(path.suffix.lower())
    if codec is None:
        raise ValueError(f"{path}: unknown audio suffix; known: {sorted(AUDIO_CODECS)}")
    tmp = path.with_name(f".{path.name}.part{os.getpid()}{path.suffix}")
    try:
        with av.open(str(tmp), mode="w") as container:
            _encode_audio(container, _audio_stream(container, sample_rate, codec), audio, sample_rate)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
