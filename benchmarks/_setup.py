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


def peak_rss_mib() -> dict[str, float]:
    """Peak resident memory so far (MiB): of this process, and of the largest child it waited for (ffmpeg,
    a model server …), from ``getrusage``; #30 asks the demo and one execution trial to stay under 2 GiB."""
    import resource

    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: KiB
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return {"process": round(own, 1), "largest_child": round(child, 1)}
