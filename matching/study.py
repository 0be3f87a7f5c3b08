"""The matching study (the paper's Table III): matchers × review rounds × pairs per round.

Each trial is a randomized view (:mod:`.layouts`; cluttered with distractors, touching parts, the arm
in the way and other light with :mod:`.clutter`); the detector cuts it into masks, ground truth (the
simulator's segmentation) names each mask, and a trial succeeds at round k when, after k review rounds
by the :class:`.refine.SimulatedReviewer` (which may fix the detection too), every part has exactly
one mask and that mask its name. Detection failures and naming failures are counted apart.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field

from matching.base import Matcher, part_names
from matching.clutter import ClutterConfig
from matching.detect import detect
from matching.errors import MatchError
from matching.layouts import TrialConfig, TrialWorld, truth
from matching.refine import DENSITIES, Density, SimulatedReviewer, refine
from schemas.scene import Scene

ROUNDS: tuple[int, ...] = (0, 1, 3, 5)


@dataclass(frozen=True)
class Cell:
    """Successes of one matcher after ``rounds`` rounds at one correction density.

    A failed trial failed either at detection (a part still missed, split or merged after the round's
    edits: ``detection_failures``) or at naming (the masks were right, a name was not).
    """

    matcher: str
    rounds: int
    density: Density
    success: int
    trials: int
    detection_failures: int = 0

    @property
    def naming_failures(self) -> int:
        """Trials whose detection was right and whose names were not."""
        return self.trials - self.success - self.detection_failures


@dataclass(frozen=True)
class StudyResult:
    """All cells plus timings (timings are not part of the JSON contract)."""

    cells: tuple[Cell, ...]
    timings: dict[str, float] = field(default_factory=dict)
    detection_ok: int = 0
    """Views whose detection (before any review) had exactly one mask per part."""
    trials: int = 0
    clutter: bool = False

    def to_json(self) -> dict[str, object]:
        """``{"cells": [{"matcher", "rounds", "density", "success", "trials", "detection_failures",
        "naming_failures"}, …], "detection": {"correct", "trials"}, "clutter"}``."""
        cells = [asdict(c) | {"naming_failures": c.naming_failures} for c in self.cells]
        return {
            "cells": cells,
            "detection": {"correct": self.detection_ok, "trials": self.trials},
            "clutter": self.clutter,
        }


def detection_right(truth: Mapping[int, str | None], names: set[str]) -> bool:
    """Every part shows in exactly one mask (masks of no part — distractors — may remain, unnamed)."""
    named = [n for n in truth.values() if n is not None]
    return sorted(named) == sorted(names)


def run_study(
    scene: Scene,
    matchers: Mapping[str, Matcher],
    *,
    trials: int = 15,
    rounds: Sequence[int] = ROUNDS,
    densities: Sequence[Density] = DENSITIES,
    seed_base: int = 0,
    trial_cfg: TrialConfig | None = None,
    clutter: ClutterConfig | None = None,
    progress: Callable[[str], None] | None = None,
) -> StudyResult:
    """Run every matcher on ``trials`` randomized views (cluttered ones with ``clutter``) with simulated
    review rounds that may fix the detection as well as the names."""
    names = set(part_names(scene))
    wins: dict[tuple[str, int, str], int] = {(m, r, d): 0 for m in matchers for r in rounds for d in densities}
    det_fail: dict[tuple[str, int, str], int] = dict.fromkeys(wins, 0)
    match_s: dict[str, float] = dict.fromkeys(matchers, 0.0)
    match_n: dict[str, int] = dict.fromkeys(matchers, 0)
    det_s = 0.0
    det_ok = 0
    tw = TrialWorld(scene, trial_cfg, clutter=clutter)
    try:
        for k in range(trials):
            seed = seed_base + k
            cap = tw.capture(seed)
            t0 = time.perf_counter()
            det = detect(cap.rgb, cap.depth, cap.camera, scene)
            det_s += time.perf_counter() - t0
            detected = detection_right(truth(tuple((m.number, m.pixels) for m in det.masks), cap), names)
            det_ok += detected
            for mname, matcher in matchers.items():
                t0 = time.perf_counter()
                matcher.match(det, scene, {})
                match_s[mname] += time.perf_counter() - t0
                match_n[mname] += 1
                for dens in densities:
                    reviewer = SimulatedReviewer(cap.labels, cap.names, dens, seed=seed)
                    try:
                        history = refine(matcher, det, scene, reviewer, max(rounds))
                    except MatchError as exc:  # e.g. a VLM that never answers validly: this trial fails
                        if progress:
                            progress(f"trial {k + 1}: {mname} failed: {exc}")
                        for r in rounds:
                            det_fail[(mname, r, dens)] += not detected
                        continue
                    for r in rounds:
                        gt = reviewer.truth(history[r].detection)
                        if not detection_right(gt, names):
                            det_fail[(mname, r, dens)] += 1
                        elif history[r].result.as_dict() == {m: n for m, n in gt.items() if n is not None}:
                            wins[(mname, r, dens)] += 1
            if progress:
                progress(f"trial {k + 1}/{trials} (seed {seed}): detection {'ok' if detected else 'WRONG'}")
    finally:
        tw.close()
    cells = tuple(
        Cell(m, r, d, wins[(m, r, d)], trials, det_fail[(m, r, d)]) for m in matchers for d in densities for r in rounds
    )
    timings = {"detect_s": det_s / max(trials, 1)}
    timings.update({f"{m}_match_s": match_s[m] / max(match_n[m], 1) for m in matchers})
    return StudyResult(cells=cells, timings=timings, detection_ok=det_ok, trials=trials, clutter=clutter is not None)


def format_table(result: StudyResult) -> str:
    """The study as a text table: one row per matcher and density, one column per round count; each cell
    reads ``successes/trials`` and, when some trials failed at detection, ``(N det)``."""
    rounds = sorted({c.rounds for c in result.cells})
    head = f"{'matcher':<12}{'pairs/round':<13}" + "".join(f"{f'{r} rounds':>16}" for r in rounds)
    lines = [head, "-" * len(head)]
    rows: dict[tuple[str, str], dict[int, Cell]] = {}
    for c in result.cells:
        rows.setdefault((c.matcher, c.density), {})[c.rounds] = c
    for (m, d), by_round in rows.items():
        lines.append(f"{m:<12}{d:<13}" + "".join(f"{_cell(by_round[r]):>16}" for r in rounds))
    return "\n".join(lines)


def _cell(c: Cell) -> str:
    det = f" ({c.detection_failures} det)" if c.detection_failures else ""
    return f"{c.success}/{c.trials}{det}"
