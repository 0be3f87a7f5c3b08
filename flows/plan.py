"""Flow ``plan``: video → transcript → key frames → interpret ⟲ review → synthesize ⟲ review → BT plan.

Stages are cached tasks (see :mod:`tasks.conventions`); this module only wires them, resolves the
review points, and stores every artifact (the flow process writes DuckDB; tasks never do).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from flows.stages import RunContext, review_rounds, run_stage
from flows.summaries import bt_plan_markdown, task_plan_markdown
from llm.endpoints import Endpoint
from planning.errors import PlanningError
from schemas import BTPlan, KeyFrame, PipelineSpec, RejectedAnswer, ReviewPolicy, TaskPlan, Transcript
from schemas.evidence import VisualEvidence, usable
from storage.store import ArtifactValue
from tasks.evidence import evidence_stage
from tasks.interpret import interpret_stage, refine_stage
from tasks.keyframes import audio_only, keyframes_stage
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
    api_base: str | None = None
    endpoints: Mapping[str, Endpoint] = field(default_factory=dict)
    """Where each model backend of the run answers (:func:`llm.session.serving`); set by the flow."""


PLANNING_STAGES = ("interpret", "synthesize")


def model_backends(pipeline: PipelineSpec, opts: PlanOptions) -> tuple[str, ...]:
    """The backends the planning stages of ``pipeline`` use with ``opts`` (offline ones included)."""
    return tuple(opts.model or pipeline.stage(s).backend for s in PLANNING_STAGES)


def model_api_base(pipeline: PipelineSpec, opts: PlanOptions) -> str | None:
    """Where the planning model answers: ``--api-base``, else the first planning stage's ``api_base``."""
    return opts.api_base or next((a for a in (pipeline.stage(s).api_base for s in PLANNING_STAGES) if a), None)


def plan_stages(ctx: RunContext, video: str, video_sha256: str, pipeline: PipelineSpec, opts: PlanOptions) -> BTPlan:
    """Run the planning stages of one video (or audio file) inside the current flow; returns the approved BT plan."""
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
        (None, "visual evidence not used: the input is audio only")
        if audio_only(video)
        else _evidence(ctx, video, video_sha256, pipeline, keyframes)
        if interpret_spec.options.get("evidence", True)
        else (None, "visual evidence not used: switched off in the pipeline (interpret.options.evidence)")
    )
    task: TaskPlan = run_stage(
        ctx, "interpret", interpret_stage, transcript, keyframes, pipeline.domain, pipeline.scene,
        backend, evidence, opts.endpoints.get(backend), attempts=interpret_spec.attempts,
        artifacts=lambda p: {"task_plan": p},
    )  # fmt: skip
    _announce("interpret", task)
    task = _review_and_refine(ctx, "interpret", task, transcript, keyframes, pipeline, opts, backend, evidence_note)
    synth_backend = opts.model or pipeline.stage("synthesize").backend
    plan: BTPlan = run_stage(
        ctx, "synthesize", synthesize_stage, task, pipeline.domain, pipeline.scene, synth_backend,
        opts.endpoints.get(synth_backend), attempts=pipeline.stage("synthesize").attempts,
        artifacts=lambda p: _plan_artifacts(p, pipeline),
    )  # fmt: skip
    _announce_rejected("synthesize", plan.rejected)
    checks = _checks(plan, pipeline)
    if not checks["ok"] and (opts.review or pipeline.stage("synthesize").review) != "ui":
        raise _failing(plan, checks)  # nobody may approve a tree that fails its checks automatically

    Tree = tuple[BTPlan, dict[str, Any], str]  # the plan, its checks, the stage that made it

    def refine_tree(shown: Tree, feedback: str, n: int) -> Tree:
        # Feedback on the tree names what is wrong with the steps; the tree is re-derived from them.
        tag = "" if n == 1 else f"_{n}"
        refined: TaskPlan = run_stage(
            ctx, f"refine_synthesize{tag}", refine_stage, shown[0].task, feedback, None, pipeline.domain,
            pipeline.scene, backend, transcript, opts.endpoints.get(backend),
            attempts=pipeline.stage("interpret").attempts, artifacts=lambda p: {"task_plan_refined": p},
        )  # fmt: skip
        _announce(f"refine_synthesize{tag}", refined, shown[0].task)
        tree: BTPlan = run_stage(
            ctx, f"resynthesize{tag}", synthesize_stage, refined, pipeline.domain, pipeline.scene, synth_backend,
            opts.endpoints.get(synth_backend), attempts=pipeline.stage("synthesize").attempts,
            artifacts=lambda p: _plan_artifacts(p, pipeline),
        )  # fmt: skip
        _announce_rejected(f"resynthesize{tag}", tree.rejected)
        found = _checks(tree, pipeline)
        if not found["ok"]:
            raise _failing(tree, found)  # the reviewer is asked again, with the tree before this feedback
        return tree, found, f"resynthesize{tag}"

    ignored = _ignored(pipeline, backend)
    plan, checks, made_by = review_rounds(
        ctx, "synthesize", (plan, checks, "synthesize"), lambda t, note: _noted(note, bt_plan_markdown(t[0], t[1])),
        refine_tree, pipeline, opts.review, opts.poll_interval_s,
        ignored=(lambda t, feedback: ignored(t[0].task, feedback)) if ignored else None,
    )  # fmt: skip
    ctx.record("synthesize", {"approved": {"stage": made_by, "artifact": "bt_plan"}})  # the report's final tree
    if not checks["ok"]:
        raise _failing(plan, checks)  # a reviewer approved it, or asked for nothing: it still fails
    return plan


def _announce(stage: str, task: TaskPlan, before: TaskPlan | None = None) -> None:
    """One stderr line per change the feasibility check made to the draft (they are stored with the plan);
    ``before``: the plan that was refined, whose diagnostics were announced already."""
    _announce_rejected(stage, [r for r in task.rejected if before is None or r not in before.rejected])
    for d in (d for d in task.diagnostics if before is None or d not in before.diagnostics):
        print(f"video2bt: {stage}: the draft was changed: {d}", file=sys.stderr, flush=True)


def _announce_rejected(stage: str, rejected: Sequence[RejectedAnswer]) -> None:
    """One stderr line per model answer the validation refused (they are stored with the plan)."""
    for r in rejected:
        print(f"video2bt: {stage}: a model answer was refused: {r}"[:400], file=sys.stderr, flush=True)


def _failing(plan: BTPlan, checks: dict[str, Any]) -> PlanningError:
    """The error of a BT plan whose checks fail: no valid plan, with the check diagnostics."""
    found = "; ".join(f"{d['path']}: [{d['rule']}] {d['message']}" for d in checks["diagnostics"])
    steps = ", ".join(str(s) for s in plan.task.subtasks)
    return PlanningError(
        f"the behaviour tree for [{steps}] fails its checks (SVR {checks['SVR']:.2f}, LCR {checks['LCR']:.2f}): "
        f"{found[:1200] or 'no diagnostics'}"
    )


def _contradicted(task: TaskPlan) -> PlanningError:
    """The error of a plan the video contradicts under a review policy no person answers."""
    found = "; ".join(str(d) for d in task.needs_review)
    return PlanningError(
        f"the video contradicts the narration, so the plan needs a person's review (--review ui): {found[:1200]}"
    )


def _review_and_refine(
    ctx: RunContext, stage: str, task: TaskPlan, transcript: Transcript, keyframes: tuple[KeyFrame, ...],
    pipeline: PipelineSpec, opts: PlanOptions, backend: str, evidence_note: str = "",
) -> TaskPlan:  # fmt: skip
    markdown = task_plan_markdown(task, transcript, keyframes, evidence_note)
    if task.needs_review:
        if (opts.review or pipeline.stage(stage).review) != "ui":
            raise _contradicted(task)  # the narration and the video disagree: only a person may approve that
        markdown = f"**The video contradicts the narration ({len(task.needs_review)} step(s), below).**\n\n{markdown}"

    Draft = tuple[TaskPlan, str, str]  # the plan, the stage and the artifact it is stored as

    def show(shown: Draft, note: str) -> str:
        page = markdown if shown[0] is task else task_plan_markdown(shown[0], transcript, keyframes, evidence_note)
        return _noted(note, page)

    def refine(shown: Draft, feedback: str, n: int) -> Draft:
        # the feedback's language is read from the feedback (None): a German video may get English feedback
        name = "refine_interpret" if n == 1 else f"refine_interpret_{n}"
        refined: TaskPlan = run_stage(
            ctx, name, refine_stage, shown[0], feedback, None, pipeline.domain, pipeline.scene, backend,
            transcript, opts.endpoints.get(backend), attempts=pipeline.stage(stage).attempts,
            artifacts=lambda p: {f"task_plan_round{n}": p},
        )  # fmt: skip
        _announce(name, refined, shown[0])
        return refined, name, f"task_plan_round{n}"

    ignored = _ignored(pipeline, backend)
    approved, made_by, artifact = review_rounds(
        ctx, stage, (task, stage, "task_plan"), show, refine, pipeline, opts.review, opts.poll_interval_s,
        ignored=(lambda d, feedback: ignored(d[0], feedback)) if ignored else None,
    )  # fmt: skip
    ctx.record(stage, {"approved": {"stage": made_by, "artifact": artifact}})  # the report's final subtasks
    return approved


def _ignored(pipeline: PipelineSpec, backend: str) -> Callable[[TaskPlan, str], list[str]] | None:
    """What the offline refiner did not understand of feedback it applied; None for a model (it reads it all)."""
    if backend != "offline":
        return None
    from planning.refine import unapplied
    from specs import load_domain, load_scene

    scene, domain = load_scene(pipeline.scene), load_domain(pipeline.domain)
    return lambda plan, feedback: unapplied(plan, feedback, scene, domain)


def _noted(note: str, markdown: str) -> str:
    """A review page with what became of the last feedback on top."""
    return f"{note}\n\n---\n\n{markdown}" if note else markdown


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
