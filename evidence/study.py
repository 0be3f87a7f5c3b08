"""Score visual evidence on rendered demonstrations.

Usage: ``python -m evidence.study [DIR] [--fps N] [--size WxH] [--camera NAME] [--only ID ...]``.

Renders each ``<id>.yaml`` (+ ``.wav``) of DIR (default ``../shared/narrations``) to a demo video with the
project's renderer from camera NAME (default ``demo``), computes :func:`evidence.visual.visual_evidence` from
the video alone (it registers the camera itself), and scores its movements against the sidecar's ground-truth
steps (which it never sees). Prints one JSON object: per item and overall, the share of steps whose part, and
whose (part, target), the evidence got right in order, the share of items whose camera was registered as NAME,
and the evidence time per second of video.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from schemas.evidence import VisualEvidence

DEFAULT_DIR = Path(__file__).resolve().parents[2] / "shared" / "narrations"


def match_steps(evidence: VisualEvidence, steps: Sequence[tuple[str, str]]) -> dict[str, float]:
    """Share of demonstrated (part, target) steps matched in order by the movements: part only, and part with
    target; ``count_ok`` is 1 when there are as many movements as steps."""
    got = [(m.part, m.target) for m in evidence.movements]
    n = max(len(steps), 1)
    part_ok = sum(1 for g, s in zip(got, steps, strict=False) if g[0] == s[0])
    both_ok = sum(1 for g, s in zip(got, steps, strict=False) if g == tuple(s))
    return {"part": part_ok / n, "part_target": both_ok / n, "count_ok": float(len(got) == len(steps))}


def study(
    narrations: Sequence[Path],
    *,
    fps: int = 8,
    size: tuple[int, int] = (320, 240),
    camera: str = "demo",
    workdir: Path | None = None,
) -> dict[str, Any]:
    """Render, extract and score every narration; the summary described in the module docstring."""
    from demo.audio import load_narration
    from demo.render import DemoOptions, render_demo
    from evidence.visual import visual_evidence
    from specs import load_scene

    scene = load_scene()
    options = DemoOptions(fps=fps, width=size[0], height=size[1], camera=camera)
    items: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="evidence_study_") as tmp:
        out_dir = workdir or Path(tmp)
        for path in narrations:
            narration = load_narration(path, scene)
            video = out_dir / f"{narration.id}.mp4"
            truth = render_demo(narration, video, scene=scene, options=options)
            t0 = time.perf_counter()
            evidence = visual_evidence(video, scene)
            dt = time.perf_counter() - t0
            steps = [(s.part, s.target) for s in truth.steps]
            items.append(
                {
                    "id": narration.id,
                    "language": narration.language,
                    **match_steps(evidence, steps),
                    "used": evidence.used,
                    "camera": evidence.camera,
                    "fit_error": evidence.fit_error,
                    "s_per_video_s": round(dt / truth.duration_s, 4),
                    "movements": [m.model_dump() for m in evidence.movements],
                    "truth": steps,
                }
            )
    n_steps = sum(len(i["truth"]) for i in items)
    overall = {
        "part": sum(i["part"] * len(i["truth"]) for i in items) / max(n_steps, 1),
        "part_target": sum(i["part_target"] * len(i["truth"]) for i in items) / max(n_steps, 1),
        "count_ok": sum(i["count_ok"] for i in items) / max(len(items), 1),
        "registered": sum(i["camera"] == camera for i in items) / max(len(items), 1),
        "camera": camera,
        "steps": n_steps,
        "items": len(items),
        "max_s_per_video_s": max((i["s_per_video_s"] for i in items), default=0.0),
        "fps": fps,
        "size": f"{size[0]}x{size[1]}",
    }
    return {"overall": overall, "items": items}


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: see the module docstring."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("dir", nargs="?", type=Path, default=DEFAULT_DIR)
    p.add_argument("--fps", type=int, default=8)
    p.add_argument("--size", default="320x240")
    p.add_argument("--camera", default="demo", help="camera the demonstrations are rendered from (default: demo)")
    p.add_argument("--only", nargs="*", default=None, help="narration ids to run (default: all)")
    args = p.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    paths = sorted(args.dir.glob("*.yaml"))
    if args.only:
        paths = [q for q in paths if q.stem in set(args.only)]
    print(json.dumps(study(paths, fps=args.fps, size=(w, h), camera=args.camera)))


if __name__ == "__main__":
    main()
