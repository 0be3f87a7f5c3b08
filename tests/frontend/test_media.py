"""Decoding real containers made here with PyAV, and every bad-input error with its own exit code."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from frontend.errors import (
    CorruptMediaError,
    MediaError,
    NoAudioError,
    NotMediaError,
    NoVideoFramesError,
    SilentAudioError,
    UnsupportedLanguageError,
)
from frontend.media import decode_audio, iter_frames, probe
from frontend.media_writer import write_audio, write_video

SR = 16000
FPS = 25


def tone(seconds: float = 2.0, hz: float = 440.0, rate: int = SR) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    return (0.3 * np.sin(2 * np.pi * hz * t)).astype(np.float32)


def frames(n: int = 50) -> list[np.ndarray]:
    """A moving bright square on grey, so frames differ and their order is checkable."""
    out = []
    for i in range(n):
        img = np.full((96, 128, 3), 60, np.uint8)
        img[30:60, 2 * i % 100 : 2 * i % 100 + 24] = 230
        out.append(img)
    return out


VIDEO_KINDS = [
    ("clip.mp4", "libx264", "aac"),
    ("clip.mov", "libx264", "aac"),
    ("clip.mkv", "libvpx-vp9", "libopus"),
    ("clip.webm", "libvpx-vp9", "libopus"),
]


@pytest.mark.parametrize(("name", "vcodec", "acodec"), VIDEO_KINDS)
def test_containers_decode_frames_with_times_and_16k_mono_audio(tmp_path: Path, name: str, vcodec: str, acodec: str):
    path = write_video(tmp_path / name, frames(), fps=FPS, audio=tone(), video_codec=vcodec, audio_codec=acodec)
    info = probe(path)
    assert info.has_audio and info.has_video and (info.width, info.height) == (128, 96)
    decoded = list(iter_frames(path))
    assert len(decoded) == 50
    assert [f.index for f in decoded] == list(range(50))
    np.testing.assert_allclose([f.time_s for f in decoded], np.arange(50) / FPS, atol=0.002)
    assert decoded[10].image.shape == (96, 128, 3) and decoded[10].image.dtype == np.uint8
    # the square moved: the bright column range shifts by 2 px a frame
    assert decoded[10].image[45, 22:42, 0].mean() > 200 and decoded[10].image[45, 0:18, 0].mean() < 100
    audio = decode_audio(path)
    assert audio.dtype == np.float32 and audio.ndim == 1
    assert abs(len(audio) / SR - 2.0) < 0.1  # codec priming/padding only
    spectrum = np.abs(np.fft.rfft(audio[SR // 4 : SR // 4 + SR]))
    assert abs(int(np.argmax(spectrum)) - 440) <= 2  # 1 s window: bin = Hz; resampled from 48 kHz for opus


def test_variable_frame_rate_keeps_each_frames_own_timestamp(tmp_path: Path):
    gaps = np.random.default_rng(7).uniform(0.02, 0.08, size=40)
    times = np.concatenate([[0.0], np.cumsum(gaps[:-1])])
    path = write_video(tmp_path / "phone.mp4", frames(40), times=list(times), audio=tone(2.5))
    decoded = list(iter_frames(path))
    np.testing.assert_allclose([f.time_s for f in decoded], times, atol=0.0015)


@pytest.mark.parametrize("suffix", [".wav", ".mp3", ".flac", ".ogg"])
def test_audio_files_decode_to_16k_mono(tmp_path: Path, suffix: str):
    path = write_audio(tmp_path / f"narration{suffix}", tone(1.5, 330.0, 22050), sample_rate=22050)
    audio = decode_audio(path)
    assert abs(len(audio) / SR - 1.5) < 0.08
    spectrum = np.abs(np.fft.rfft(audio[: SR // 2]))  # 0.5 s window: 2 Hz a bin
    assert abs(2 * int(np.argmax(spectrum)) - 330) <= 4
    assert 0.25 < float(np.abs(audio).max()) < 0.35
    with pytest.raises(NoVideoFramesError):
        next(iter(iter_frames(path)))


def test_error_kinds_have_distinct_exit_codes():
    kinds = [
        NotMediaError,
        CorruptMediaError,
        NoAudioError,
        SilentAudioError,
        NoVideoFramesError,
        UnsupportedLanguageError,
    ]
    codes = [k.exit_code for k in kinds]
    assert len(set(codes)) == len(codes) and MediaError.exit_code not in codes
    assert all(issubclass(k, MediaError) for k in kinds)


def test_not_a_media_file(tmp_path: Path):
    text = tmp_path / "notes.mp4"
    text.write_text("these are my notes, not a video\n" * 20)
    with pytest.raises(NotMediaError, match="not an audio or video file"):
        decode_audio(text)
    with pytest.raises(NotMediaError, match="no such file"):
        probe(tmp_path / "missing.mp4")
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    with pytest.raises(NotMediaError, match="empty"):
        decode_audio(empty)


def test_truncated_files_are_corrupt(tmp_path: Path):
    mp4 = write_video(tmp_path / "cut.mp4", frames(), fps=FPS, audio=tone())
    data = mp4.read_bytes()
    mp4.write_bytes(data[: len(data) // 2])  # the moov index is lost
    with pytest.raises(CorruptMediaError):
        decode_audio(mp4)
    wav = write_audio(tmp_path / "cut.wav", tone(4.0))
    data = wav.read_bytes()
    wav.write_bytes(data[: len(data) // 3])  # the header still says 4 s
    with pytest.raises(CorruptMediaError, match="truncated"):
        decode_audio(wav)
    mkv = write_video(tmp_path / "cut.mkv", frames(100), fps=FPS, video_codec="libvpx-vp9", audio=None)
    data = mkv.read_bytes()
    mkv.write_bytes(data[: len(data) // 3])
    with pytest.raises(CorruptMediaError, match="truncated"):
        list(iter_frames(mkv))


def test_missing_streams(tmp_path: Path):
    silent_film = write_video(tmp_path / "mute.mp4", frames(10), fps=FPS)
    with pytest.raises(NoAudioError, match="no audio stream"):
        decode_audio(silent_film)
    assert len(list(iter_frames(silent_film))) == 10


def test_video_with_zero_frames(tmp_path: Path):
    path = write_video(
        tmp_path / "none.mkv", [], fps=FPS, audio=tone(1.0), video_codec="libvpx-vp9", audio_codec="libopus"
    )
    with pytest.raises(NoVideoFramesError, match="zero frames"):
        list(iter_frames(path))
