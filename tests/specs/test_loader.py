"""The one spec loader: shipped specs load; each kind of bad spec is one readable error with file, line, field."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from specs import SPECS_ROOT, SpecError, check_files, load_assembly, load_domain, load_scene, shipped_files


def test_every_shipped_spec_loads() -> None:
    files = shipped_files()
    kinds = {p.parent.name for p in files}
    assert {"domains", "scenes", "assemblies", "pipelines", "disturbances"} <= kinds
    assert check_files(files) == [str(p) for p in files]


def test_domain_has_the_papers_table_one_names() -> None:
    d = load_domain()
    assert set(d.names("unary")) == {"is_empty", "pose_is_known"}
    assert set(d.names("constraint")) == {"can_manipulate", "can_insert_to", "can_engage_with", "can_place_on"}
    assert set(d.names("relation")) == {"is_inserted_to", "is_engaged_with", "is_placed_on", "hold"}
    assert {a.name for a in d.actions} == {
        "change_tool",
        "pick_up",
        "put_down",
        "insert",
        "engage",
        "place",
        "retrieve_pose",
    }
    assert {s.name: s.relation for s in d.skills} == {
        "insert": "is_inserted_to",
        "engage": "is_engaged_with",
        "place": "is_placed_on",
    }


def test_scene_has_the_contract_ids() -> None:
    scene = load_scene()
    assert scene.ids("part") == ("gear1", "compound_gear", "gear2", "gear3", "cover_plate")
    assert set(scene.ids("fixed")) == {"base_plate", "shaft1", "shaft2", "shaft3"}
    assert len(scene.ids("tool")) >= 2
    for part in scene.ids("part"):
        assert set(scene.object(part).aliases) == {"en", "de", "zh"}


@pytest.fixture()
def spec_tree(tmp_path: Path) -> Path:
    """A writable copy of the shipped specs."""
    root = tmp_path / "specs"
    shutil.copytree(SPECS_ROOT, root, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    return root


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, 1))


def _line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


def test_unknown_predicate_in_a_precondition(spec_tree: Path) -> None:
    domain = spec_tree / "domains" / "gearset.yaml"
    _edit(domain, '"hold(tool, part)"]\n    add: ["is_inserted_to', '"holds(tool, part)"]\n    add: ["is_inserted_to')
    with pytest.raises(SpecError) as err:
        check_files([domain])
    e = err.value
    assert e.path == str(domain) and e.field.startswith("actions[") and "preconditions" in e.field
    assert e.line == _line_of(domain, '"holds(tool, part)"')
    assert "'holds'" in str(e) and "is_inserted_to" in str(e)  # names the bad value and the valid ones


def test_skill_whose_relation_no_action_achieves(spec_tree: Path) -> None:
    domain = spec_tree / "domains" / "gearset.yaml"
    _edit(domain, 'add: ["is_placed_on(part, target)", "is_empty(tool)"]', 'add: ["is_empty(tool)"]')
    with pytest.raises(SpecError, match="no action achieves 'is_placed_on'") as err:
        check_files([domain])
    assert err.value.field == "skills[2].relation"
    assert err.value.line == _line_of(domain, "relation: is_placed_on")


def test_alias_shared_by_two_objects(spec_tree: Path) -> None:
    scene = spec_tree / "scenes" / "gearset.yaml"
    _edit(scene, "en: [small gear, little gear,", "en: [small gear, Big  Gear,")
    with pytest.raises(SpecError, match="alias 'Big  Gear' \\(en\\) names both 'gear1' and 'gear3'") as err:
        check_files([scene])
    assert err.value.line == _line_of(scene, "Big  Gear")


def test_schema_error_names_field_line_and_valid_values(spec_tree: Path) -> None:
    scene = spec_tree / "scenes" / "gearset.yaml"
    _edit(scene, "  - id: gear3\n    kind: part", "  - id: gear3\n    kind: widget")
    with pytest.raises(SpecError) as err:
        check_files([scene])
    index = [o["id"] for o in yaml.safe_load(scene.read_text())["objects"]].index("gear3")
    assert err.value.field == f"objects[{index}].kind"
    assert err.value.line == _line_of(scene, "kind: widget")
    assert "'part'" in str(err.value) and "'tool'" in str(err.value)


def test_unknown_field_lists_the_valid_fields(spec_tree: Path) -> None:
    pipeline = spec_tree / "pipelines" / "default.yaml"
    _edit(pipeline, "review_timeout_s: 3600", "review_timeout_s: 3600\nreviwe: ui")
    with pytest.raises(SpecError, match=r"valid fields here: .*'review_timeout_s'") as err:
        check_files([pipeline])
    assert err.value.line == _line_of(pipeline, "reviwe")


def test_assembly_with_a_part_of_the_wrong_kind(spec_tree: Path) -> None:
    assembly = spec_tree / "assemblies" / "gearset_1.yaml"
    _edit(assembly, "part: gear1", "part: shaft2")
    with pytest.raises(SpecError, match="'shaft2' is a fixed") as err:
        check_files([assembly])
    assert err.value.field == "steps[0].part"


def test_broken_yaml_reports_its_line(tmp_path: Path) -> None:
    bad = tmp_path / "scenes" / "broken.yaml"
    bad.parent.mkdir()
    bad.write_text("name: x\nobjects: [\n  - a\n")
    with pytest.raises(SpecError, match="not valid YAML") as err:
        check_files([bad])
    assert err.value.line is not None


def test_cli_exit_code_and_one_line_message(spec_tree: Path) -> None:
    domain = spec_tree / "domains" / "gearset.yaml"
    data = yaml.safe_load(domain.read_text())
    assert data["name"] == "gearset"
    _edit(domain, "category: unary, params: [{name: tool", "category: unary, params: [{name: Tool")
    proc = subprocess.run(
        [sys.executable, "-m", "cli.main", "specs", "check", str(domain)], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == SpecError.exit_code
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert f"{domain}:{_line_of(domain, 'name: Tool')}" in proc.stderr
    ok = subprocess.run(
        [sys.executable, "-m", "cli.main", "specs", "check"], capture_output=True, text=True, timeout=60
    )
    assert ok.returncode == 0 and "gearset.yaml" in ok.stdout


def test_a_pipeline_names_its_scene_file_from_its_own_folder(tmp_path: Path, monkeypatch) -> None:
    """A relative ``scene: my_scene.yaml`` means the file beside the pipeline, whatever the current folder."""
    from specs import load_pipeline
    from specs.loader import SPECS_ROOT

    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "my_scene.yaml").write_text((SPECS_ROOT / "scenes" / "gearset.yaml").read_text())
    (specs / "p.yaml").write_text(
        "name: p\nscene: my_scene.yaml\nstages:\n"
        + "".join(f"  - {{name: {stage}}}\n" for stage in ("interpret", "synthesize", "execute"))
        + "  - {name: match, backend: learned}\n"
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    pipeline = load_pipeline(specs / "p.yaml")
    assert Path(pipeline.scene) == specs / "my_scene.yaml"
    assert pipeline.domain == "gearset"  # a shipped name stays a name


# --- where a spec name resolves: beside the file that names it, user specs folders, the installed specs ---


def _user_specs(root: Path, scene: str = "myscene") -> Path:
    """A user specs folder: a copy of the gearset scene named ``scene`` and a one-step assembly on it."""
    (root / "scenes").mkdir(parents=True)
    (root / "assemblies").mkdir()
    text = (SPECS_ROOT / "scenes" / "gearset.yaml").read_text().replace("name: gearset\n", f"name: {scene}\n", 1)
    (root / "scenes" / f"{scene}.yaml").write_text(text)
    (root / "assemblies" / "mine_1.yaml").write_text(
        f"name: mine_1\nscene: {scene}\nsteps:\n  - {{skill: insert, part: gear1, target: shaft1}}\n"
    )
    return root


def test_a_user_specs_folder_from_the_environment_is_read_at_each_call(tmp_path: Path, monkeypatch) -> None:
    user = _user_specs(tmp_path / "mine")
    monkeypatch.delenv("VIDEO2BT_SPECS", raising=False)
    with pytest.raises(SpecError, match="no scene spec named 'myscene'"):
        load_scene("myscene")
    monkeypatch.setenv("VIDEO2BT_SPECS", str(user))  # no reload, no cache: the next call sees it
    assert load_scene("myscene").name == "myscene"
    assert load_assembly("mine_1").scene == "myscene"  # found by name in the user folder: stays a portable name
    monkeypatch.delenv("VIDEO2BT_SPECS")
    with pytest.raises(SpecError):
        load_scene("myscene")


def test_an_explicit_search_path_needs_no_environment(tmp_path: Path, monkeypatch) -> None:
    from specs.loader import resolve, search_path

    user = _user_specs(tmp_path / "mine")
    monkeypatch.delenv("VIDEO2BT_SPECS", raising=False)
    assert resolve("scenes", "myscene", search=[user]) == user.resolve() / "scenes" / "myscene.yaml"
    assert search_path([user]) == (user.resolve(), SPECS_ROOT)


def test_a_user_folder_is_searched_before_the_installed_specs(tmp_path: Path, monkeypatch) -> None:
    user = tmp_path / "mine"
    (user / "scenes").mkdir(parents=True)
    text = (SPECS_ROOT / "scenes" / "gearset.yaml").read_text()
    (user / "scenes" / "gearset.yaml").write_text(text.replace("en: [small gear, little gear,", "en: [tiny gear,", 1))
    monkeypatch.setenv("VIDEO2BT_SPECS", str(user))
    assert load_scene("gearset").object("gear3").aliases["en"][0] == "tiny gear"


def test_a_spec_names_its_references_from_beside_itself(tmp_path: Path, monkeypatch) -> None:
    """An assembly file in a specs folder finds its scene in that folder, with no search path set; the loaded
    assembly names the scene by a path any later reader finds."""
    user = _user_specs(tmp_path / "mine")
    monkeypatch.delenv("VIDEO2BT_SPECS", raising=False)
    monkeypatch.chdir(tmp_path)
    assembly = load_assembly(user / "assemblies" / "mine_1.yaml")
    assert Path(assembly.scene) == (user / "scenes" / "myscene.yaml").resolve()
    assert load_scene(assembly.scene).name == "myscene"


def test_an_unknown_name_lists_every_folder_searched_and_its_names(tmp_path: Path, monkeypatch) -> None:
    user = _user_specs(tmp_path / "mine")
    monkeypatch.setenv("VIDEO2BT_SPECS", str(user))
    with pytest.raises(SpecError) as err:
        load_scene("nope")
    message = str(err.value)
    assert f"{user.resolve() / 'scenes'}: ['myscene']" in message
    shipped = sorted(p.stem for p in (SPECS_ROOT / "scenes").glob("*.yaml"))
    assert "gearset" in shipped and f"{SPECS_ROOT / 'scenes'}: {shipped}" in message


def test_defaults_come_from_the_default_pipeline_found_like_any_spec(tmp_path: Path, monkeypatch) -> None:
    """No scene name in Python: a user folder's own ``pipelines/default.yaml`` makes its scene the default."""
    from execution.study import assemblies_for

    user = _user_specs(tmp_path / "mine")
    monkeypatch.setenv("VIDEO2BT_SPECS", "")
    assert load_scene().name == "gearset" and assemblies_for() == {1: "gearset_1", 3: "gearset_3", 5: "gearset_5"}
    (user / "pipelines").mkdir()
    default = (SPECS_ROOT / "pipelines" / "default.yaml").read_text()
    (user / "pipelines" / "default.yaml").write_text(default.replace("scene: gearset", "scene: myscene"))
    monkeypatch.setenv("VIDEO2BT_SPECS", str(user))
    assert load_scene().name == "myscene"
    assert assemblies_for() == {1: "mine_1"}  # the study's assemblies: those on the pipeline's scene


def test_a_reference_that_resolves_nowhere_is_reported_at_its_line(tmp_path: Path, monkeypatch) -> None:
    user = _user_specs(tmp_path / "mine")
    monkeypatch.delenv("VIDEO2BT_SPECS", raising=False)
    assembly = user / "assemblies" / "mine_1.yaml"
    _edit(assembly, "scene: myscene", "scene: nosuch")
    with pytest.raises(SpecError) as err:
        check_files([assembly])
    assert err.value.path == str(assembly) and err.value.line == 2 and err.value.field == "scene"
    assert f"{user.resolve() / 'scenes'}: ['myscene']" in str(err.value)  # beside the assembly, searched first


def test_a_file_reference_is_absolute_even_from_its_own_folder(tmp_path: Path, monkeypatch) -> None:
    """Read from the pipeline's folder, ``scene: my_scene.yaml`` still becomes an absolute path (a rerun from
    elsewhere reads the same file)."""
    from specs import load_pipeline

    (tmp_path / "my_scene.yaml").write_text((SPECS_ROOT / "scenes" / "gearset.yaml").read_text())
    default = (SPECS_ROOT / "pipelines" / "default.yaml").read_text()
    (tmp_path / "p.yaml").write_text(default.replace("scene: gearset", "scene: my_scene.yaml"))
    monkeypatch.chdir(tmp_path)
    assert load_pipeline("p.yaml").scene == str((tmp_path / "my_scene.yaml").resolve())


def test_a_word_naming_two_kinds_of_thing(spec_tree: Path) -> None:
    scene = spec_tree / "scenes" / "gearset.yaml"
    _edit(scene, "      en: [plate, plates, panel,", "      en: [plate, cog, panel,")
    with pytest.raises(SpecError, match="'cog' \\(en\\) names two kinds, 'gear' and 'plate'") as err:
        check_files([scene])
    assert err.value.field == "words.nouns.plate.en[1]"


def test_a_verb_asking_for_two_skills(spec_tree: Path) -> None:
    domain = spec_tree / "domains" / "gearset.yaml"
    _edit(domain, "      en: [place, lay, laid,", "      en: [place, mesh, laid,")
    with pytest.raises(SpecError, match="verb 'mesh' \\(en\\) asks for two skills, 'engage' and 'place'") as err:
        check_files([domain])
    assert err.value.line == _line_of(domain, "en: [place, mesh, laid,")


def test_specs_are_read_with_libyaml_and_it_reads_them_as_the_python_loader_does() -> None:
    """The C safe loader (a plan reads its specs a dozen times; it is ~10× faster) gives every shipped spec the
    same values and the same node lines (which error messages point at) as PyYAML's Python one."""
    import yaml

    from specs import loader

    if yaml.__with_libyaml__:
        assert loader.YAML_LOADER is yaml.CSafeLoader

    def lines(node: yaml.Node) -> list[tuple[int, int]]:
        out = [(node.start_mark.line, node.end_mark.line)]
        children = node.value if isinstance(node.value, list) else []
        for child in children:
            for part in child if isinstance(child, tuple) else (child,):
                out += lines(part)
        return out

    for path in loader.folder_files(loader.SPECS_ROOT):
        text = path.read_text(encoding="utf-8")
        assert yaml.load(text, Loader=loader.YAML_LOADER) == yaml.safe_load(text), path
        assert lines(yaml.compose(text, Loader=loader.YAML_LOADER)) == lines(yaml.compose(text, Loader=yaml.SafeLoader))
