"""The execution study (RQ3): the grid of trials, per-cell rates, the table and the paper-style figure.

Grid: a scene's assemblies (e.g. of 1, 3 and 5 subtasks) × disturbances {none, I, II, III} × seeds, all with
recovery, plus the ablation without recovery (no rollback/replan, no world-state update) on the same seeds
for the largest assembly's cells. The trials themselves run elsewhere (``tasks.execute``); this module only plans
the grid and summarises reports, so it stays fast and testable.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from pydantic import Field

from schemas import ExecutionReport
from schemas.base import Frozen

DISTURBANCES: tuple[str, ...] = ("none", "I", "II", "III")


def assemblies_for(scene: str | None = None) -> dict[int, str]:
    """The study's assembly per number of subtasks: the assemblies of ``scene`` (default: the default
    pipeline's) found in the specs folders, the first of each size by name (a user folder's first)."""
    from specs import load_assembly
    from specs.loader import assemblies_on, default_name

    out: dict[int, str] = {}
    for name, path in assemblies_on(scene or default_name("scenes")):
        out.setdefault(len(load_assembly(path).steps), name)
    return dict(sorted(out.items()))


class TrialSpec(Frozen):
    """One trial of the grid."""

    subtasks: int
    assembly: str
    disturbance: str
    seed: int
    recovery: bool = True

    @property
    def name(self) -> str:
        """A stable id, e.g. ``gearset_5-III-s3-rec``."""
        return f"{self.assembly}-{self.disturbance}-s{self.seed}-{'rec' if self.recovery else 'norec'}"


class Cell(Frozen):
    """The rates of one cell of the grid (fractions; DRR is None without disturbance)."""

    subtasks: int
    disturbance: str
    recovery: bool
    trials: int
    TS: float = Field(ge=0, le=1)
    CR: float = Field(ge=0, le=1)
    DRR: float | None = Field(default=None, ge=0, le=1)


def grid(
    trials: int,
    *,
    first_seed: int = 0,
    subtasks: Sequence[int] = (1, 3, 5),
    disturbances: Sequence[str] = DISTURBANCES,
    ablation: bool = True,
    assemblies: Mapping[int, str] | None = None,
) -> list[TrialSpec]:
    """Every trial of the study (the ``disturbances`` cells), the ablation's last; the same seeds in every cell.

    ``assemblies``: the assembly per size (default: :func:`assemblies_for` the default pipeline's scene); the
    ablation runs on the largest, when ``subtasks`` has it."""
    named = dict(assemblies) if assemblies is not None else assemblies_for()
    seeds = range(first_seed, first_seed + trials)
    cells = [d for d in DISTURBANCES if d in disturbances]
    out = [
        TrialSpec(subtasks=n, assembly=named[n], disturbance=d, seed=s) for n in subtasks for d in cells for s in seeds
    ]
    largest = max(named, default=0)
    if ablation and largest in subtasks:
        n = largest
        out += [
            TrialSpec(subtasks=n, assembly=named[n], disturbance=d, seed=s, recovery=False)
            for d in cells
            for s in seeds
        ]
    return out


def cells(results: Iterable[tuple[TrialSpec, ExecutionReport]]) -> list[Cell]:
    """Aggregate trials into cells, in grid order. DRR pools disturbances over the cell's trials."""
    groups: dict[tuple[int, str, bool], list[ExecutionReport]] = {}
    for spec, report in results:
        groups.setdefault((spec.subtasks, spec.disturbance, spec.recovery), []).append(report)
    out = []
    for (n, d, rec), reports in groups.items():
        k = len(reports)
        dist = sum(r.disturbances for r in reports)
        drr = sum(r.recovered for r in reports) / dist if dist and d != "none" else None
        out.append(
            Cell(
                subtasks=n,
                disturbance=d,
                recovery=rec,
                trials=k,
                TS=round(sum(r.ts for r in reports) / k, 4),
                CR=round(sum(r.cr for r in reports) / k, 4),
                DRR=None if drr is None else round(drr, 4),
            )
        )
    order = {d: i for i, d in enumerate(DISTURBANCES)}
    return sorted(out, key=lambda c: (not c.recovery, c.subtasks, order.get(c.disturbance, 99)))


def table(rows: Sequence[Cell]) -> str:
    """The study as a fixed-width text table."""
    head = f"{'subtasks':>8}  {'dist.':<5} {'recovery':<8} {'trials':>6} {'TS':>6} {'CR':>6} {'DRR':>6}"
    lines = [head, "-" * len(head)]
    for c in rows:
        drr = "-" if c.DRR is None else f"{c.DRR:6.0%}"
        lines.append(
            f"{c.subtasks:>8}  {c.disturbance:<5} {'yes' if c.recovery else 'no':<8} {c.trials:>6} "
            f"{c.TS:6.0%} {c.CR:6.0%} {drr:>6}"
        )
    return "\n".join(lines)


def trial_record(spec: TrialSpec, report: ExecutionReport) -> dict[str, object]:
    """One trial as plain JSON (without the event trace, which lives in the store)."""
    return {
        "name": spec.name,
        "assembly": spec.assembly,
        "subtasks": spec.subtasks,
        "disturbance": spec.disturbance,
        "seed": spec.seed,
        "recovery": spec.recovery,
        "success": report.success,
        "TS": report.ts,
        "CR": report.cr,
        "DRR": report.drr,
        "completed": report.completed,
        "disturbances": report.disturbances,
        "recovered": report.recovered,
        "replans": sum(1 for e in report.events if e.kind == "replan"),
        "rollbacks": sum(1 for e in report.events if e.kind == "rollback"),
        "in_tree_recoveries": sum(1 for e in report.events if e.kind == "recovery"),
        "reason": report.reason,
        "sim_time_s": round(report.sim_time_s, 3),
        "wall_time_s": round(report.wall_time_s, 3),
        "ticks": report.ticks,
    }


def perception_record(perception: str, m1: str) -> dict[str, str | None]:
    """The study JSON's ``"perception"``: which M1 made the masks (None with the oracle, which has no M1)."""
    return {"backend": perception, "m1": m1 if perception == "runtime" else None}


def write_json(
    path: Path,
    rows: Sequence[Cell],
    results: Sequence[tuple[TrialSpec, ExecutionReport]],
    perception: dict[str, str | None] | None = None,
) -> Path:
    """Write every trial and the cells to ``path`` (``perception``: :func:`perception_record`, at the top)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    doc: dict[str, object] = {} if perception is None else {"perception": perception}
    doc |= {"cells": [c.model_dump() for c in rows], "trials": [trial_record(s, r) for s, r in results]}
    path.write_text(json.dumps(doc, indent=2))
    return path


def figure(path: Path, rows: Sequence[Cell], results: Sequence[tuple[TrialSpec, ExecutionReport]]) -> Path:
    """Paper-style bars (mean per cell) with one point per trial, for TS, CR and DRR; a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    metrics = ("TS", "CR", "DRR")
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    labels = [f"{c.subtasks}/{c.disturbance}{'' if c.recovery else '*'}" for c in rows]
    x = np.arange(len(rows))
    rng = np.random.default_rng(0)
    for ax, metric in zip(axes, metrics, strict=True):
        means = [getattr(c, metric) for c in rows]
        colours = ["#4477aa" if c.recovery else "#cc6677" for c in rows]
        ax.bar(x, [m if m is not None else 0.0 for m in means], color=colours, alpha=0.75, width=0.7)
        for k, c in enumerate(rows):
            values = [
                _trial_value(r, metric)
                for s, r in results
                if (s.subtasks, s.disturbance, s.recovery) == (c.subtasks, c.disturbance, c.recovery)
            ]
            ys = [v for v in values if v is not None]
            if ys:
                ax.scatter(k + rng.uniform(-0.22, 0.22, len(ys)), ys, s=9, color="black", alpha=0.6, zorder=3)
        ax.set_title(metric)
        ax.set_xticks(x, labels, rotation=60, fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("rate (bars: mean, points: trials)")
    fig.suptitle("Execution study: subtasks/disturbance (* = ablation without recovery)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _trial_value(report: ExecutionReport, metric: str) -> float | None:
    if metric == "TS":
        return report.ts
    if metric == "CR":
        return report.cr
    return report.drr
