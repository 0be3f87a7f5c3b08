"""The root of every error video2bt raises on purpose, and the one catalogue of exit codes.

Each package family has its own root (``SpecError``, ``StoreError``, ``BTError`` …) that derives
from :class:`Video2BTError`, so the CLI can report any of them as one readable message and exit with
the error's code.

An error **kind** is a class that sets ``exit_code`` in its own body; a subclass that does not set it
belongs to its parent's kind. Every kind takes its code from :class:`ExitCode`, and no two kinds
share one (``tests/schemas/test_errors.py`` checks both over every module of every package).
"""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    """Every exit status of the ``video2bt`` command; :data:`MEANING` says what each one means."""

    OK = 0
    ERROR = 1
    USAGE = 2
    STORE = 3
    STORE_LOCKED = 4
    EXECUTION = 5
    PIPELINE = 6
    SERVER = 7
    PLANNING = 8
    SPEC = 9
    BT = 10
    SIM = 11
    MATCH = 12
    DETECTION = 13
    PERCEPTION = 14
    REVIEW_TIMEOUT = 15
    MATCH_FEEDBACK = 16
    RUNNER = 17
    DEMO = 18
    MODEL_CALL = 19
    STORE_VERSION = 20
    STORE_UNREACHABLE = 21
    SERVER_AUTH = 22
    MEDIA = 40
    NOT_MEDIA = 41
    CORRUPT_MEDIA = 42
    NO_AUDIO = 43
    SILENT_AUDIO = 44
    NO_VIDEO_FRAMES = 45
    UNSUPPORTED_LANGUAGE = 46
    SPEECH_MODEL = 47
    KEYFRAME_SPEC = 48
    EVIDENCE = 49
    INTERRUPTED = 130


MEANING: dict[ExitCode, str] = {
    ExitCode.OK: "success",
    ExitCode.ERROR: "an error of no more specific kind",
    ExitCode.USAGE: "bad command line (argparse's usage error; no video2bt error uses it)",
    ExitCode.STORE: "the artifact store cannot do what was asked (no store yet, unknown run or artifact)",
    ExitCode.STORE_LOCKED: "another video2bt process holds the artifact store",
    ExitCode.EXECUTION: "a plan cannot be executed as asked (bad option, plan and assembly disagree)",
    ExitCode.PIPELINE: "a flow cannot start with its inputs (missing video, no demonstrations, bad --at)",
    ExitCode.SERVER: "the Prefect server could not be reached or started",
    ExitCode.PLANNING: "interpretation, refinement or synthesis produced no valid plan",
    ExitCode.SPEC: "a spec file is unreadable, invalid against its schema, or semantically wrong",
    ExitCode.BT: "a behaviour tree, plan or XML document is invalid, or cannot be synthesized",
    ExitCode.SIM: "the simulation could not be built, stepped or driven as asked",
    ExitCode.MATCH: "masks could not be matched to object names (bad constraint, no valid answer)",
    ExitCode.DETECTION: "the camera image could not be turned into part masks",
    ExitCode.PERCEPTION: "perception (masks, tracking, pose, world-state update) got unusable input",
    ExitCode.REVIEW_TIMEOUT: "nobody answered a review in time",
    ExitCode.MATCH_FEEDBACK: "a match review's feedback cannot be read",
    ExitCode.RUNNER: "a task runner cannot be made from the options given",
    ExitCode.DEMO: "a demonstration cannot be rendered (bad narration, missing audio, unknown part)",
    ExitCode.MODEL_CALL: "a model (LLM/VLM through litellm) could not be asked: provider error, retries spent",
    ExitCode.STORE_VERSION: "the artifact store was written by a newer video2bt (newer schema version)",
    ExitCode.STORE_UNREACHABLE: "a shared artifact store (PostgreSQL) cannot be reached or refused the login",
    ExitCode.SERVER_AUTH: "the Prefect server refused the credentials (PREFECT_API_AUTH_STRING missing or wrong)",
    ExitCode.MEDIA: "the media front-end failed in a way of no more specific kind",
    ExitCode.NOT_MEDIA: "the file is not an audio or video file (or does not exist)",
    ExitCode.CORRUPT_MEDIA: "the file looks like media but is truncated or damaged",
    ExitCode.NO_AUDIO: "the file has no audio stream to transcribe",
    ExitCode.SILENT_AUDIO: "the audio holds only silence",
    ExitCode.NO_VIDEO_FRAMES: "the file has no video stream, or it decodes to no frames",
    ExitCode.UNSUPPORTED_LANGUAGE: "the narration's language is not English, German or Chinese",
    ExitCode.SPEECH_MODEL: "the speech model is missing, incomplete, or fails its checksum",
    ExitCode.KEYFRAME_SPEC: "manual key-frame times are malformed or outside the video",
    ExitCode.EVIDENCE: "visual evidence cannot be computed (unreadable video, unknown camera)",
    ExitCode.INTERRUPTED: "interrupted (Ctrl-C)",
}
"""One line per exit code: what it means (the README's table lists the same)."""


class Video2BTError(Exception):
    """An error with a message meant for the user: what was wrong, where, what to do."""

    exit_code: int = ExitCode.ERROR
