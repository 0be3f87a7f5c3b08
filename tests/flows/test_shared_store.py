"""Several ``video2bt`` processes on one data dir at once: plans side by side, a review that waits, reads meanwhile.

Real processes, real DuckDB, each ``plan`` with Prefect's own server (no ``PREFECT_API_URL``, as a user runs it).
The flow holds the store only for each stage's transaction, so none of them fails with "store locked" (exit 4).
"""

from __future__ import annotations

import shutil
import statistics
import time
from pathlib import Path

import pytest

from storage import Store
from tests.flows.conftest import DEMO_STEPS
from tests.flows.plan_processes import RunsLoop, cli, data_dir_env, paused_flow_run, resume, start_plan

pytestmark = pytest.mark.slow


def _steps(result: dict[str, object]) -> list[tuple[str, str, str]]:
    subtasks = result["subtasks"]
    assert isinstance(subtasks, list)
    return [(s["skill"], s["part"], s["target"]) for s in subtasks]


def _wait_for_a_run(db: Path, deadline_s: float = 180) -> None:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        if db.exists():
            with Store(db, read_only=True) as store:
                if store.runs():
                    return
        time.sleep(0.5)
    raise AssertionError(f"no run was recorded in {db}")


def _paused(api: str) -> str:
    try:
        return paused_flow_run(api, deadline_s=0)
    except AssertionError:
        return ""


def test_plans_run_side_by_side_while_a_review_waits_and_runs_is_read(demo_video: Path, tmp_path: Path) -> None:
    home = tmp_path / "home"
    env = data_dir_env(home)
    videos = []
    for name in ("reviewed", "first", "second"):
        videos.append(tmp_path / f"{name}.mp4")
        shutil.copy(demo_video, videos[-1])
    db = home / "video2bt.duckdb"
    t0 = time.monotonic()
    reviewed = start_plan(videos[0], env, tmp_path, "reviewed", "--review", "ui")
    plans = []
    loop = RunsLoop(env).start()
    reader_waits: list[float] = []
    try:
        api = f"http://127.0.0.1:{reviewed.server_port()}/api"
        _wait_for_a_run(db)  # its flow has begun; it pauses for review a few stages later
        plans = [start_plan(v, env, tmp_path, v.stem, "--review", "auto") for v in videos[1:]]
        print(f"\nthe reviewed run was recorded {time.monotonic() - t0:.0f} s in")
        flow_run, paused_at = "", 0.0
        while any(p.proc.poll() is None for p in plans):  # a reader in this process too, to measure its waits
            with Store(db, read_only=True) as store:
                store.runs()
            reader_waits.append(store.lock_waits.wait_s)
            if not flow_run:
                flow_run = _paused(api)
                paused_at = time.monotonic() if flow_run else 0.0
            time.sleep(0.5)
        ended_at = time.monotonic()
        print(f"\nthe two plans ended {ended_at - t0:.0f} s in; the review waited since {paused_at - t0:.0f} s")
        flow_run = flow_run or paused_flow_run(api)
        assert paused_at and paused_at < ended_at  # the others completed while the review waited
        codes = [p.wait(240) for p in plans]
        assert codes == [0, 0], [p.stderr()[-1500:] for p in plans]
        assert all(_steps(p.result()) == list(DEMO_STEPS) for p in plans)
        # the review is still waiting, and the store shows it while it does
        with Store(db, read_only=True) as store:
            waiting = next(r for r in store.runs("plan") if Path(r.inputs["video"]).name == "reviewed.mp4")
        assert waiting.status == "running"
        shown = cli(env, "show", waiting.id[:12])
        assert shown.returncode == 0 and "status running" in shown.stdout, shown.stderr
        report = cli(env, "report", waiting.id[:12], "--out", str(tmp_path / "reports"))
        assert report.returncode == 0, report.stderr
        held_s = time.monotonic() - paused_at
        resume(api, flow_run)  # the interpret review, then the synthesize review of the same run
        assert paused_flow_run(api, deadline_s=120) == flow_run
        resume(api, flow_run)
        assert reviewed.wait(240) == 0, reviewed.stderr()[-2000:]
    finally:
        loop.stop()
        for p in (reviewed, *plans):
            p.kill()
    assert _steps(reviewed.result()) == list(DEMO_STEPS)
    failed = [(code, err) for code, _s, err in loop.calls if code != 0]
    assert loop.calls and not failed, failed[:3]
    assert any("running" in s.values() for s in loop.statuses)  # `runs` was read while plans ran
    with Store(db, read_only=True) as store:
        runs = store.runs("plan")
        assert len(runs) == 3 and {r.status for r in runs} == {"completed"}
        waits = {Path(r.inputs["video"]).stem: store.metrics(r.id) for r in runs}
    figures = {
        name: {k.removeprefix("store."): round(v, 3) for k, (v, _u) in m.items() if k.startswith("store.")}
        for name, m in waits.items()
    }
    seconds = sorted(s for _c, s, _e in loop.calls)
    print(
        f"\nlock waits per plan: {figures}\n`video2bt runs` calls: {len(seconds)}, wall s min/median/max "
        f"{seconds[0]:.2f}/{statistics.median(seconds):.2f}/{seconds[-1]:.2f}\nin-process reader: {len(reader_waits)} "
        f"opens, waited max {max(reader_waits, default=0):.3f} s\nreview held {held_s:.0f} s while the others ran"
    )
    for name, m in figures.items():
        assert m["lock_wait_max_seconds"] < 10, (name, m)  # short transactions: nobody waits long
