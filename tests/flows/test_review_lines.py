"""flows.review without a flow run: the line a paused review prints, the run's UI address, and the policies that
need no person (``auto``, ``none``) or are unknown. The slow UI tests see these lines only inside a real pause."""

from __future__ import annotations

from datetime import UTC, datetime
from types import SimpleNamespace

import pytest
from prefect.settings import PREFECT_UI_URL, temporary_settings

from flows.review import REVIEW_POLICIES, _log_to_run, flow_run_url, pause_line, request_review, suspends
from flows.summaries import UI_PAGES
from schemas.errors import Video2BTError

UI = "http://127.0.0.1:4200"


def test_the_run_page_is_under_the_ui_address_without_a_doubled_slash() -> None:
    with temporary_settings({PREFECT_UI_URL: UI + "/"}):
        assert flow_run_url("abc-123") == f"{UI}{UI_PAGES}/runs/flow-run/abc-123"
        assert flow_run_url("") is None  # no run id, no page
    with temporary_settings({PREFECT_UI_URL: ""}):
        assert flow_run_url("abc-123") is None  # no UI serves the run


def test_the_pause_line_says_where_to_go_and_for_how_long() -> None:
    with temporary_settings({PREFECT_UI_URL: UI}):
        line = pause_line("synthesize", "abc-123", 3599.6, "round 2 of 3")
    url = f"{UI}{UI_PAGES}/runs/flow-run/abc-123"
    assert line == (
        f"video2bt: review: synthesize (round 2 of 3) waits for you: open {url} and press Resume (new UI: in the "
        "run's ⋮ menu), then tick approved or write feedback (within 3600 s)"
    )
    with temporary_settings({PREFECT_UI_URL: UI}):
        freed = pause_line("match", "abc-123", 60, frees_worker=True)
    assert freed.startswith("video2bt: review: match waits for you: open ")
    assert freed.endswith("(within 60 s; the run frees its worker meanwhile, any worker goes on with it)")


def test_without_a_ui_the_pause_line_says_how_to_get_one() -> None:
    with temporary_settings({PREFECT_UI_URL: ""}):
        line = pause_line("plan", "", 10)
        named = pause_line("plan", "run-9", 10)
    assert line == (
        "video2bt: review: plan waits for you: flow run ? runs on Prefect's private server, which has no UI: start "
        "one with `video2bt server` and set PREFECT_API_URL as it says, then run again (within 10 s)"
    )
    assert "flow run run-9 runs on Prefect's private server" in named


@pytest.mark.parametrize("policy", ["auto", "none"])
def test_policies_without_a_person_approve_at_once(policy: str) -> None:
    before = datetime.now(UTC)
    review = request_review("synthesize", "# tree", policy)  # type: ignore[arg-type]
    assert review.stage == "synthesize" and review.approved and review.reviewer == "auto"
    assert review.feedback == "" and before <= review.time <= datetime.now(UTC)


def test_an_unknown_policy_is_refused_with_the_valid_ones() -> None:
    with pytest.raises(Video2BTError, match=r"^unknown review policy 'later'; valid: \['auto', 'ui', 'none'\]$"):
        request_review("synthesize", "# tree", "later")  # type: ignore[arg-type]
    assert REVIEW_POLICIES == ("auto", "ui", "none")


def test_outside_a_flow_run_a_review_pauses_rather_than_suspends() -> None:
    assert suspends() is False


def _in_run(monkeypatch: pytest.MonkeyPatch, deployment_id: str | None, parent_task_run_id: str | None) -> None:
    """FlowRunContext.get() as inside a flow run with these ids (a real one needs a deployment and a worker)."""
    from prefect.context import FlowRunContext

    run = SimpleNamespace(deployment_id=deployment_id, parent_task_run_id=parent_task_run_id)
    monkeypatch.setattr(FlowRunContext, "get", classmethod(lambda cls: SimpleNamespace(flow_run=run)))


def test_a_deployment_run_that_is_no_subflow_suspends(monkeypatch: pytest.MonkeyPatch) -> None:
    _in_run(monkeypatch, "deployment-1", None)
    assert suspends() is True


@pytest.mark.parametrize(("deployment", "parent"), [(None, None), ("deployment-1", "task-run-7")])
def test_a_local_run_or_a_subflow_pauses(
    monkeypatch: pytest.MonkeyPatch, deployment: str | None, parent: str | None
) -> None:
    _in_run(monkeypatch, deployment, parent)
    assert suspends() is False


def test_the_pause_line_goes_to_the_runs_log_as_a_warning(monkeypatch: pytest.MonkeyPatch) -> None:
    import prefect.logging

    logged: list[str] = []
    monkeypatch.setattr(prefect.logging, "get_run_logger", lambda: SimpleNamespace(warning=logged.append))
    _log_to_run("video2bt: review: plan waits for you")
    assert logged == ["video2bt: review: plan waits for you"]
