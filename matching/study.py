"""The matching study (the paper's Table III): matchers × review rounds × pairs per round.

Each trial is a randomized view (:mod:`.layouts`); the detector cuts it into masks, ground truth
(the simulator's segmentation) names each mask, and a trial succeeds at round k when every part
is matched to its mask after k review rounds by the :class:`.refine.SimulatedReviewer`.
A trial whose detection is wrong (a part missed, split or merged) fails in every cell.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field

from matching.base import Matcher, part_names
from matching.detect import detect
from matching.errors import MatchError
from matching.layouts import TrialConfig, TrialWorld, truth
from matching.refine import DENSITIES, Density, SimulatedReviewer, refine
from schemas.scene import Scene

ROUNDS: tuple[int, ...] = (0, 1, 3, 5)


@dataclass(frozen=True)
class Cell:
    """Successes of one matcher after ``rounds`` rounds at one correction density."""

    matcher: str
    rounds: int
    density: Density
    success: int
    trials: int


@dataclass(frozen=True)
class StudyResult:
    """All cells plus timings (timings are not part of the JSON contract)."""

    cells: tuple[Cell, ...]
    timings: dict[str, float] = field(default_factory=dict)
    detection_ok: int = 0

    def to_json(self) -> dict[str, list[dict[str, object]]]:
        """``{"cells": [{"matcher", "rounds", "density", "success", "trials"}, …]}``."""
        return {"cells": [asdict(c) for c in self.cells]}


def run_study(
    scene: Scene,
    matchers: Mapping[str, Matcher],
    *,
    trials: int = 15,
    rounds: Sequence[int] = ROUNDS,
    densities: Sequence[Density] = DENSITIES,
    seed_base: int = 0,
    trial_cfg: TrialConfig | None = None,
    progress: Callable[[str], None] | None = None,
) -> StudyResult:
    """Run every matcher on ``trials`` randomized views with simulated review rounds."""
    names = set(part_names(scene))
    wins: dict[tuple[str, int, str], int] = {(m, r, d): 0 for m in matchers for r in rounds for d in densities}
    match_s: dict[str, float] = {m: 0.0 for m in matchers}
    match_n: dict[str, int] = {m: 0 for m in matchers}
    det_s = 0.0
    det_ok = 0
    tw = TrialWorld(scene, trial_cfg)
    try:
        for k in range(trials):
            seed = seed_base + k
            cap = tw.capture(seed)
            t0 = time.perf_counter()
            det = detect(cap.rgb, cap.depth, cap.camera, scene)
            det_s += time.perf_counter() - t0
            gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
            named = [n for n in gt.values() if n is not None]
            detected = len(named) == len(names) == len(set(named)) == len(gt)
            det_ok += detected
            expected = {m: n for m, n in gt.items() if n is not None}
            for mname, matcher in matchers.items():
                t0 = time.perf_counter()
                matcher.match(det, scene, {})
                match_s[mname] += time.perf_counter() - t0
                match_n[mname] += 1
                for dens in densities:
                    reviewer = SimulatedReviewer(gt, dens, seed=seed)
                    try:
                        history = refine(matcher, det, scene, reviewer, max(rounds))
                    except MatchError as exc:  # e.g. a VLM that never answers validly: this trial fails
                        if progress:
                            progress(f"trial {k + 1}: {mname} failed: {exc}")
                        continue
                    for r in rounds:
                        if detected and history[r].as_dict() == expected:
                            wins[(mname, r, dens)] += 1
            if progress:
                progress(f"trial {k + 1}/{trials} (seed {seed}): detection {'ok' if detected else 'WRONG'}")
    finally:
        tw.close()
    cells = tuple(Cell(m, r, d, wins[(m, r, d)], trials) for m in matchers for d in densities for r in rounds)
    timings = {"detect_s": det_s / max(trials, 1)}
    timings.update({f"{m}_match_s": match_s[m] / max(match_n[m], 1) for m in matchers})
    return StudyResult(cells=cells, timings=timings, detection_ok=det_ok)


def format_table(result: StudyResult) -> str:
    """The study as a text table: one row per matcher and density, one column per round count."""
    rounds = sorted({c.rounds for c in result.cells})
    head = f"{'matcher':<12}{'pairs/round':<13}" + "".join(f"{f'{r} rounds':>11}" for r in rounds)
    lines = [head, "-" * len(head)]
    rows: dict[tuple[str, str], dict[int, Cell]] = {}
    for c in result.cells:
        rows.setdefault((c.matcher, c.density), {})[c.rounds] = c
    for (m, d), by_round in rows.items():
        lines.append(
            f"{m:<12}{d:<13}" + "".join(f"{f'{by_round[r].success}/{by_round[r].trials}':>11}" for r in rounds)
        )
    return "\n".join(lines)
