"""The CLI as a user meets it: help lists every command; bad input is one line and a distinct exit code."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cli.main", *args], capture_output=True, text=True, timeout=120)


def test_help_lists_the_commands() -> None:
    out = _cli("--help").stdout
    for command in ("demo", "run", "plan", "rerun", "serve", "report", "runs", "show", "specs", "bt", "execute",
                    "eval", "sim", "match", "transcribe", "keyframes", "render-demo"):  # fmt: skip
        assert command in out
    studies = _cli("eval", "--help").stdout
    assert "planning" in studies and "matching" in studies and "execution" in studies


def test_eval_planning_on_a_folder_without_demonstrations(tmp_path: Path) -> None:
    (tmp_path / "notes.yaml").write_text("title: not a demonstration\n")
    proc = _cli("eval", "planning", str(tmp_path))
    assert proc.returncode == 6
    assert proc.stderr.startswith("video2bt: error:") and "holds no demonstration" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_demonstration_without_media(tmp_path: Path) -> None:
    (tmp_path / "d1.yaml").write_text("language: en\nsteps: [{skill: insert, part: gear1, target: shaft1}]\n")
    proc = _cli("eval", "planning", str(tmp_path))
    assert proc.returncode == 6 and "neither d1.mp4 nor d1.wav" in proc.stderr


def test_plan_of_a_missing_video_and_a_bad_key_frame_list(tmp_path: Path) -> None:
    for command in ("plan", "transcribe", "keyframes", "run"):  # one missing input, one exit code everywhere
        proc = _cli(command, str(tmp_path / "missing.mp4"))
        assert proc.returncode == 41 and "missing.mp4: no such" in proc.stderr, (command, proc.stderr)
    video = tmp_path / "x.mp4"
    video.write_bytes(b"not really")
    proc = _cli("plan", str(video), "--at", "1.5,soon")
    assert proc.returncode == 6 and "--at '1.5,soon'" in proc.stderr


def test_runs_on_a_fresh_machine(tmp_path: Path) -> None:
    import os

    env = {**os.environ, "VIDEO2BT_DB": str(tmp_path / "none.duckdb")}
    proc = subprocess.run(
        [sys.executable, "-m", "cli.main", "runs"], capture_output=True, text=True, env=env, timeout=60
    )
    assert proc.returncode == 0 and "no runs yet" in proc.stdout
    show = subprocess.run(
        [sys.executable, "-m", "cli.main", "show", "abc"], capture_output=True, text=True, env=env, timeout=60
    )
    assert show.returncode == 3 and "nothing has run yet" in show.stderr


def test_a_reader_that_stops_early_is_not_an_error(tmp_path: Path) -> None:
    import os

    from storage import Store

    db = tmp_path / "v.duckdb"
    with Store(db) as store:
        for k in range(3):
            store.start_run("plan", {"video": f"v{k}.mp4"})
    env = {**os.environ, "VIDEO2BT_DB": str(db)}
    # `video2bt runs | head -0`: the pipe is closed before the first line is written
    proc = subprocess.Popen([sys.executable, "-m", "cli.main", "runs"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env)  # fmt: skip
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and err == "", err
