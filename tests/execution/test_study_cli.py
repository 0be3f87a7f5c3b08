"""``video2bt eval execution`` end to end on a small grid: real Prefect flow, real trial processes, real MuJoCo."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow


def test_eval_execution_prints_cells_writes_the_figure_and_shows_progress(tmp_path: Path) -> None:
    env = {**os.environ, "VIDEO2BT_HOME": str(tmp_path / "home")}
    out = tmp_path / "study"
    args = ["eval", "execution", "--trials", "1", "--subtasks", "1", "--perception", "oracle", "--out", str(out)]
    proc = subprocess.run(
        [sys.executable, "-m", "cli.main", *args, "--json"], capture_output=True, text=True, timeout=600, env=env
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(proc.stdout)
    cells = {(c["subtasks"], c["disturbance"], c["recovery"]): c for c in report["cells"]}
    assert set(cells) == {(1, d, True) for d in ("none", "I", "II", "III")}  # no ablation without 5 subtasks
    assert all(c["trials"] == 1 and 0 <= c["TS"] <= 1 for c in cells.values())
    assert cells[(1, "none", True)]["DRR"] is None
    assert Path(report["figure"]).is_file() and Path(report["figure"]).read_bytes()[:4] == b"\x89PNG"
    assert report["perception"] == {"backend": "oracle", "m1": None}  # the oracle has no M1
    assert json.loads((out / "execution_study.json").read_text())["perception"] == report["perception"]
    progress = [line for line in proc.stderr.splitlines() if line.startswith("[")]
    assert len(progress) == 4 and progress[-1].startswith("[4/4 ")
    assert any("gearset_1-none-s0-rec" in line for line in progress)
