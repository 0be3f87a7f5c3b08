"""What a reviewer sees: markdown summaries of each stage's result (shown in the Prefect UI).

The Prefect UI shows a review's markdown above its form, in a ~460 px wide modal: pictures are made at
most that wide (:mod:`bt.image`; key frames two to a row, each captioned with its time and the sentence
spoken then), text trees are wrapped to :data:`ASCII_COLUMNS`, and a link opens the same review on a page
of its own (the run's ``review-<stage>`` artifact, :func:`review_artifact_key`). Pictures travel as data
URIs inside the markdown, so they are kept small: palette PNGs for trees, JPEG for the video's frames.
"""

from __future__ import annotations

import base64
from collections.abc import Mapping, Sequence
from typing import Any

from schemas import BTPlan, KeyFrame, RejectedAnswer, TaskPlan, Transcript

ASCII_COLUMNS = 62
"""Longest line of a text tree: the form's code box shows ~67 columns (414 px, 10.3 px Geist Mono)."""
THUMB_WIDTH = 200
"""Key-frame thumbnail width in px: two fit side by side in the form (438 px of text width)."""
CAPTION_PX = 12
"""Caption font size of a thumbnail in px (shown unscaled)."""
UI_PAGES = "/v2"
"""Where the default UI serves its pages: V2 (Prefect 3.9's default) under /v2; V1 the same paths at the root."""
_ALT_SAFE = str.maketrans({"[": "(", "]": ")", "|": "/"})


def task_plan_markdown(
    plan: TaskPlan, transcript: Transcript | None = None, keyframes: tuple[KeyFrame, ...] = (), evidence_note: str = ""
) -> str:
    """Subtask table, constraints, the transcript and key-frame thumbnails, for the interpret review.

    ``evidence_note``: one line on whether visual evidence was used, and why (or why not).
    """
    lines = [*full_page_link("interpret"), "## Subtasks", "", "| # | skill | part | target |", "|---|---|---|---|"]
    lines += [f"| {i + 1} | {s.skill} | {s.part} | {s.target} |" for i, s in enumerate(plan.subtasks)]
    if evidence_note:
        lines += ["", f"*{evidence_note}*"]
    lines += diagnostics_markdown(plan)
    lines += rejected_markdown(plan.rejected)
    lines += ["", "## Constraints", ""]
    lines += [f"- `{c}`" for c in plan.constraints] or ["- none"]
    if transcript is not None:
        lines += ["", f"## Transcript ({transcript.language})", ""]
        lines += [f"- {s.start:.1f}–{s.end:.1f} s: {s.text}" for s in transcript.segments]
    thumbs = []
    for k in keyframes:
        caption = keyframe_caption(k, transcript)
        uri = _thumbnail(k.png, caption) if k.png else ""
        if uri:
            alt = " ".join(caption.translate(_ALT_SAFE).split())  # inside a table cell: no brackets, bars, breaks
            thumbs.append(f"![{alt}]({uri})")
    if thumbs:
        # two to a row (a table: the form shows each image as a block of its own); GFM needs a header row
        pairs = [thumbs[i : i + 2] + [""] * (i + 2 - len(thumbs)) for i in range(0, len(thumbs), 2)]
        rows = [f"| {a} | {b} |" for a, b in pairs]
        lines += ["", "## Key frames", "", rows[0], "|---|---|", *rows[1:]]
    lines += ["", "Approve, or write what is wrong (e.g. *the second step is the small gear onto the right shaft*)."]
    return "\n".join(lines)


def keyframe_caption(frame: KeyFrame, transcript: Transcript | None) -> str:
    """``"3.5 s: <the sentence spoken then>"`` (the nearest sentence when the frame falls between two)."""
    head = f"{frame.time_s:.1f} s"
    if transcript is None or not transcript.segments:
        return head

    def distance(start: float, end: float) -> float:
        return 0.0 if start <= frame.time_s <= end else min(abs(frame.time_s - start), abs(frame.time_s - end))

    spoken = min(transcript.segments, key=lambda s: distance(s.start, s.end))
    return f"{head}: {spoken.text.strip()}"


def review_artifact_key(stage: str) -> str:
    """The key of the markdown artifact a review of ``stage`` publishes."""
    return f"review-{stage}".replace("_", "-")


def full_page_link(stage: str) -> list[str]:
    """A line linking to a full-width page of this review, when the flow talks to a Prefect UI: inside a flow
    run its Artifacts tab (one card per review), else the ``review-<stage>`` artifact's history."""
    from prefect.runtime import flow_run
    from prefect.settings import PREFECT_UI_URL

    ui = PREFECT_UI_URL.value()
    if not ui:
        return []
    key = review_artifact_key(stage)
    pages = f"{str(ui).rstrip('/')}{UI_PAGES}"
    url = f"{pages}/runs/flow-run/{flow_run.id}?tab=Artifacts" if flow_run.id else f"{pages}/artifacts/key/{key}"
    return [f"[Open this review full width]({url}) (card *{key}*).", ""]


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


def rejected_markdown(rejected: Sequence[RejectedAnswer]) -> list[str]:
    """The model's answers the validation refused (none: no lines), as a markdown table."""
    if not rejected:
        return []
    lines = [
        "",
        f"## Model answers refused: {len(rejected)}",
        "",
        "Each was checked against the domain, the scene and the BT checks, and refused; what was done next:",
        "*retried* (asked again with the problems), *drafted* (the last answer went to the feasibility check),",
        "*replaced* (the offline planner's subtree is used).",
        "",
        "| stage | answer | problems | then |",
        "|---|---|---|---|",
    ]
    for r in rejected:
        problems = "; ".join(r.problems).replace("|", "\\|")
        lines.append(f"| {r.stage} | {r.attempt} | {problems[:600]} | {r.outcome} |")
    return lines


def bt_plan_markdown(plan: BTPlan, checks: Mapping[str, Any] | None = None) -> str:
    """Each subtree as a picture and as text, plus the check results, for the synthesize review."""
    from bt.image import bt_png
    from bt.render import to_ascii

    lines = [*full_page_link("synthesize"), "## Behaviour tree", ""]
    if checks is not None:
        lines += [f"Checks: SVR {checks.get('SVR')}, LCR {checks.get('LCR')}", ""]
        if not checks.get("ok", True):
            lines += ["**The checks FAIL**: this tree cannot be approved as it is.", ""]
            lines += [
                f"- `{d.get('path')}` [{d.get('rule')}] {d.get('message')}" for d in checks.get("diagnostics", [])
            ]
            lines += [""]
    lines += rejected_markdown(plan.rejected)
    lines += [
        "Blue `→` runs its children in order, orange `?` takes the first that succeeds; "
        "green boxes are conditions, purple ones actions.",
        "",
    ]
    for i, tree in enumerate(plan.subtrees):
        image = base64.b64encode(bt_png(tree)).decode()
        lines += [f"### b_{i}: {plan.task.subtasks[i]}", "", f"![b_{i}](data:image/png;base64,{image})", ""]
        lines += ["```", to_ascii(tree, ASCII_COLUMNS).rstrip("\n"), "```", ""]
    return "\n".join(lines)


def _thumbnail(png: bytes, caption: str) -> str:
    """A key frame as a small JPEG data URI, ``caption`` drawn under it: its time in bold, then up to three
    lines of what was said."""
    import io

    from PIL import Image, ImageDraw

    from bt.image import font, wrap

    try:
        frame = Image.open(io.BytesIO(png)).convert("RGB")
    except OSError:  # not an image: show no thumbnail rather than fail the review
        return ""
    height = max(1, round(frame.height * THUMB_WIDTH / frame.width))
    frame = frame.resize((THUMB_WIDTH, height), Image.Resampling.LANCZOS)
    fnt, pad, line_h = font(CAPTION_PX), 3, CAPTION_PX + 3
    when, _, said = caption.partition(": ")
    lines = wrap(said, fnt, THUMB_WIDTH - 2 * pad) if said else []
    if len(lines) > 3:
        lines = [*lines[:2], lines[2].rstrip(",.") + " …"]
    lines = [when, *lines]
    card = Image.new("RGB", (THUMB_WIDTH, height + 2 * pad + len(lines) * line_h), "white")
    card.paste(frame, (0, 0))
    draw = ImageDraw.Draw(card)
    for i, text in enumerate(lines):
        draw.text((pad, height + pad + i * line_h), text, font=fnt if i else font(CAPTION_PX, bold=True), fill="black")
    buf = io.BytesIO()
    card.save(buf, format="JPEG", quality=80, optimize=True)  # video frames: JPEG is ~4x smaller than PNG
    return "data:image/jpeg;base64," + base64.b64encode(buf.getvalue()).decode()
