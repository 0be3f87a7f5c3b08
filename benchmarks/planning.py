"""Planning speed: plan time / video duration for a ~30 s narrated demo with offline defaults, and a cached rerun;
and what camera registration costs the evidence stage.

Prints one JSON object. The demo is rendered here (piper narration of the 5-step assembly); the first plan
runs every stage, the second finds them all in Prefect's cache. ``evidence`` times visual evidence on that video
with registration (the default: the camera is looked for among the named ones) and without (the true camera
given, only checked), and the same on the demo rendered from a pose near the ``side`` viewpoint that is no named
camera (registration refines the pose there; without it the true pose is given, as to the old calibrated path).

Prefect's ephemeral server is started (and timed, ``prefect_server_start_s``) before the first plan, so ``plan_s`` is
the plan itself and ``plan_with_server_s`` what a first ``video2bt plan`` on a fresh data dir costs;
``prefect_server_restart_s``: the server's start in a later process (its database made already). ``load_scene``:
reading the scene spec (and its domain) with PyYAML's Python safe loader (before) and its libyaml one (now).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from _setup import fresh_environment

SAY = (  # about 30 s of speech for the five steps
    "First I take the large gear from the table and slide it all the way down onto the left shaft.",
    "Next I pick up the double gear and push it onto the middle shaft until it sits on the plate.",
    "Now the medium gear goes on top of the double gear, so that their teeth mesh with each other.",
    "Then I put the small gear onto the right shaft, right next to the double gear.",
    "Finally I lay the cover plate over all three shafts, so that it rests on the base plate.",
)


def _best_s(fn: Any, repeats: int = 3) -> tuple[float, Any]:
    """The best wall time of ``repeats`` calls of ``fn``, and its last result."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def evidence_cost(video: Path, off_video: Path, filmed: Any, off_camera: str, duration_s: float) -> dict[str, Any]:
    """Visual evidence with camera registration (the default) and without it (the true camera given, only checked,
    as when the camera was assumed calibrated) on ``video`` (from the demo camera) and on ``off_video`` (from
    ``off_camera``, a camera of the scene copy ``filmed`` only)."""
    from evidence.visual import visual_evidence
    from specs import load_scene

    scene = load_scene()
    out: dict[str, Any] = {}
    for key, path, known, camera in (
        ("demo_camera", video, scene, "demo"),
        ("near_viewpoint", off_video, filmed, off_camera),
    ):
        with_s, found = _best_s(lambda p=path: visual_evidence(p, scene))
        without_s, told = _best_s(lambda p=path, k=known, c=camera: visual_evidence(p, k, camera=c))
        out[key] = {
            "with_registration_s": round(with_s, 3),
            "without_registration_s": round(without_s, 3),
            "registration_ratio": round(with_s / without_s, 3),
            "with_registration_per_video_s": round(with_s / duration_s, 4),
            "registered": found.summary(),
            "movements": len(found.movements),
            "movements_without_registration": len(told.movements),
        }
    return out


def prefect_server_start() -> float:
    """Seconds until Prefect's ephemeral server of this process answers (the first plan would start it)."""
    from prefect.client.orchestration import get_client

    t0 = time.perf_counter()
    with get_client(sync_client=True) as client:
        client.api_healthcheck()
    return time.perf_counter() - t0


def prefect_server_restart() -> float:
    """What :func:`prefect_server_start` costs a later ``video2bt`` process: timed in a child process on the same
    Prefect home, its database made already (the first start on a fresh data dir also creates and migrates it)."""
    import subprocess
    import sys

    code = (
        "import time; t0 = time.perf_counter()\n"
        "from prefect.client.orchestration import get_client\n"
        "with get_client(sync_client=True) as c: c.api_healthcheck()\n"
        "print(time.perf_counter() - t0)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300)
    return float(done.stdout.split()[-1])


def spec_reading() -> dict[str, float]:
    """One ``load_scene()`` (the scene and its domain, read and checked) with PyYAML's Python safe loader (before)
    and its libyaml one (now), best of five each; a plan reads its specs about a dozen times."""
    import yaml

    from specs import load_scene, loader

    out = {}
    for name, chosen in (("python_loader_s", yaml.SafeLoader), ("libyaml_loader_s", loader.YAML_LOADER)):
        saved, loader.YAML_LOADER = loader.YAML_LOADER, chosen
        try:
            out[name] = round(_best_s(load_scene, repeats=5)[0], 3)
        finally:
            loader.YAML_LOADER = saved
    return out


def main() -> None:
    work = fresh_environment("video2bt-bench-planning-")
    from demo.audio import synthesize_narration
    from demo.render import render_demo
    from flows.pipelines import plan_flow
    from specs import load_assembly, load_scene
    from storage import Store

    scene = load_scene()
    steps = load_assembly("gearset_5").steps
    video = work / "demo.mp4"
    t0 = time.perf_counter()
    truth = render_demo(synthesize_narration(steps, SAY, scene), video, scene=scene)
    render_s = time.perf_counter() - t0

    server_s = prefect_server_start()
    t0 = time.perf_counter()
    first = plan_flow(str(video))
    first_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    second = plan_flow(str(video))
    second_s = time.perf_counter() - t0
    with Store() as store:
        stage_s = {k.removeprefix("stage_seconds."): v for k, (v, _u) in store.metrics(first["run_id"]).items()}

    from demo.render import DemoOptions
    from schemas.scene import Viewpoint

    near_side = Viewpoint(name="near_side", position=(0.56, 0.60, 0.53), target=(0.48, 0.02, 0.0), fovy=43.0)
    filmed = scene.model_copy(update={"viewpoints": (*scene.viewpoints, near_side)})
    off_video = work / "near_side.mp4"
    render_demo(
        synthesize_narration(steps, SAY, scene), off_video, scene=filmed, options=DemoOptions(camera=near_side.name)
    )
    evidence = evidence_cost(video, off_video, filmed, near_side.name, truth.duration_s)
    stages = {k: v for k, v in stage_s.items() if not k.startswith("store.")}
    print(json.dumps({
        "video_duration_s": round(truth.duration_s, 2),
        "render_s": round(render_s, 2),
        "prefect_server_start_s": round(server_s, 2),
        "prefect_server_restart_s": round(prefect_server_restart(), 2),
        "plan_s": round(first_s, 2),
        "plan_time_per_video_s": round(first_s / truth.duration_s, 3),
        "plan_with_server_s": round(server_s + first_s, 2),
        "plan_with_server_per_video_s": round((server_s + first_s) / truth.duration_s, 3),
        "stages_s": {k: round(v, 2) for k, v in stage_s.items()},
        "stages_time_per_video_s": round(sum(stages.values()) / truth.duration_s, 3),
        "load_scene": spec_reading(),
        "cached_rerun_s": round(second_s, 2),
        "cached_stages": second["stages"],
        "subtasks": len(first["plan"]["task"]["subtasks"]),
        "evidence": evidence,
    }))  # fmt: skip


if __name__ == "__main__":
    main()
