"""``rerun`` after an edit re-runs exactly the stages that read what was edited; the rest come back cached.

One workspace for the module (a copy of the demonstration video, of the scene, and a pipeline naming that
scene by path); each test edits one file, reruns, and puts the file back — the keys follow the contents,
so the next test finds everything cached again.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml

from flows.pipelines import PipelineError, plan_flow
from flows.rerun import rerun
from specs import SPECS_ROOT
from storage import Store

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("prefect_server")]

TOOL_ALIAS = ("[wide gripper, large gripper]", "[wide gripper, large gripper, broad gripper]")
"""An alias whisper is not primed with (tools are not in its vocabulary), but the interpreter reads."""


@dataclass(frozen=True)
class Workspace:
    root: Path
    video: Path
    scene: Path
    pipeline: Path


@pytest.fixture(scope="module")
def ws(demo_video: Path, tmp_path_factory: pytest.TempPathFactory) -> Workspace:
    root = tmp_path_factory.mktemp("rerun-cache")
    video = root / "clip.mp4"
    shutil.copy(demo_video, video)
    scene = root / "scenes" / "gearset.yaml"
    scene.parent.mkdir()
    shutil.copy(SPECS_ROOT / "scenes" / "gearset.yaml", scene)
    spec = yaml.safe_load((SPECS_ROOT / "pipelines" / "default.yaml").read_text())
    spec["scene"] = str(scene)
    pipeline = root / "pipelines" / "quick.yaml"
    pipeline.parent.mkdir()
    pipeline.write_text(yaml.safe_dump(spec, sort_keys=False))
    return Workspace(root, video, scene, pipeline)


@contextmanager
def edited(path: Path, old: str, new: str) -> Iterator[None]:
    """``path`` with ``old`` replaced by ``new`` (exactly once) while inside; then as it was."""
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{old!r} not once in {path}"
    path.write_text(text.replace(old, new), encoding="utf-8")
    try:
        yield
    finally:
        path.write_text(text, encoding="utf-8")


@contextmanager
def pipeline_edited(ws: Workspace, change: Any) -> Iterator[None]:
    """The workspace pipeline with ``change(spec_dict)`` applied while inside."""
    text = ws.pipeline.read_text()
    spec = yaml.safe_load(text)
    change(spec)
    ws.pipeline.write_text(yaml.safe_dump(spec, sort_keys=False))
    try:
        yield
    finally:
        ws.pipeline.write_text(text)


def _stage(spec: dict[str, Any], name: str) -> dict[str, Any]:
    found: dict[str, Any] = next(s for s in spec["stages"] if s["name"] == name)
    return found


def _plan(ws: Workspace) -> dict[str, Any]:
    return plan_flow(str(ws.video), pipeline=str(ws.pipeline))


def _all_cached(result: dict[str, Any]) -> bool:
    return set(result["stages"].values()) == {"Cached"}


def test_a_scene_alias_edit_reruns_interpret_but_not_transcribe(ws: Workspace) -> None:
    first = _plan(ws)
    with edited(ws.scene, *TOOL_ALIAS):
        again = rerun(first["run_id"])
    assert again["run_id"] == first["run_id"]
    states = again["stages"]
    assert {s: states[s] for s in ("transcribe", "keyframes")} == {"transcribe": "Cached", "keyframes": "Cached"}
    # the stages that read the scene run again on the edited one
    assert {s: states[s] for s in ("evidence", "interpret", "synthesize")} == dict.fromkeys(
        ("evidence", "interpret", "synthesize"), "Completed"
    )
    assert _all_cached(rerun(first["run_id"]))  # the scene as it was: its results again, from the cache


def test_a_pipeline_option_edit_reruns_exactly_the_stages_that_read_it(ws: Workspace) -> None:
    first = _plan(ws)

    def unread(spec: dict[str, Any]) -> None:  # the review timeout and the executor's rate: no planning stage
        spec["review_timeout_s"] = 1800
        _stage(spec, "execute")["options"]["tick_hz"] = 20

    with pipeline_edited(ws, unread):
        assert _all_cached(rerun(first["run_id"]))

    def no_evidence(spec: dict[str, Any]) -> None:  # read by interpret (and decides whether evidence runs)
        _stage(spec, "interpret")["options"] = {"evidence": False}

    with pipeline_edited(ws, no_evidence):
        again = rerun(first["run_id"])
    states = again["stages"]
    assert "evidence" not in states
    assert states["interpret"] == "Completed"
    assert {s: states[s] for s in ("transcribe", "keyframes")} == {"transcribe": "Cached", "keyframes": "Cached"}
    # the same task plan comes out without the evidence: synthesize, which reads none of it, is a cache hit
    assert again["plan"] == first["plan"] and states["synthesize"] == "Cached"


def test_editing_the_keyframe_sidecar_reruns_keyframes(ws: Workspace) -> None:
    first = _plan(ws)
    sidecar = ws.video.with_suffix(".keyframes.yaml")
    try:
        for times in ([1.0, 2.0], [1.5, 3.0]):
            sidecar.write_text(yaml.safe_dump({"keyframes": times}))
            again = rerun(first["run_id"])
            assert again["stages"]["keyframes"] == "Completed" and again["stages"]["transcribe"] == "Cached"
            with Store() as store:
                frames = store.artifact(first["run_id"], "keyframes", "keyframes").json()
            assert [(f["source"], f["time_s"]) for f in frames] == [("manual", t) for t in times]
    finally:
        sidecar.unlink()
    assert _all_cached(rerun(first["run_id"]))  # no sidecar again: the automatic key frames, from the cache


def test_rerun_from_another_folder_uses_the_pipeline_it_resolved(
    ws: Workspace, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(ws.root)
    first = plan_flow(ws.video.name, pipeline="pipelines/quick.yaml")  # both relative to the workspace
    with Store() as store:
        assert store.run(first["run_id"]).inputs["pipeline"] == str(ws.pipeline.resolve())
    monkeypatch.chdir(tmp_path)
    again = rerun(first["run_id"])
    assert again["run_id"] == first["run_id"] and _all_cached(again)

    # a run recorded before pipelines were recorded absolute: a clear error, not a spec error
    with Store() as store:
        inputs = store.run(first["run_id"]).inputs | {"pipeline": "pipelines/quick.yaml"}
        old = store.start_run("plan", inputs)
        store.finish_run(old, "completed")
    with pytest.raises(PipelineError, match="recorded as the relative path"):
        rerun(old)
