"""Stage caches key on the contents of the specs, prompts and sidecars a stage reads, not on their names."""

from __future__ import annotations

import shutil
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from prefect import flow

from specs import SPECS_ROOT
from tasks.conventions import stage_task
from tasks.spec_contents import Model, PlanSpecs, Prompts, Shipped, Sidecar, SpecArg, SpecContents

TOOL_ALIAS = ("[wide gripper, large gripper]", "[wide gripper, large gripper, broad gripper]")
PART_ALIAS = ("[small gear, little gear,", "[small gear, little gear, wee gear,")


def _copy_specs(root: Path, *names: str) -> Path:
    """Copies of shipped specs (``scenes/gearset.yaml`` …) under ``root``, in folders named like the shipped ones."""
    for name in names:
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(SPECS_ROOT / name, root / name)
    return root


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{old!r} not once in {path}"
    path.write_text(text.replace(old, new), encoding="utf-8")


def _key(policy: SpecContents, **inputs: object) -> str | None:
    return policy.compute_key(None, inputs, {})


def _sources(task: Any) -> tuple[object, ...]:
    """The sources a stage task's cache policy reads (a compound policy: Prefect's parts + ours)."""
    return next(p for p in task.cache_policy.policies if isinstance(p, SpecContents)).sources


def test_a_scene_edit_changes_the_key_and_so_does_its_domain_beside_it(tmp_path: Path) -> None:
    root = _copy_specs(tmp_path, "scenes/gearset.yaml")
    scene = str(root / "scenes/gearset.yaml")
    policy = SpecContents(sources=(SpecArg("scene", "scenes"),))
    before = _key(policy, scene=scene)
    assert before == _key(policy, scene=scene)
    assert _key(policy, scene="gearset") == before  # same bytes, same key: the name is not what counts
    _edit(root / "scenes/gearset.yaml", *TOOL_ALIAS)
    edited = _key(policy, scene=scene)
    assert edited != before
    # the loader checks a scene against the domain beside it when there is one: that file counts too
    _copy_specs(root, "domains/gearset.yaml")
    assert _key(policy, scene=scene) == edited  # an identical copy
    _edit(root / "domains/gearset.yaml", "name: gearset", "name: gearset  # edited")
    assert _key(policy, scene=scene) != edited


def test_transcription_keys_on_the_vocabulary_only() -> None:
    import tasks.transcribe

    assert _sources(tasks.transcribe.transcribe_stage) == (
        SpecArg("scene", "scenes", view=tasks.transcribe.scene_vocabulary),
    )


def test_the_vocabulary_view_ignores_a_tools_alias_and_sees_a_parts(tmp_path: Path) -> None:
    from tasks.transcribe import scene_vocabulary

    root = _copy_specs(tmp_path, "scenes/gearset.yaml")
    scene = str(root / "scenes/gearset.yaml")
    policy = SpecContents(sources=(SpecArg("scene", "scenes", view=scene_vocabulary),))
    before = _key(policy, scene=scene)
    _edit(root / "scenes/gearset.yaml", *TOOL_ALIAS)  # whisper is not primed with tool names
    assert _key(policy, scene=scene) == before
    _edit(root / "scenes/gearset.yaml", *PART_ALIAS)
    assert _key(policy, scene=scene) != before


def test_a_pipeline_keys_on_itself_and_the_specs_it_names(tmp_path: Path) -> None:
    root = _copy_specs(tmp_path, "pipelines/default.yaml", "scenes/gearset.yaml")
    pipeline = root / "pipelines/default.yaml"
    _edit(pipeline, "scene: gearset", f"scene: {root / 'scenes/gearset.yaml'}")
    policy = SpecContents(sources=(SpecArg("pipeline", "pipelines"),))
    lines = policy.digests({"pipeline": str(pipeline)})
    # the scene's own domain is the shipped one again: each file counts once
    assert [line.split(":")[0] for line in lines] == ["pipelines", "domains", "scenes"]
    before = _key(policy, pipeline=str(pipeline))
    _edit(root / "scenes/gearset.yaml", *TOOL_ALIAS)
    assert _key(policy, pipeline=str(pipeline)) != before


def test_a_pipelines_relative_scene_file_is_keyed_from_the_pipelines_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The key reads the file the loader reads: ``scene: my_scene.yaml`` beside the pipeline, from any folder."""
    folder = tmp_path / "mine"
    folder.mkdir()
    scene = folder / "my_scene.yaml"
    shutil.copy(SPECS_ROOT / "scenes/gearset.yaml", scene)
    pipeline = folder / "p.yaml"
    pipeline.write_text(
        (SPECS_ROOT / "pipelines/default.yaml").read_text().replace("scene: gearset", "scene: my_scene.yaml")
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    policy = SpecContents(sources=(SpecArg("pipeline", "pipelines"),))
    assert not any("unresolved" in line for line in policy.digests({"pipeline": str(pipeline)}))
    before = _key(policy, pipeline=str(pipeline))
    _edit(scene, *TOOL_ALIAS)
    assert _key(policy, pipeline=str(pipeline)) != before


def test_disturbances_shipped_specs_and_a_plans_specs(tmp_path: Path) -> None:
    root = _copy_specs(tmp_path, "disturbances/III.yaml")
    policy = SpecContents(sources=(SpecArg("disturbance", "disturbances"),))
    assert _key(policy, disturbance="none") == _key(policy, disturbance="none")  # no file, and stable
    before = _key(policy, disturbance=str(root / "disturbances/III.yaml"))
    assert before == _key(policy, disturbance="III")
    _edit(root / "disturbances/III.yaml", "type: III", "type: III  # edited")
    assert _key(policy, disturbance=str(root / "disturbances/III.yaml")) != before

    plan = SimpleNamespace(domain="gearset", scene="gearset")
    by_plan = SpecContents(sources=(PlanSpecs("plan"),)).digests({"plan": plan})
    shipped = SpecContents(sources=(Shipped("domains"), Shipped("scenes"))).digests({})
    assert by_plan == shipped and [line.split(":")[0] for line in by_plan] == ["domains", "scenes", "domains"]


def test_prompts_count_only_when_a_model_is_asked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from specs import loader

    shutil.copytree(SPECS_ROOT / "prompts", tmp_path / "prompts")
    monkeypatch.setattr(loader, "SPECS_ROOT", tmp_path)
    policy = SpecContents(sources=(Prompts("backend"),))
    assert _key(policy, backend="offline") is None
    before = _key(policy, backend="openai/gpt-4o")
    _edit(tmp_path / "prompts/interpret_system.j2", "You turn", "You, a planner, turn")
    assert _key(policy, backend="offline") is None
    assert _key(policy, backend="openai/gpt-4o") != before
    match = SpecContents(sources=(Prompts("matcher", offline=("learned", "descriptor", "manual")),))
    assert _key(match, matcher="descriptor") is None and _key(match, matcher="vlm") is not None


def test_the_keyframe_sidecar_beside_the_video(tmp_path: Path) -> None:
    from tasks.keyframes import keyframe_sidecar

    video = tmp_path / "clip.mp4"
    video.write_bytes(b"not a video: only its neighbour matters here")
    policy = SpecContents(sources=(Sidecar("video", keyframe_sidecar),))
    none = _key(policy, video=str(video))
    (tmp_path / "clip.keyframes.yaml").write_text("keyframes: [1.0, 2.0]\n")
    first = _key(policy, video=str(video))
    (tmp_path / "clip.keyframes.yaml").write_text("keyframes: [1.0, 2.5]\n")
    second = _key(policy, video=str(video))
    assert len({none, first, second}) == 3
    (tmp_path / "clip.keyframes.yaml").unlink()
    assert _key(policy, video=str(video)) == none


def test_spec_parameters_need_no_declaration() -> None:
    from tasks.execute import execute_stage
    from tasks.interpret import interpret_stage

    assert _sources(interpret_stage) == (
        SpecArg("domain", "domains"),
        SpecArg("scene", "scenes"),
        Prompts("backend"),
        Model("backend"),
    )
    assert _sources(execute_stage) == (SpecArg("disturbance", "disturbances"), PlanSpecs("plan"))


@stage_task("scene-objects")
def _scene_objects(scene: str) -> int:
    from specs import load_scene

    return len(load_scene(scene).objects)


@flow(name="scene-objects-twice")
def _count(scene: str) -> str:
    return _scene_objects(scene, return_state=True).name or ""


@pytest.mark.usefixtures("prefect_server")
def test_a_real_stage_reruns_after_its_scene_file_changes_and_only_then(tmp_path: Path) -> None:
    root = _copy_specs(tmp_path, "scenes/gearset.yaml")
    scene = str(root / "scenes/gearset.yaml")
    assert _count(scene) == "Completed"
    assert _count(scene) == "Cached"
    _edit(root / "scenes/gearset.yaml", *TOOL_ALIAS)
    assert _count(scene) == "Completed"
    assert _count(scene) == "Cached"


def test_a_local_model_keys_the_cache_by_its_contents_not_its_path(tmp_path: Path) -> None:
    from prefect.cache_policies import Inputs

    from tasks.interpret import interpret_stage, refine_stage
    from tasks.synthesize import synthesize_stage

    here, moved, other = tmp_path / "a.gguf", tmp_path / "elsewhere" / "b.gguf", tmp_path / "c.gguf"
    moved.parent.mkdir()
    here.write_bytes(b"GGUF" + bytes(range(256)) * 4)
    moved.write_bytes(here.read_bytes())  # the same model on another host, or moved
    other.write_bytes(b"GGUF" + bytes(reversed(range(256))) * 4)
    policy = SpecContents(sources=(Model("backend"),))
    assert _key(policy, backend=f"local:{here}") == _key(policy, backend=f"local:{moved}")
    assert _key(policy, backend=f"local:{here}") != _key(policy, backend=f"local:{other}")
    here.write_bytes(b"GGUF" + b"retrained" * 100)  # the file replaced under the same path
    assert _key(policy, backend=f"local:{here}") != _key(policy, backend=f"local:{moved}")
    assert policy.digests({"backend": "openai/gpt-4o"}) == ["model:openai/gpt-4o"]  # a remote model: its name
    for stage in (interpret_stage, refine_stage, synthesize_stage):
        assert Model("backend") in _sources(stage)
        inputs = next(p for p in stage.cache_policy.policies if isinstance(p, Inputs))
        assert "backend" in inputs.exclude  # the path itself keys nothing
