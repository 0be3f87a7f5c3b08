"""The match review point: a markdown table (mask, name, score) next to the annotated image."""

from __future__ import annotations

from matching.annotate import annotate, png_bytes
from matching.detect import Detection
from schemas.match import MatchResult


def match_summary_markdown(result: MatchResult, detection: Detection) -> str:
    """Markdown for the review (Prefect artifact / pause description): one row per mask."""
    got = {p.mask: p for p in result.pairs}
    lines = [
        f"**Match** by `{result.matcher}`, round {result.round}: "
        f"{len(result.pairs)} of {len(detection.masks)} masks named",
        "",
        "| mask | name | score | pixels |",
        "|---:|---|---:|---:|",
    ]
    for m in detection.masks:
        pair = got.get(m.number)
        name = f"`{pair.name}`" if pair else "—"
        score = f"{pair.score:.3f}" if pair and pair.score is not None else "—"
        lines.append(f"| {m.number} | {name} | {score} | {m.area_px} |")
    return "\n".join(lines) + "\n"


def annotated_png(result: MatchResult, detection: Detection) -> bytes:
    """The annotated image (numbered masks labelled with their matched names, on a pixel grid) as PNG."""
    return png_bytes(annotate(detection, result.as_dict(), grid=True))
