"""A person reviews in the Prefect UI: real `prefect server start`, headless Chromium, the flow's form.

The plan flow runs in its own process with ``--review ui``; the test opens the paused run in the V1 UI
(``/runs/flow-run/<id>``), presses Resume, fills the form and submits — first feedback (one refinement
round), then an approval — and checks that the run finishes and every review is stored.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from storage import Store

pytestmark = pytest.mark.slow

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]  # fmt: skip


def _ensure_chromium() -> str:
    """Debian's chromium (installed here if missing: the test brings what it needs)."""
    if not Path(CHROMIUM).exists():
        subprocess.run(["apt-get", "update", "-qq"], check=True, timeout=600)
        subprocess.run(
            ["apt-get", "install", "-y", "-qq", "chromium"], check=True, timeout=900,
            env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"},
        )  # fmt: skip
    return CHROMIUM


def _paused_run(api: str, deadline_s: float = 240) -> str:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        runs = httpx.post(f"{api}/flow_runs/filter", json={"limit": 20}, timeout=10).json()
        for run in runs:
            if run["state"] and run["state"]["type"] == "PAUSED":
                return str(run["id"])
        time.sleep(1)
    raise AssertionError("the plan flow never paused for review")


def _answer_in_ui(base: str, run_id: str, *, approve: bool, feedback: str = "") -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=_ensure_chromium(), args=FLAGS)
        context = browser.new_context()
        # nothing but the local server (the UI would call an analytics host)
        context.route("**/*", lambda route: route.continue_() if route.request.url.startswith(base) else route.abort())
        page = context.new_page()
        page.goto(f"{base}/runs/flow-run/{run_id}")
        try:
            page.get_by_role("button", name="Resume").first.click(timeout=60_000)
        except Exception:
            page.screenshot(path=os.environ.get("VIDEO2BT_UI_SHOT", "/tmp/ui-review-failure.png"))
            raise
        props = page.locator(".schema-form-property")
        props.filter(has_text="Reviewer").locator("textarea").fill("playwright")
        if feedback:
            props.filter(has_text="Feedback").locator("textarea").fill(feedback)
        if approve:
            props.filter(has_text="Approved").get_by_role("switch").click()
        with page.expect_response(lambda r: "/resume" in r.url, timeout=60_000) as answer:
            page.get_by_role("button", name="Submit").click()
        assert answer.value.ok, answer.value.status
        browser.close()


def _wait_resumed(api: str, run_id: str, deadline_s: float = 60) -> None:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        state = httpx.get(f"{api}/flow_runs/{run_id}", timeout=10).json()["state"]["type"]
        if state != "PAUSED":
            return
        time.sleep(0.5)
    raise AssertionError("the run stayed paused after the form was submitted")


def test_reviews_in_the_prefect_ui(real_server: str, demo_video: Path, tmp_path: Path) -> None:
    _ensure_chromium()
    video = tmp_path / "ui.mp4"
    shutil.copy(demo_video, video)
    db = tmp_path / "ui.duckdb"
    env = {
        **os.environ, "PREFECT_API_URL": real_server, "VIDEO2BT_DB": str(db), "VIDEO2BT_REVIEW_POLL_S": "1",
        "PREFECT_HOME": str(tmp_path / "prefect-client"),
    }  # fmt: skip
    flow = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "plan", str(video), "--review", "ui", "--json"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    base = real_server.removesuffix("/api")
    try:
        first = _paused_run(real_server)
        _answer_in_ui(base, first, approve=False, feedback="drop the last step")
        _wait_resumed(real_server, first)
        second = _paused_run(real_server)
        assert second == first  # the same run pauses again at the synthesize review
        _answer_in_ui(base, second, approve=True)
        out, err = flow.communicate(timeout=300)
    finally:
        if flow.poll() is None:
            flow.kill()
    assert flow.returncode == 0, err[-3000:]
    assert '"subtasks"' in out
    with Store(db) as store:
        run = store.runs("plan")[0]
        assert run.status == "completed"
        reviews = [(n, r.stage, r.approved, r.feedback, r.reviewer) for n, r in store.reviews(run.id)]
        assert reviews == [
            (0, "interpret", False, "drop the last step", "playwright"),
            (1, "interpret", True, "", "auto"),
            (0, "synthesize", True, "", "playwright"),
        ]
        refined = store.artifact(run.id, "refine_interpret", "task_plan_round1").json()
        assert [(s["skill"], s["part"], s["target"]) for s in refined["subtasks"]] == [("insert", "gear1", "shaft1")]
