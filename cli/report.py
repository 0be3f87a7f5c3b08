"""``video2bt report RUN``: one self-contained HTML page per run.

Key frames, transcript, the final subtasks (after every review round; earlier drafts below them), the final BT,
the review history (who, when, feedback, round), execution (only when the run executed) and metrics, all read
back from the artifact store (images inline, so the page can be mailed or archived as one file).
"""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path
from typing import Any

from pydantic import TypeAdapter

from schemas import BTNode, BTPlan, ExecutionReport, KeyFrame, Review, TaskPlan, Transcript
from schemas.review import answered
from storage import ArtifactRecord, Store

Arts = dict[tuple[str, str], ArtifactRecord]

_NODE: TypeAdapter[BTNode] = TypeAdapter(BTNode)

_CSS = """
body{font-family:system-ui,sans-serif;margin:2rem;max-width:72rem;color:#222}
h1{font-size:1.4rem} h2{font-size:1.15rem;border-bottom:1px solid #ddd;padding-bottom:.2rem;margin-top:2rem}
table{border-collapse:collapse} td,th{border:1px solid #ccc;padding:.25rem .6rem;text-align:left}
.frames img{height:150px;margin:.2rem;border:1px solid #ccc} .ok{color:#186a1e} .bad{color:#a31515}
ul.bt,ul.bt ul{list-style:none;padding-left:1.2rem;border-left:1px dashed #bbb}
.seq{color:#1f4e9c;font-weight:600} .sel{color:#8a4b00;font-weight:600} .cond{color:#2d6a2d} .act{color:#7a1f7a}
code,pre{background:#f5f5f5;padding:.1rem .3rem}
"""


def write_report(store: Store, run_id: str, out_dir: str | Path) -> Path:
    """Write ``<out_dir>/<run>.html`` for one run and return its path."""
    run = store.run(run_id)
    arts = {(a.stage, a.name): a for a in store.artifacts(run.id)}
    parts = [f"<h1>video2bt run {html.escape(run.id)}</h1>", _run_table(run)]
    parts += _keyframes(arts)
    parts += _transcript(arts)
    tree_stage = _final_tree_stage(arts)
    parts += _subtasks(arts, tree_stage)
    parts += _tree(arts, tree_stage)
    parts += _reviews(store.reviews(run.id))
    parts += _execution(store.executions(run.id))
    parts += _metrics(store.metrics(run.id))
    head = f"<meta charset='utf-8'><title>video2bt {run.id[:12]}</title><style>{_CSS}</style>"
    page = f"<!doctype html><html><head>{head}</head><body>{''.join(parts)}</body></html>"
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{run.id}.html"
    tmp = target.with_suffix(".html.tmp")
    tmp.write_text(page, encoding="utf-8")
    tmp.replace(target)
    return target


def _run_table(run: Any) -> str:
    rows = [
        ("flow", run.flow), ("status", run.status), ("started", f"{run.started:%Y-%m-%d %H:%M:%S}"),
        ("finished", f"{run.finished:%Y-%m-%d %H:%M:%S}" if run.finished else "-"), ("error", run.error or ""),
        ("inputs", json.dumps(run.inputs)), ("provenance", json.dumps(run.provenance.get("versions", {}))),
    ]  # fmt: skip
    return "<table>" + "".join(f"<tr><th>{k}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows) + "</table>"


def _keyframes(arts: dict[tuple[str, str], ArtifactRecord]) -> list[str]:
    record = arts.get(("keyframes", "keyframes"))
    if record is None:
        return []
    frames = [KeyFrame.model_validate(k) for k in record.json()]
    imgs = []
    for i, kf in enumerate(frames):
        blob = arts.get(("keyframes", f"frame_{i:03d}"))
        if blob is not None and blob.blob:
            src = "data:image/png;base64," + base64.b64encode(blob.blob).decode()
            caption = f"<figcaption>{kf.time_s:.1f} s ({kf.source})</figcaption>"
            imgs.append(f"<figure style='display:inline-block'><img src='{src}'>{caption}</figure>")
    return ["<h2>Key frames</h2>", f"<div class='frames'>{''.join(imgs) or 'none stored'}</div>"]


def _transcript(arts: dict[tuple[str, str], ArtifactRecord]) -> list[str]:
    record = arts.get(("transcribe", "transcript"))
    if record is None:
        return []
    t = Transcript.model_validate(record.json())
    rows = [(f"{s.start:.1f}–{s.end:.1f} s", s.text) for s in t.segments]
    return [f"<h2>Transcript ({t.language})</h2>", _table(("time", "text"), rows)]


def _final_tree_stage(arts: Arts) -> str | None:
    """The stage whose BT plan was approved last (``synthesize``, or ``resynthesize…`` after feedback)."""
    approved = arts.get(("synthesize", "approved"))
    if approved is not None and (str(approved.json()["stage"]), "bt_plan") in arts:
        return str(approved.json()["stage"])
    # a run stored before approvals were recorded, or one that failed after its tree: the latest tree
    trees = [stage for (stage, name) in arts if name == "bt_plan" and stage.endswith("synthesize")]
    return trees[-1] if trees else None


def _drafts(arts: Arts) -> list[tuple[str, str]]:
    """Every stored task plan of the interpret review, in the order they were made (stage, artifact)."""
    return [
        (stage, name)
        for (stage, name) in arts
        if (stage == "interpret" or stage.startswith("refine_")) and name.startswith("task_plan")
    ]


def _final_task(arts: Arts, tree_stage: str | None) -> tuple[TaskPlan, str] | None:
    """The plan the run went on with, and where it is from: the final tree's subtasks, else the approved (or
    latest) interpretation."""
    if tree_stage is not None:
        return BTPlan.model_validate(arts[(tree_stage, "bt_plan")].json()).task, f"{tree_stage} (the final tree)"
    approved = arts.get(("interpret", "approved"))
    key = (str(approved.json()["stage"]), str(approved.json()["artifact"])) if approved is not None else None
    if key is None or key not in arts:
        drafts = _drafts(arts)
        if not drafts:
            return None
        key = drafts[-1]
    return TaskPlan.model_validate(arts[key].json()), f"{key[0]}/{key[1]}"


def _subtasks(arts: Arts, tree_stage: str | None) -> list[str]:
    final = _final_task(arts, tree_stage)
    if final is None:
        return []
    plan, source = final
    out = [f"<h2>Subtasks (final plan, from {html.escape(source)})</h2>", *_task_table(plan)]
    drafts = [(key, TaskPlan.model_validate(arts[key].json())) for key in _drafts(arts)]
    earlier = [(key, p) for key, p in drafts if p.subtasks != plan.subtasks]
    if earlier:
        out.append("<h3>Earlier drafts (before review feedback)</h3>")
        for (stage, name), p in earlier:
            steps = "; ".join(f"{i + 1}. {s}" for i, s in enumerate(p.subtasks))
            out.append(f"<p><b>{html.escape(stage)}/{html.escape(name)}</b>: {html.escape(steps)}</p>")
    return out


def _task_table(plan: TaskPlan) -> list[str]:
    rows = [(i + 1, s.skill, s.part, s.target) for i, s in enumerate(plan.subtasks)]
    cons = ", ".join(str(c) for c in plan.constraints)
    out = [_table(("#", "skill", "part", "target"), rows), f"<p>Constraints: {html.escape(cons) or 'none'}</p>"]
    if plan.diagnostics:
        changes = [
            (d.step, str(d.subtask), d.kind, f"replaced by {d.replacement}" if d.replacement else d.action,
             d.position or "–", d.reason)
            for d in plan.diagnostics
        ]  # fmt: skip
        out += [
            "<h3>Feasibility: changes to the planner's draft</h3>",
            _table(("draft step", "as drafted", "problem", "done", "now", "why"), changes),
        ]
    return out


def _tree(arts: Arts, stage: str | None) -> list[str]:
    if stage is None:
        return []
    plan = BTPlan.model_validate(arts[(stage, "bt_plan")].json())
    out = ["<h2>Behaviour tree</h2>"] + (
        [f"<p>After review feedback ({html.escape(stage)}).</p>"] if stage != "synthesize" else []
    )
    checks = arts.get((stage, "checks"))
    if checks is not None:
        out.append(f"<p>Checks: <code>{html.escape(json.dumps(checks.json()))}</code></p>")
    for i, sub in enumerate(plan.subtrees):
        out.append(f"<h3>b_{i}: {html.escape(str(plan.task.subtasks[i]))}</h3>")
        picture = arts.get((stage, f"bt_{i}_png"))
        if picture is not None and picture.blob:
            src = "data:image/png;base64," + base64.b64encode(picture.blob).decode()
            out.append(f"<img alt='b_{i}' style='max-width:100%' src='{src}'>")
        out.append(f"<ul class='bt'>{_node_html(sub)}</ul>")
    return out


def _node_html(node: BTNode) -> str:
    if node.kind == "condition":
        return f"<li class='cond'>{html.escape(str(node.fact))}?</li>"
    if node.kind == "action":
        return f"<li class='act'>{html.escape(node.action)}({', '.join(node.args)})!</li>"
    label, cls = ("→ Sequence", "seq") if node.kind == "sequence" else ("? Selector", "sel")
    kids = "".join(_node_html(c) for c in node.children)
    return f"<li><span class='{cls}'>{label}</span><ul>{kids}</ul></li>"


def _reviews(reviews: list[tuple[int, Review]]) -> list[str]:
    """Every review in the order given, numbered by the round the flow asked it in (a withdrawn one stays)."""
    if not reviews:
        return []
    rounds: dict[tuple[str, int], int] = {}  # (stage, stored round) → the round it counts as, from 1
    for stage in {r.stage for _, r in reviews}:
        for i, (n, _rv) in enumerate(answered(reviews, stage)):
            rounds[(stage, n)] = i + 1
    rows = []
    for n, rv in reviews:
        if rv.withdraws:
            verdict, shown_round = "withdrawn by rerun", "–"
        else:
            verdict = "approved" if rv.approved else "feedback" if rv.feedback else "no change asked"
            if (rv.stage, n) not in rounds:
                verdict += " (withdrawn)"
            shown_round = str(rounds.get((rv.stage, n), "–"))
        rows.append(
            (rv.stage, shown_round, rv.reviewer, verdict, rv.feedback, f"{rv.time:%Y-%m-%d %H:%M:%S %Z}".strip())
        )
    return ["<h2>Review history</h2>", _table(("stage", "round", "reviewer", "verdict", "feedback", "time"), rows)]


def _execution(reports: list[ExecutionReport]) -> list[str]:
    """The execution section: only for a run that executed (a plan-only run has none)."""
    if not reports:
        return []
    out = ["<h2>Execution</h2>"]
    for r in reports:
        drr = "n/a" if r.drr is None else f"{r.drr:.0%}"
        out.append(
            f"<p>TS <b>{r.ts:.0f}</b> · CR <b>{r.cr:.0%}</b> · DRR <b>{drr}</b> · disturbance {r.disturbance} · "
            f"{r.sim_time_s:.1f} s simulated in {r.wall_time_s:.1f} s · {html.escape(r.reason)}</p>"
        )
        if r.match is not None:  # which masks perception started from: the reviewed answer, not the spec
            pairs = ", ".join(f"{p.name} = mask {p.mask}" for p in r.match.pairs)
            out.append(
                f"<p>Started from the match by <b>{html.escape(r.match.matcher)}</b> "
                f"(round {r.match.round}): {html.escape(pairs)}</p>"
            )
        out.append(_timeline_png(r))
        kinds = ("disturbance", "recovery", "replan", "rollback", "stage", "failure")
        events = [
            (f"{e.t:.2f}", e.kind, "" if e.stage is None else e.stage, e.detail) for e in r.events if e.kind in kinds
        ]
        out.append(_table(("t (s)", "event", "stage", "detail"), events))
    return out


def _metrics(metrics: dict[str, tuple[float, str]]) -> list[str]:
    if not metrics:
        return []
    rows = [(k, f"{v:g}", u) for k, (v, u) in metrics.items()]
    return ["<h2>Metrics</h2>", _table(("metric", "value", "unit"), rows)]


def _table(headers: tuple[str, ...], rows: list[tuple[Any, ...]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _timeline_png(report: ExecutionReport) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 1.8))
    stages = [(e.t, e.stage) for e in report.events if e.kind == "stage" and e.stage is not None]
    if stages:
        ax.step([t for t, _ in stages], [s for _, s in stages], where="post", label="stage")
    for e in report.events:
        if e.kind in ("disturbance", "rollback", "replan"):
            ax.axvline(e.t, color={"disturbance": "red", "rollback": "orange", "replan": "purple"}[e.kind], lw=1)
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("stage")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return f"<img alt='timeline' src='data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}'>"
