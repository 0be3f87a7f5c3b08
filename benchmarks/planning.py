"""Planning speed: plan time / video duration for a ~30 s narrated demo with offline defaults, and a cached rerun.

Prints one JSON object. The demo is rendered here (piper narration of the 5-step assembly); the first plan
runs every stage, the second finds them all in Prefect's cache.
"""

from __future__ import annotations

import json
import time

from _setup import fresh_environment

SAY = (  # about 30 s of speech for the five steps
    "First I take the large gear from the table and slide it all the way down onto the left shaft.",
    "Next I pick up the double gear and push it onto the middle shaft until it sits on the plate.",
    "Now the medium gear goes on top of the double gear, so that their teeth mesh with each other.",
    "Then I put the small gear onto the right shaft, right next to the double gear.",
    "Finally I lay the cover plate over all three shafts, so that it rests on the base plate.",
)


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

    t0 = time.perf_counter()
    first = plan_flow(str(video))
    first_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    second = plan_flow(str(video))
    second_s = time.perf_counter() - t0
    with Store() as store:
        stage_s = {k.removeprefix("stage_seconds."): v for k, (v, _u) in store.metrics(first["run_id"]).items()}
    print(json.dumps({
        "video_duration_s": round(truth.duration_s, 2),
        "render_s": round(render_s, 2),
        "plan_s": round(first_s, 2),
        "plan_time_per_video_s": round(first_s / truth.duration_s, 3),
        "stages_s": {k: round(v, 2) for k, v in stage_s.items()},
        "stages_time_per_video_s": round(sum(stage_s.values()) / truth.duration_s, 3),
        "cached_rerun_s": round(second_s, 2),
        "cached_stages": second["stages"],
        "subtasks": len(first["plan"]["task"]["subtasks"]),
    }))  # fmt: skip


if __name__ == "__main__":
    main()
