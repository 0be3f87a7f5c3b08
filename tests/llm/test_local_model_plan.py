"""``video2bt plan`` with real local models (issue 18), end to end through the CLI: a real llama.cpp server
(xllamacpp) with SmolLM2 on a shared narration, the same model behind a server that refuses ``json_schema``
with HTTP 500 (as llama-cpp-python does), and a server that turns slow. Whatever the model answers, the run
ends in a checked plan or one error line — never a traceback — every refused answer is on record, and each
review a person is asked for in the Prefect UI shows what the model got wrong in that stage.
"""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
import yaml

from flows.summaries import review_artifact_key
from llm.local import LocalServer, gguf_path
from schemas import BTPlan, TaskPlan
from specs import SPECS_ROOT
from tests.flows.plan_processes import resume

pytestmark = pytest.mark.slow
VIDEO2BT = [sys.executable, "-m", "cli.main"]


@pytest.fixture(scope="module")
def home(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One data dir for the module, so the narration's transcript and key frames are computed once."""
    return tmp_path_factory.mktemp("local-model-home")


@pytest.fixture(scope="module")
def narrated(shared_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A shared narration (a real voice) rendered as a demonstration video."""
    out = tmp_path_factory.mktemp("narrated") / "demo_05.mp4"
    _video2bt(["render-demo", str(shared_dir / "narrations" / "demo_05.yaml"), "--out", str(out),
               "--fps", "8", "--size", "320x240", "--quiet"], out.parent, check=True)  # fmt: skip
    return out


@pytest.fixture(scope="module")
def smollm2() -> Iterator[LocalServer]:
    with LocalServer(gguf_path("local:smollm2")) as server:
        yield server


def _video2bt(
    args: list[str], home: Path, *, check: bool = False, timeout: float = 1500
) -> subprocess.CompletedProcess:
    env = os.environ | {
        "VIDEO2BT_HOME": str(home),
        "VIDEO2BT_DB": str(home / "video2bt.duckdb"),  # whatever an earlier test left in the environment
        "PYTHONPATH": str(Path(__file__).resolve().parents[2]),
    }
    env.pop("OPENAI_API_KEY", None)
    done = subprocess.run(VIDEO2BT + args, env=env, capture_output=True, text=True, timeout=timeout, cwd=home)
    if check:
        assert done.returncode == 0, done.stderr[-2000:]
    return done


def _interpret_pipeline(folder: Path, backend: str, api_base: str) -> Path:
    """The default pipeline with a model interpreting at ``api_base`` (set in the spec, not on the command
    line) and synthesis offline."""
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    for stage in spec["stages"]:
        if stage["name"] == "interpret":
            stage["backend"], stage["api_base"] = backend, api_base
    path = folder / f"interpret-{len(list(folder.glob('*.yaml')))}.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def _one_line_outcome(done: subprocess.CompletedProcess) -> None:
    """A plan, or exactly one error line at the end; no traceback either way."""
    assert "Traceback" not in done.stderr, done.stderr[-3000:]
    last = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""
    if done.returncode == 0:
        assert "checks: SVR 100%  LCR 100%  (ok)" in done.stdout
    else:
        assert last.startswith("video2bt: error: ") and done.stderr.count("video2bt: error:") == 1, last


def _stored(home: Path, stage: str, name: str) -> str:
    """The JSON of artifact ``stage/name`` of the latest run in ``home``'s store."""
    from storage import Store

    with Store(home / "video2bt.duckdb", read_only=True) as store:
        latest = max(store.runs(), key=lambda r: r.started)
        return str(store.artifact(latest.id, stage, name).payload)


def _one_subtree_answer(folder: Path) -> Path:
    """The default pipeline, giving a model one answer per subtree (a 135 M model on 2 cores writes a subtree
    in tens of seconds; three tries of each would make this test take many minutes)."""
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    for stage in spec["stages"]:
        if stage["name"] == "synthesize":
            stage["attempts"] = 1
    path = folder / "one-subtree-answer.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


PAUSE = re.compile(r"video2bt: review: (\S+)(?: \([^)]*\))? waits for you: open \S*/runs/flow-run/([0-9a-f-]{36})")
"""The pause line of a review in the UI: its stage and its flow run."""


def _review_page(api: str, stage: str) -> str:
    """The markdown the UI shows for the latest review of ``stage`` (its artifact on the Prefect server)."""
    found = httpx.post(
        f"{api}/artifacts/filter",
        json={"artifacts": {"key": {"any_": [review_artifact_key(stage)]}}, "sort": "CREATED_DESC", "limit": 1},
        timeout=30,
    ).json()
    assert found, f"no review page for {stage!r}"
    return str(found[0]["data"])


def _plan_with_reviews(args: list[str], home: Path, api: str) -> tuple[int, str, list[tuple[str, str, str]]]:
    """Run ``video2bt`` with its reviews in the UI of the server at ``api``; approve each review as a person
    would after reading its page. Returns (exit code, stderr, [(stage, page, stderr before it)])."""
    env = os.environ | {
        "VIDEO2BT_HOME": str(home),
        "VIDEO2BT_DB": str(home / "video2bt.duckdb"),
        "PYTHONPATH": str(Path(__file__).resolve().parents[2]),
        "PREFECT_API_URL": api,
        "VIDEO2BT_REVIEW_POLL_S": "1",
    }
    env.pop("OPENAI_API_KEY", None)
    out = (home / "reviewed.out").open("w")
    proc = subprocess.Popen(VIDEO2BT + args, env=env, stdout=out, stderr=subprocess.PIPE, text=True, cwd=home)
    assert proc.stderr is not None
    said: list[str] = []
    reviews: list[tuple[str, str, str]] = []
    try:
        for line in proc.stderr:
            said.append(line)
            paused = PAUSE.search(line)
            if paused:
                stage, run_id = paused.groups()
                reviews.append((stage, _review_page(api, stage), "".join(said)))
                resume(api, run_id)
        code = proc.wait(timeout=1500)
    finally:
        if proc.poll() is None:
            proc.kill()
        out.close()
    return code, "".join(said), reviews


def test_smollm2_plans_a_shared_narration_and_each_review_shows_what_was_refused(
    narrated: Path, home: Path, tmp_path: Path, real_server: str
) -> None:
    pipeline = _one_subtree_answer(tmp_path)
    args = ["plan", str(narrated), "--model", "local:smollm2", "--pipeline", str(pipeline), "--review", "ui"]
    code, stderr, reviews = _plan_with_reviews(args, home, real_server)
    _one_line_outcome(subprocess.CompletedProcess(args, code, (home / "reviewed.out").read_text(), stderr))
    speed = re.search(
        r"video2bt: model: openai/SmolLM2\S* at (http://127\.0\.0\.1:(\d+)/v1) \(([\d.]+) tokens/s", stderr
    )
    assert speed, stderr[:2000]
    assert float(speed.group(3)) > 0
    with socket.socket() as s, pytest.raises(OSError):
        s.connect(("127.0.0.1", int(speed.group(2))))  # the run's server stopped with the run
    assert reviews, stderr[-2000:]  # the model's plan went to a person before it became the run's result
    for stage, page, before in reviews:
        # what the model got wrong in this stage is on the page the person reads, one row per refused answer
        refused = [
            line for line in before.splitlines() if line.startswith(f"video2bt: {stage}: a model answer was refused")
        ]
        # the stage column names the subtree a synthesize answer was for ("synthesize b0")
        row = re.compile(rf"\| {stage}(?: b\d+)? \| ")
        rows = [line for line in page.splitlines() if row.match(line)]
        assert len(rows) == len(refused), (stage, refused, page[-3000:])
        if refused:
            assert f"## Model answers refused: {len(refused)}" in page
            assert all(row.split(" | ")[2].strip() for row in rows)  # each row says what was wrong
    announced = stderr.count("a model answer was refused")
    if code == 0:
        plan = BTPlan.model_validate_json(_stored(home, "synthesize", "bt_plan"))
        assert plan.task.source.startswith("local:smollm2")
        on_record = len(plan.task.rejected) + len(plan.rejected)
        assert on_record == announced  # each refused answer was announced and is stored with the plan
        for r in (*plan.task.rejected, *plan.rejected):
            assert r.problems and r.outcome in ("retried", "drafted", "replaced")
        assert all(r.attempt == 1 and r.outcome == "replaced" for r in plan.rejected)  # one answer per subtree
    else:
        assert code == 8  # no valid plan, said in one line


def test_a_server_refusing_json_schema_is_asked_for_json_object(
    narrated: Path, home: Path, smollm2: LocalServer, stub: type, tmp_path: Path
) -> None:
    proxy = stub(upstream=smollm2.api_base, refuse_json_schema=True)
    pipeline = _interpret_pipeline(tmp_path, smollm2.litellm_model, proxy.api_base)
    done = _video2bt(["plan", str(narrated), "--pipeline", str(pipeline), "--review", "auto"], home)
    _one_line_outcome(done)
    formats = [(r.get("response_format") or {}).get("type") for r in proxy.requests]
    assert proxy.refused and formats.count("json_schema") == len(proxy.refused)
    fallback = [r for r in proxy.requests if (r.get("response_format") or {}).get("type") == "json_object"]
    assert fallback and all("schema" in r["response_format"] for r in fallback)  # the schema goes along
    if done.returncode == 0:
        task = TaskPlan.model_validate_json(_stored(home, "interpret", "task_plan"))
        assert task.source == smollm2.litellm_model


def test_a_server_that_turns_slow_times_out_is_retried_and_fails_in_one_line(
    narrated: Path, home: Path, stub: type, tmp_path: Path
) -> None:
    slow = stub(slow_after=1, slow_s=120)  # the speed probe is answered at once, every later call hangs
    pipeline = _interpret_pipeline(tmp_path, "openai/stub-slow", slow.api_base)
    start = time.monotonic()
    done = _video2bt(["plan", str(narrated), "--pipeline", str(pipeline), "--review", "auto"], home, timeout=600)
    took = time.monotonic() - start
    _one_line_outcome(done)
    assert done.returncode == 19, done.stderr[-1000:]
    last = done.stderr.strip().splitlines()[-1]
    assert re.search(r"openai/stub-slow: \w*Timeout\w* after 5 attempts", last), last
    assert len(slow.requests) == 1 + 5  # the probe, then the first attempt and its 4 retries
    assert took < 300  # five 10 s timeouts and their backoff, plus the cached stages: not minutes of hanging
