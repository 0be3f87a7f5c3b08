"""``video2bt sim check`` and ``video2bt sim snapshot``."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import pytest

from cli.main import main
from schemas.errors import ExitCode


def test_sim_check_reports_a_clean_world(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "check", "--seconds", "0.2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ok"] and report["warnings"] == {}
    assert {"gear1", "compound_gear", "cover_plate", "hand", "wide_gripper"} <= set(report["bodies"])
    assert report["cameras"] == ["realsense", "demo"]


def test_sim_snapshot_writes_a_png_and_rejects_unknown_cameras(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demo.png"
    assert main(["sim", "snapshot", "--camera", "demo", "--no-robot", "--size", "320x240", "--out", str(out)]) == 0
    image = cv2.imread(str(out))
    assert image is not None and image.shape == (240, 320, 3) and image.std() > 5
    assert main(["sim", "snapshot", "--camera", "side", "--out", str(tmp_path / "x.png")]) == ExitCode.SIM
    assert "unknown camera 'side'" in capsys.readouterr().err
