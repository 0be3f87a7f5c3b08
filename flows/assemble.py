"""Flows ``match``, ``execute`` and ``assemble`` (= plan → match → execute), and the end-to-end ``demo``.

Each stage is a cached task; this module wires them, resolves the match review, and stores the results.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flows.plan import PlanOptions, plan_stages
from flows.stages import RunContext, review_rounds, run_stage
from schemas import BTPlan, ExecutionReport, MatchOutcome, MatchResult, PipelineSpec, ReviewPolicy, RobotSpec
from schemas.match import DetectionEdit
from tasks.execute import execute_stage
from tasks.match import match_stage


@dataclass(frozen=True)
class ExecuteOptions:
    """How the plan is executed: disturbance type, seed, where the robot-camera video goes."""

    disturbance: str = "none"
    seed: int = 0
    video: str | None = None
    recovery: bool = True
    robot: RobotSpec | None = None
    """the robot to drive; None: the pipeline spec's execute stage says (default the simulated Panda)"""
    groot2: str | None = None
    """``[ADDRESS:]PORT`` to publish the running tree on for Groot2 (None: no publisher)"""


def match_stages(
    ctx: RunContext, pipeline: PipelineSpec, review: ReviewPolicy | None, poll_interval_s: int | None, seed: int = 0
) -> MatchOutcome:
    """Name the parts in the cell's first view, reviewed in rounds as the plans are (``review_rounds`` in the
    pipeline spec): feedback ("3=gear1, gear3 @ 412,230, 4+7=cover_plate, split 5") fixes names and detection for
    a rematch, which is reviewed again; each round's numbers are the ones its picture shows. Feedback that
    cannot be read is asked again and never stored."""
    from matching.feedback import parse_feedback
    from specs import load_scene

    spec = pipeline.stage("match")
    scene = load_scene(pipeline.scene)
    outcome: MatchOutcome = run_stage(
        ctx, "match", match_stage, pipeline.scene, spec.backend, (), seed, None, (), spec.fallback(), spec.api_base,
        artifacts=_match_artifacts,
    )  # fmt: skip
    pairs: dict[int, str] = {}  # what every round so far asked
    edits: tuple[DetectionEdit, ...] = ()

    def rematch(_shown: MatchOutcome, feedback: str, n: int) -> MatchOutcome:
        nonlocal edits
        fix = parse_feedback(feedback, scene)
        edits = (*edits, *fix.edits)  # a later round's numbers are those after the earlier rounds' edits
        pairs.update(fix.pairs)
        return run_stage(
            ctx, "rematch" if n == 1 else f"rematch_{n}", match_stage, pipeline.scene, spec.backend,
            tuple(sorted(pairs.items())), seed, None, edits, spec.fallback(), spec.api_base,
            artifacts=_match_artifacts,
        )  # fmt: skip

    return review_rounds(
        ctx, "match", outcome, lambda o, note: f"{note}\n\n{_match_markdown(o)}" if note else _match_markdown(o),
        rematch, pipeline, review, poll_interval_s, readable=lambda text: parse_feedback(text, scene), what="match",
    )  # fmt: skip


def execute_stages(
    ctx: RunContext, plan: BTPlan, pipeline: PipelineSpec, opts: ExecuteOptions, match: MatchResult | None = None
) -> ExecutionReport:
    """Run the plan on the simulated Panda (Algorithm 1 with recovery), perception seeded from the
    approved ``match``, and store the report."""
    spec = pipeline.stage("execute")
    tick_hz = float(spec.options.get("tick_hz", 10))
    perception = str(spec.options.get("perception", "runtime"))
    robot = opts.robot or spec.robot()
    franka = robot.kind == "franka"
    video = None if franka else opts.video  # the robot-camera video is the MuJoCo plant's
    # a real world, or a run someone watches in Groot2: never cached
    live = franka or opts.groot2 is not None
    task = execute_stage.with_options(refresh_cache=True) if live else execute_stage
    watch = {"groot2": opts.groot2} if opts.groot2 is not None else {}
    report: ExecutionReport = run_stage(
        ctx, "execute", task, plan, opts.disturbance, opts.seed, opts.recovery, video, perception,
        tick_hz, match, robot, artifacts=lambda r: {"report": r}, **watch,
    )  # fmt: skip
    if video and not Path(video).is_file():
        # the cached report's video was deleted since: run once more to write it
        report = execute_stage.with_options(refresh_cache=True)(
            plan, opts.disturbance, opts.seed, opts.recovery, video, perception, tick_hz, match, robot
        )
        ctx.record("execute", {"report": report})
    ctx.store.save_execution(ctx.run_id, "execute", report)
    ctx.store.save_metrics(
        ctx.run_id,
        {"TS": (report.ts, "fraction"), "CR": (report.cr, "fraction")}
        | ({"DRR": (report.drr, "fraction")} if report.drr is not None else {}),
    )
    return report


def assemble_stages(
    ctx: RunContext, video: str, sha: str, pipeline: PipelineSpec, plan_opts: PlanOptions, exec_opts: ExecuteOptions
) -> tuple[BTPlan, MatchOutcome, ExecutionReport]:
    """plan → match → execute inside the current flow; the approved match seeds execution's perception."""
    plan = plan_stages(ctx, video, sha, pipeline, plan_opts)
    outcome = match_stages(ctx, pipeline, plan_opts.review, plan_opts.poll_interval_s, exec_opts.seed)
    report = execute_stages(ctx, plan, pipeline, exec_opts, outcome.result)
    return plan, outcome, report


def _match_artifacts(outcome: MatchOutcome) -> dict[str, Any]:
    return {"match": outcome.result, "annotated_png": outcome.annotated_png, "summary": outcome.summary_markdown}


def _match_markdown(outcome: MatchOutcome) -> str:
    import base64

    image = base64.b64encode(outcome.annotated_png).decode()
    return (
        f"## Object matching\n\n![numbered masks](data:image/png;base64,{image})\n\n{outcome.summary_markdown}\n\n"
        "Approve, or write what is wrong, comma-separated: names as `3=NAME`; a part the detection missed at a "
        "pixel of the grid, `NAME @ 412,230`; masks that are one part, `4+7=NAME`; a mask showing two "
        "parts, `split 5` (English, German or Chinese wording works too; NAME: a part's id or alias)."
    )
