"""A person reviews in the Prefect UI: real `prefect server start`, headless Chromium, the flow's form.

The plan flow runs in its own process with ``--review ui``. The first test drives the default (new, V2)
UI the way a reviewer does — the run's page, its ⋮ menu, Resume, the form — on a German video reviewed in
English: an unintelligible feedback (asked again), a correction (applied), the corrected plan approved,
then the tree; it checks what the form shows (pictures unscaled, so their labels keep their size; no text
tree wider than its box; a link to the review's own page) and the pause lines the flow prints. The second
re-opens a timed-out review with ``video2bt rerun``. The last keeps the old (V1) UI's path
(``/runs/flow-run/<id>``, a Resume button) while Prefect ships it.

Screenshots of each review (the form as shown, and its whole description) are kept under
``$VIDEO2BT_TEST_ARTIFACTS/ui-review`` when that is set, else under the test's ``tmp_path``; the test
prints the folder.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

from storage import Store

pytestmark = pytest.mark.slow

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]  # fmt: skip
WAIT_MS = 60_000
HEADINGS = re.compile(r"^(Subtasks|Behaviour tree)$")  # the first heading of each review's description


def _ensure_chromium() -> str:
    """Debian's chromium (installed here if missing: the test brings what it needs)."""
    if not Path(CHROMIUM).exists():
        subprocess.run(["apt-get", "update", "-qq"], check=True, timeout=600)
        subprocess.run(
            ["apt-get", "install", "-y", "-qq", "chromium"], check=True, timeout=900,
            env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"},
        )  # fmt: skip
    return CHROMIUM


def _shots_dir(tmp_path: Path, name: str) -> Path:
    root = os.environ.get("VIDEO2BT_TEST_ARTIFACTS")
    folder = (Path(root) if root else tmp_path) / "ui-review" / name
    folder.mkdir(parents=True, exist_ok=True)
    print(f"screenshots of each review: {folder}")
    return folder


def _state(api: str, run_id: str) -> str:
    return str(httpx.get(f"{api}/flow_runs/{run_id}", timeout=10).json()["state"]["type"])


def _next_pause(api: str, flow: subprocess.Popen[str], video: Path, run_id: str | None = None) -> str | None:
    """The id of the run planning ``video`` once it is paused (``run_id``: that run), or None when the flow
    process ended first."""
    end = time.monotonic() + 240
    while time.monotonic() < end:
        if run_id is None:  # this test's run: another test's may be left paused on the same server
            runs = httpx.post(f"{api}/flow_runs/filter", json={"limit": 20}, timeout=10).json()
            paused = [
                str(r["id"])
                for r in runs
                if r["state"] and r["state"]["type"] == "PAUSED" and r["parameters"].get("video") == str(video)
            ]
            if paused:
                return paused[0]
        elif _state(api, run_id) == "PAUSED":
            return run_id
        if flow.poll() is not None:
            return None
        time.sleep(0.5)
    raise AssertionError("the plan flow never paused for review")


def _wait_resumed(api: str, run_id: str, deadline_s: float = 60) -> None:
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        if _state(api, run_id) != "PAUSED":
            return
        time.sleep(0.5)
    raise AssertionError("the run stayed paused after the form was submitted")


@contextmanager
def _browser(base: str) -> Iterator[Any]:
    """A page of a headless Chromium that reaches nothing but the local server (the UI calls analytics hosts)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=_ensure_chromium(), args=FLAGS)
        context = browser.new_context(viewport={"width": 1280, "height": 900})
        context.route("**/*", lambda r: r.continue_() if r.request.url.startswith(base) else r.abort())
        try:
            yield context.new_page()
        finally:
            browser.close()


def _shoot(page: Any, dialog: Any, folder: Path, name: str) -> None:
    """The form as the reviewer sees it, and its whole description (the scroll box's limit lifted)."""
    page.wait_for_function(
        "() => [...document.querySelectorAll('[role=dialog] img')].every(i => i.complete && i.naturalWidth > 0)"
    )
    dialog.screenshot(path=str(folder / f"{name}.png"))
    lift = """(on) => { const d = document.querySelector('[role=dialog]');
        for (const e of [d, ...d.querySelectorAll('*')]) { const y = getComputedStyle(e).overflowY;
          if (e === d || e.dataset.lifted || y === 'auto' || y === 'scroll') { e.dataset.lifted = '1';
            e.style.maxHeight = on ? 'none' : ''; e.style.overflowY = on ? 'visible' : ''; } } }"""
    page.evaluate(lift, True)
    page.set_viewport_size({"width": 1280, "height": 8000})
    dialog.screenshot(path=str(folder / f"{name}-whole.png"))
    page.set_viewport_size({"width": 1280, "height": 900})
    page.evaluate(lift, False)  # the form as it was: its buttons inside the window again


def _form_measures(page: Any) -> dict[str, Any]:
    """What the reviewer's eyes get: each picture's natural and shown width, text boxes that cut lines off."""
    return dict(
        page.evaluate(
            """() => { const d = document.querySelector('[role=dialog]');
            return { images: [...d.querySelectorAll('img')].map(i => [i.naturalWidth, i.getBoundingClientRect().width]),
                     cut: [...d.querySelectorAll('pre')].filter(p => p.scrollWidth > p.clientWidth + 1).length,
                     links: [...d.querySelectorAll('a')].map(a => a.href) }; }"""
        )
    )


def _answer_v2(
    page: Any, base: str, run_id: str, folder: Path, name: str, decide: Callable[[str, Any], tuple[bool, str]]
) -> str:
    """Answer the paused run's review in the default UI; ``decide(heading, dialog)`` gives (approve, feedback).

    Returns the review's first heading ("Subtasks" or "Behaviour tree").
    """
    page.goto(f"{base}/v2/runs/flow-run/{run_id}")
    page.get_by_role("button", name="Open menu").click(timeout=WAIT_MS)  # Resume sits under the ⋮ menu
    page.get_by_role("menuitem", name="Resume").click(timeout=WAIT_MS)
    dialog = page.get_by_role("dialog")
    heading = dialog.get_by_role("heading", name=HEADINGS).first
    heading.wait_for(timeout=WAIT_MS)
    title = heading.inner_text().strip()
    _shoot(page, dialog, folder, name)
    measures = _form_measures(page)
    assert measures["images"] or title != "Behaviour tree", "the tree review shows no pictures"
    for natural, shown in measures["images"]:
        assert natural <= 440 and shown >= natural - 1, (natural, shown)  # shown unscaled: labels keep their px
    assert measures["cut"] == 0, "a text tree is wider than its box"
    assert f"/v2/runs/flow-run/{run_id}?tab=Artifacts" in measures["links"][0], measures["links"]  # its full page
    approve, feedback = decide(title, dialog)
    dialog.get_by_label("Reviewer").fill("playwright")
    if feedback:
        dialog.get_by_label("Feedback").fill(feedback)
    if approve:
        dialog.get_by_role("switch").click()
    with page.expect_response(lambda r: "/resume" in r.url, timeout=WAIT_MS) as answer:
        dialog.get_by_role("button", name="Resume").click()
    assert answer.value.ok, answer.value.status
    return title


def _answer_v1(page: Any, base: str, run_id: str, folder: Path, name: str) -> None:
    """Approve the paused run's review in the old UI (its own Resume button, `.schema-form-property` fields)."""
    page.goto(f"{base}/runs/flow-run/{run_id}")
    page.get_by_role("button", name="Resume").first.click(timeout=WAIT_MS)
    props = page.locator(".schema-form-property")
    props.filter(has_text="Reviewer").locator("textarea").wait_for(timeout=WAIT_MS)
    page.screenshot(path=str(folder / f"{name}.png"))
    props.filter(has_text="Reviewer").locator("textarea").fill("playwright")
    props.filter(has_text="Approved").get_by_role("switch").click()
    with page.expect_response(lambda r: "/resume" in r.url, timeout=WAIT_MS) as answer:
        page.get_by_role("button", name="Submit").click()
    assert answer.value.ok, answer.value.status


def _start_plan(
    real_server: str, demo_video: Path, tmp_path: Path, pipeline: Path | None = None
) -> tuple[subprocess.Popen[str], Path, Path]:
    video = tmp_path / "ui.mp4"
    shutil.copy(demo_video, video)
    db = tmp_path / "ui.duckdb"
    flow = _video2bt(["plan", str(video), "--review", "ui", "--json",
                      *(["--pipeline", str(pipeline)] if pipeline else [])], real_server, db, tmp_path)  # fmt: skip
    return flow, db, video


def _video2bt(args: list[str], real_server: str, db: Path, tmp_path: Path) -> subprocess.Popen[str]:
    env = {
        **os.environ, "PREFECT_API_URL": real_server, "VIDEO2BT_DB": str(db), "VIDEO2BT_REVIEW_POLL_S": "1",
        "PREFECT_HOME": str(tmp_path / "prefect-client"),
    }  # fmt: skip
    return subprocess.Popen(
        [sys.executable, "-m", "cli.main", *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _finish(flow: subprocess.Popen[str]) -> tuple[str, str]:
    out, err = flow.communicate(timeout=300)
    assert flow.returncode == 0, err[-3000:]
    assert '"subtasks"' in out
    return out, err


@pytest.fixture(scope="module")
def german_video(shared_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A shared German narration (a real voice; 2 steps: gear1 → shaft1, cover plate → base plate), rendered."""
    out = tmp_path_factory.mktemp("german") / "demo_09.mp4"
    subprocess.run(
        [sys.executable, "-m", "cli.main", "render-demo", str(shared_dir / "narrations" / "demo_09.yaml"),
         "--out", str(out), "--fps", "8", "--size", "320x240", "--quiet"], check=True, timeout=300,
    )  # fmt: skip
    return out


def _pause_lines(err: str, run_id: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("video2bt: review:") and run_id in line]


def test_reviews_in_the_default_prefect_ui(real_server: str, german_video: Path, tmp_path: Path) -> None:
    """A German video, reviewed in English: an unintelligible feedback is asked again (the run goes on), an
    English correction is applied, the corrected plan is approved with the form, then the tree."""
    _ensure_chromium()
    folder = _shots_dir(tmp_path, "default-ui")
    flow, db, video = _start_plan(real_server, german_video, tmp_path)
    base = real_server.removesuffix("/api")
    asked: list[str] = []

    def nonsense(title: str, dialog: Any) -> tuple[bool, str]:
        assert title == "Subtasks" and dialog.get_by_role("cell", name="base_plate", exact=True).count() == 1
        assert dialog.get_by_role("img", name=re.compile(r"^\d+\.\d s: .+")).count() >= 2  # time and sentence
        return False, "blorp the wibble, frobnicate it sideways"

    def correction(title: str, dialog: Any) -> tuple[bool, str]:
        assert title == "Subtasks"
        assert dialog.get_by_text("Your feedback could not be applied").count() == 1  # asked again, with why
        return False, "drop the last step"

    def corrected(title: str, dialog: Any) -> tuple[bool, str]:
        assert title == "Subtasks" and dialog.get_by_text("Corrected after your feedback").count() == 1
        assert dialog.get_by_role("cell", name="base_plate", exact=True).count() == 0  # the cover plate step is gone
        return True, ""

    def tree(title: str, dialog: Any) -> tuple[bool, str]:
        assert title == "Behaviour tree"
        return True, ""

    try:
        with _browser(base) as page:
            run_id = _next_pause(real_server, flow, video)
            assert run_id is not None, flow.communicate()[1][-3000:]
            for n, decide in enumerate((nonsense, correction, corrected, tree), start=1):
                if n > 1:
                    _wait_resumed(real_server, run_id)
                    assert _next_pause(real_server, flow, video, run_id) == run_id, f"no review {n}"
                asked.append(_answer_v2(page, base, run_id, folder, f"{n}-review", decide))
        _, err = _finish(flow)
    finally:
        if flow.poll() is None:
            flow.kill()
    assert asked == ["Subtasks", "Subtasks", "Subtasks", "Behaviour tree"], asked
    lines = _pause_lines(err, run_id)
    assert len(lines) == 4 and all(f"{base}/v2/runs/flow-run/{run_id}" in line for line in lines), lines
    with Store(db) as store:
        run = store.runs("plan")[0]
        assert run.status == "completed"
        reviews = [(n, r.stage, r.approved, r.feedback, r.reviewer) for n, r in store.reviews(run.id)]
        assert reviews == [
            (0, "interpret", False, "blorp the wibble, frobnicate it sideways", "playwright"),
            (1, "interpret", False, "drop the last step", "playwright"),
            (2, "interpret", True, "", "playwright"),
            (0, "synthesize", True, "", "playwright"),
        ]
        plan = store.artifact(run.id, "synthesize", "bt_plan").json()
        assert [(s["skill"], s["part"], s["target"]) for s in plan["task"]["subtasks"]] == [
            ("insert", "gear1", "shaft1")
        ]
    report = _video2bt(["report", run.id, "--out", str(tmp_path / "report")], real_server, db, tmp_path)
    assert report.wait(timeout=120) == 0, report.communicate()[1][-2000:]
    (page_file,) = (tmp_path / "report").glob("*.html")
    html = page_file.read_text(encoding="utf-8")
    final, drafts = html.split("<h2>Subtasks (final plan", 1)[1].split("<h2>", 1)[0].split("<h3>Earlier drafts", 1)
    table = final.split("<p>Constraints", 1)[0]
    assert "gear1" in table and "cover_plate" not in table and "cover_plate" in drafts  # corrected; draft below
    history = html.split("<h2>Review history</h2>", 1)[1].split("<h2>", 1)[0]
    assert "blorp the wibble" in history and "drop the last step" in history and history.count("playwright") == 4
    assert "<h2>Execution</h2>" not in html  # a plan-only run


def test_a_timed_out_review_is_reopened_by_rerun_in_the_default_ui(
    real_server: str, demo_video: Path, tmp_path: Path
) -> None:
    """Nobody answers within the review timeout: the run fails with one line; ``video2bt rerun`` asks that
    review again (it does not replay anything), and the form approves it."""
    import yaml

    from specs import SPECS_ROOT

    _ensure_chromium()
    folder = _shots_dir(tmp_path, "rerun")
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    spec["review_timeout_s"] = 15
    pipeline = tmp_path / "short-review.yaml"
    pipeline.write_text(yaml.safe_dump(spec))
    flow, db, video = _start_plan(real_server, demo_video, tmp_path, pipeline)
    base = real_server.removesuffix("/api")
    first_run = _next_pause(real_server, flow, video)
    assert first_run is not None, flow.communicate()[1][-3000:]
    _, err = flow.communicate(timeout=300)  # nobody answers
    assert flow.returncode != 0 and err.strip().splitlines()[-1].startswith("video2bt: error: review of 'interpret'")
    with Store(db) as store:
        (failed,) = store.runs("plan")
    rerun = _video2bt(["rerun", failed.id, "--json"], real_server, db, tmp_path)
    try:
        with _browser(base) as page:
            run_id = _next_pause(real_server, rerun, video)
            assert run_id is not None and run_id != first_run, rerun.communicate()[1][-3000:]
            _answer_v2(page, base, run_id, folder, "1-interpret-again", lambda title, dialog: (True, ""))
            _wait_resumed(real_server, run_id)
            assert _next_pause(real_server, rerun, video, run_id) == run_id  # the tree
            _answer_v2(page, base, run_id, folder, "2-synthesize", lambda title, dialog: (True, ""))
        _, err = rerun.communicate(timeout=300)
        assert rerun.returncode == 0, err[-3000:]
        assert _pause_lines(err, run_id)
    finally:
        if rerun.poll() is None:
            rerun.kill()
    with Store(db) as store:
        run = store.run(failed.id)
        assert run.status == "completed"
        answered = [(n, r.stage, r.approved, r.reviewer) for n, r in store.reviews(run.id) if r.reviewer != "auto"]
        assert (0, "interpret", True, "playwright") in answered and (0, "synthesize", True, "playwright") in answered


def test_reviews_in_the_old_prefect_ui(real_server: str, demo_video: Path, tmp_path: Path) -> None:
    _ensure_chromium()
    folder = _shots_dir(tmp_path, "old-ui")
    flow, db, video = _start_plan(real_server, demo_video, tmp_path)
    base = real_server.removesuffix("/api")
    try:
        with _browser(base) as page:
            run_id = _next_pause(real_server, flow, video)
            assert run_id is not None, flow.communicate()[1][-3000:]
            _answer_v1(page, base, run_id, folder, "1-interpret")
            _wait_resumed(real_server, run_id)
            assert _next_pause(real_server, flow, video, run_id) == run_id  # the synthesize review
            _answer_v1(page, base, run_id, folder, "2-synthesize")
        _finish(flow)
    finally:
        if flow.poll() is None:
            flow.kill()
    with Store(db) as store:
        run = store.runs("plan")[0]
        reviews = [(n, r.stage, r.approved, r.reviewer) for n, r in store.reviews(run.id)]
        assert run.status == "completed" and reviews == [
            (0, "interpret", True, "playwright"),
            (0, "synthesize", True, "playwright"),
        ]
