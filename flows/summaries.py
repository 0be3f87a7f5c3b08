"""What a reviewer sees: markdown summaries of each stage's result (shown in the Prefect UI)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from schemas import BTPlan, KeyFrame, TaskPlan, Transcript


def task_plan_markdown(
    plan: TaskPlan, transcript: Transcript | None = None, keyframes: tuple[KeyFrame, ...] = (), evidence_note: str = ""
) -> str:
    """Subtask table, constraints, the transcript and key-frame thumbnails, for the interpret review.

    ``evidence_note``: one line on whether visual evidence was used, and why (or why not).
    """
    lines = ["## Subtasks", "", "| # | skill | part | target |", "|---|---|---|---|"]
    lines += [f"| {i + 1} | {s.skill} | {s.part} | {s.target} |" for i, s in enumerate(plan.subtasks)]
    if evidence_note:
        lines += ["", f"*{evidence_note}*"]
    lines += diagnostics_markdown(plan)
    lines += ["", "## Constraints", ""]
    lines += [f"- `{c}`" for c in plan.constraints] or ["- none"]
    if transcript is not None:
        lines += ["", f"## Transcript ({transcript.language})", ""]
        lines += [f"- {s.start:.1f}–{s.end:.1f} s: {s.text}" for s in transcript.segments]
    thumbs = [f"![{k.time_s:.1f} s]({_thumbnail(k.png)})" for k in keyframes if k.png]
    if thumbs:
        lines += ["", "## Key frames", "", " ".join(thumbs)]
    lines += ["", "Approve, or write what is wrong (e.g. *the second step is the small gear onto the right shaft*)."]
    return "\n".join(lines)


def diagnostics_markdown(plan: TaskPlan) -> list[str]:
    """What the feasibility check changed in the planner's draft (none: no lines), as a markdown table."""
    if not plan.diagnostics:
        return []
    lines = [
        "",
        f"## Feasibility: {len(plan.diagnostics)} change(s) to the draft",
        "",
        "The planner's draft asked for steps the scene or the domain does not allow; numbers are the draft's.",
        "",
        "| draft step | as drafted | problem | done | now | why |",
        "|---|---|---|---|---|---|",
    ]
    for d in plan.diagnostics:
        done = f"replaced by `{d.replacement}`" if d.replacement is not None else d.action
        now = str(d.position) if d.position is not None else "–"
        why = d.reason.replace("|", "\\|")
        lines.append(f"| {d.step} | `{d.subtask}` | {d.kind} | {done} | {now} | {why} |")
    return lines


def bt_plan_markdown(plan: BTPlan, checks: Mapping[str, Any] | None = None) -> str:
    """Each subtree as text plus the check results, for the synthesize review."""
    from bt.render import to_ascii

    lines = ["## Behaviour tree", ""]
    if checks is not None:
        lines += [f"Checks: SVR {checks.get('SVR')}, LCR {checks.get('LCR')}", ""]
        if not checks.get("ok", True):
            lines += ["**The checks FAIL**: this tree cannot be approved as it is.", ""]
            lines += [
                f"- `{d.get('path')}` [{d.get('rule')}] {d.get('message')}" for d in checks.get("diagnostics", [])
            ]
            lines += [""]
    import base64

    from bt.image import bt_png

    for i, tree in enumerate(plan.subtrees):
        image = base64.b64encode(bt_png(tree)).decode()
        lines += [f"### b_{i}: {plan.task.subtasks[i]}", "", f"![b_{i}](data:image/png;base64,{image})", ""]
        lines += ["```", to_ascii(tree), "```", ""]
    return "\n".join(lines)


def _thumbnail(png: bytes, width: int = 160) -> str:
    """A small inline PNG (data URI) of a key frame, so the review page stays light."""
    import base64

    import cv2
    import numpy as np

    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        return ""
    height = max(1, round(image.shape[0] * width / image.shape[1]))
    ok, data = cv2.imencode(".png", cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA))
    return "data:image/png;base64," + base64.b64encode(data.tobytes()).decode() if ok else ""
