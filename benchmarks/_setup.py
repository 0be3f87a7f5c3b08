"""Shared start of the pipeline benchmarks: a fresh data dir, offline models, Prefect configured."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def fresh_environment(prefix: str) -> Path:
    """A new work folder whose ``home`` is the data dir (as on a fresh machine); call before importing prefect."""
    sys.path.insert(0, str(ROOT))
    work = Path(tempfile.mkdtemp(prefix=prefix))
    os.environ.setdefault("VIDEO2BT_HOME", str(work / "home"))
    os.environ.setdefault("MUJOCO_GL", "egl")
    from flows.prefect_env import configure

    configure()
    return work
