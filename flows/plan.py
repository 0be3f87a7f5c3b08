"""Flow ``plan``: video → transcript → key frames → interpret ⟲ review → synthesize ⟲ review → BT plan.

Stages are cached tasks (see :mod:`tasks.conventions`); this module only wires them, resolves the
review points, and stores every artifact (the flow process is the single DuckDB writer).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any

from flows.stages import RunContext, review_point, run_stage
from flows.summaries import bt_plan_markdown, task_plan_markdown
from planning.errors import PlanningError
from schemas import BTPlan, KeyFrame, PipelineSpec, ReviewPolicy, TaskPlan, Transcript
from schemas.evidence import VisualEvidence, usable
from storage.store import ArtifactValue
from tasks.evidence import evidence_stage
from tasks.interpret import interpret_stage, refine_stage
from tasks.keyframes import keyframes_stage
from tasks.synthesize import synthesize_stage
from tasks.transcribe import transcribe_stage


@dataclass(frozen=True)
class PlanOptions:
    """Per-run choices that override the pipeline spec."""

    review: ReviewPolicy | None = None
    model: str | None = None
    language: str | None = None
    keyframes_at: tuple[float, ...] = ()
    poll_interval_s: int | None = None


def plan_stages(ctx: RunContext, video: str, video_sha256: str, pipeline: PipelineSpec, opts: PlanOptions) -> BTPlan:
    """Run the planning stages of one video inside the current flow; returns the approved BT plan."""
    transcript: Transcript = run_stage(
        ctx, "transcribe", transcribe_stage, video, video_sha256, pipeline.scene, opts.language,
        artifacts=lambda t: {"transcript": t},
    )  # fmt: skip
    keyframes: tuple[KeyFrame, ...] = run_stage(
        ctx, "keyframes", keyframes_stage, video, video_sha256, transcript, opts.keyframes_at,
        artifacts=_keyframe_artifacts,
    )  # fmt: skip
    interpret_spec = pipeline.stage("interpret")
    backend = opts.model or interpret_spec.backend
    evidence, evidence_note = (
        _evidence(ctx, video, video_sha256, pipeline, keyframes)
        if interpret_spec.options.get("evidence", True)
        else (None, "visual evidence not used: switched off in the pipeline (interpret.options.evidence)")
    )
    task: TaskPlan = run_stage(
        ctx, "interpret", interpret_stage, transcript, keyframes, pipeline.domain, pipeline.scene,
        backend, evidence, artifacts=lambda p: {"task_plan": p},
    )  # fmt: skip
    _announce("interpret", task)
    task = _review_and_refine(ctx, "interpret", task, transcript, keyframes, pipeline, opts, backend, evidence_note)
    synth_backend = opts.model or pipeline.stage("synthesize").backend
    plan: BTPlan = run_stage(
        ctx, "synthesize", synthesize_stage, task, pipeline.domain, pipeline.scene, synth_backend,
        artifacts=lambda p: _plan_artifacts(p, pipeline),
    )  # fmt: skip
    checks = _checks(plan, pipeline)
    if not checks["ok"] and (opts.review or pipeline.stage("synthesize").review) != "ui":
        raise _failing(plan, checks)  # nobody may approve a tree that fails its checks automatically
    review = review_point(
        ctx, "synthesize", bt_plan_markdown(plan, checks), pipeline, opts.review, 0, opts.poll_interval_s
    )
    if not review.approved and review.feedback:
        # Feedback on the tree names what is wrong with the steps; the tree is re-derived from them.
        task = run_stage(
            ctx, "refine_synthesize", refine_stage, plan.task, review.feedback, transcript.language,
            pipeline.domain, pipeline.scene, backend, transcript, artifacts=lambda p: {"task_plan_refined": p},
        )  # fmt: skip
        _announce("refine_synthesize", task, plan.task)
        plan = run_stage(
            ctx, "resynthesize", synthesize_stage, task, pipeline.domain, pipeline.scene, synth_backend,
            artifacts=lambda p: _plan_artifacts(p, pipeline),
        )  # fmt: skip
        checks = _checks(plan, pipeline)
        if not checks["ok"]:
            raise _failing(plan, checks)
        review_point(
            ctx, "synthesize", bt_plan_markdown(plan, checks), pipeline, opts.review, 1, opts.poll_interval_s,
            after_feedback=True,
        )  # fmt: skip
    elif not checks["ok"]:
        raise _failing(plan, checks)  # a reviewer approved it, or asked for nothing: it still fails
    return plan


def _announce(stage: str, task: TaskPlan, before: TaskPlan | None = None) -> None:
    """One stderr line per change the feasibility check made to the draft (they are stored with the plan);
    ``before``: the plan that was refined, whose diagnostics were announced already."""
    for d in (d for d in task.diagnostics if before is None or d not in before.diagnostics):
        print(f"video2bt: {stage}: the draft was changed: {d}", file=sys.stderr, flush=True)


def _failing(plan: BTPlan, checks: dict[str, Any]) -> PlanningError:
    """The error of a BT plan whose checks fail: no valid plan, with the check diagnostics."""
    found = "; ".join(f"{d['path']}: [{d['rule']}] {d['message']}" for d in checks["diagnostics"])
    steps = ", ".join(str(s) for s in plan.task.subtasks)
    return PlanningError(
        f"the behaviour tree for [{steps}] fails its checks (SVR {checks['SVR']:.2f}, LCR {checks['LCR']:.2f}): "
        f"{found[:1200] or 'no diagnostics'}"
    )


def _review_and_refine(
    ctx: RunContext, stage: str, task: TaskPlan, transcript: Transcript, keyframes: tuple[KeyFrame, ...],
    pipeline: PipelineSpec, opts: PlanOptions, backend: str, evidence_note: str = "",
) -> TaskPlan:  # fmt: skip
    markdown = task_plan_markdown(task, transcript, keyframes, evidence_note)
    review = review_point(ctx, stage, markdown, pipeline, opts.review, 0, opts.poll_interval_s)
    if review.approved or not review.feedback:
        return task
    refined: TaskPlan = run_stage(
        ctx, "refine_interpret", refine_stage, task, review.feedback, transcript.language, pipeline.domain,
        pipeline.scene, backend, transcript, artifacts=lambda p: {"task_plan_round1": p},
    )  # fmt: skip
    _announce("refine_interpret", refined, task)
    markdown = task_plan_markdown(refined, transcript, evidence_note=evidence_note)
    review_point(ctx, stage, markdown, pipeline, opts.review, 1, opts.poll_interval_s, after_feedback=True)
    return refined


def _keyframe_artifacts(frames: tuple[KeyFrame, ...]) -> dict[str, ArtifactValue]:
    out: dict[str, ArtifactValue] = {
        "keyframes": [f.model_copy(update={"png": None}).model_dump(mode="json") for f in frames]
    }
    for i, f in enumerate(frames):
        if f.png:
            out[f"frame_{i:03d}"] = f.png
    return out


def _evidence(
    ctx: RunContext, video: str, sha: str, pipeline: PipelineSpec, keyframes: tuple[KeyFrame, ...]
) -> tuple[VisualEvidence | None, str]:
    """The evidence the interpreter gets, and one line for the reviewer saying whether it was used and why.

    Visual evidence helps but is never required: a video it cannot read, or footage it cannot register to the
    scene (it abstains), gives none, and the plan comes from the narration alone.
    """
    from evidence.errors import EvidenceError

    try:
        found: VisualEvidence = run_stage(
            ctx, "evidence", evidence_stage, video, sha, pipeline.scene, keyframes, artifacts=lambda e: {"evidence": e}
        )
    except EvidenceError as exc:
        ctx.record("evidence", {"error": str(exc)})
        return None, f"visual evidence not used: {exc}"
    return usable(found), found.summary()


def _checks(plan: BTPlan, pipeline: PipelineSpec) -> dict[str, Any]:
    from bt.checks import check_plan
    from specs import load_domain, load_scene

    result = check_plan(plan, load_domain(pipeline.domain), load_scene(pipeline.scene))
    return {
        "SVR": result.svr_rate,
        "LCR": result.lcr_rate,
        "ok": result.ok,
        "diagnostics": [d.model_dump(mode="json") for d in result.diagnostics],
    }


def _plan_artifacts(plan: BTPlan, pipeline: PipelineSpec) -> dict[str, ArtifactValue]:
    from bt.btcpp import to_btcpp_xml
    from bt.image import bt_png

    images: dict[str, ArtifactValue] = {
        f"bt_{i}_png": bt_png(tree, f"b_{i}: {plan.task.subtasks[i]}") for i, tree in enumerate(plan.subtrees)
    }
    return {"bt_plan": plan, "checks": _checks(plan, pipeline), "btcpp_xml": to_btcpp_xml(plan).encode(), **images}
