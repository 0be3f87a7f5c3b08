"""``video2bt bt synthesize|check|export`` through the real entry point."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bt import from_btcpp_xml
from cli.main import main
from schemas import BTPlan
from schemas.errors import ExitCode
from specs import SPECS_ROOT


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bt") / "plan.json"
    assert main(["bt", "synthesize", "gearset_5", "--out", str(out)]) == 0
    return out


def test_synthesize_by_name_and_by_path(plan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = BTPlan.model_validate_json(plan_file.read_text())
    assert len(plan.subtrees) == 5 and plan.task.source == "offline"
    assert main(["bt", "synthesize", str(SPECS_ROOT / "assemblies" / "gearset_3.yaml")]) == 0
    assert len(BTPlan.model_validate_json(capsys.readouterr().out).subtrees) == 3


def test_check_prints_each_subtree_and_passes(plan_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bt", "check", str(plan_file)]) == 0
    out = capsys.readouterr().out
    assert "b2  engage gear2 compound_gear  SVR ok  LCR ok" in out
    assert out.strip().endswith("SVR 100%  LCR 100%  ok")
    assert main(["bt", "check", str(plan_file), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] is True and data["svr_rate"] == 1.0 and len(data["stages"]) == 5


def test_check_fails_with_diagnostics_on_a_broken_plan(
    plan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = json.loads(plan_file.read_text())
    data["subtrees"][0]["children"][1]["children"][-1]["action"] = "shove"
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(data))
    assert main(["bt", "check", str(broken)]) == 1
    out = capsys.readouterr().out
    assert "b0  insert gear1 shaft1  SVR FAIL" in out and "b0/1/2: [unknown_action] 'shove'" in out
    assert main(["bt", "check", str(broken), "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["stages"][0]["svr"][0]["path"] == "b0/1/2"


@pytest.mark.parametrize("fmt", ["btcpp", "dot", "ascii"])
def test_export_formats(plan_file: Path, tmp_path: Path, fmt: str) -> None:
    out = tmp_path / f"plan.{fmt}"
    assert main(["bt", "export", str(plan_file), "--format", fmt, "--out", str(out)]) == 0
    text = out.read_text()
    if fmt == "btcpp":
        assert from_btcpp_xml(text).subtrees == BTPlan.model_validate_json(plan_file.read_text()).subtrees
    elif fmt == "dot":
        assert text.startswith("digraph bt {") and text.count("subgraph cluster_") == 5
    else:
        assert text.startswith("# b0_insert_gear1_shaft1\n[?] insert_unit")


def test_errors_are_one_line_with_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bt", "synthesize", "gearset_99"]) == ExitCode.SPEC
    assert "gearset_5" in capsys.readouterr().err
    junk = tmp_path / "junk.json"
    junk.write_text("{not json")
    assert main(["bt", "check", str(junk)]) == ExitCode.BT
    assert capsys.readouterr().err.startswith("video2bt: error: ")
    junk.write_text('{"task": 1}')
    assert main(["bt", "export", str(junk), "--format", "ascii"]) == ExitCode.BT
    assert "is not a BT plan" in capsys.readouterr().err


def test_a_plan_nested_absurdly_deep_is_refused_before_parsing(
    plan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from schemas.bt import MAX_JSON_DEPTH, json_depth

    text = plan_file.read_text()
    assert json_depth(text) < MAX_JSON_DEPTH  # a synthesized plan is far below the bound
    leaf = '{"kind": "action", "action": "insert", "args": ["wide_gripper", "gear1", "shaft1"]}'
    n = 2000  # deep enough that json.loads itself would raise RecursionError
    deep = json.loads(text)
    deep["subtrees"] = ["@"]
    path = tmp_path / "deep.json"
    path.write_text(json.dumps(deep).replace('"@"', '{"kind": "sequence", "children": [' * n + leaf + "]}" * n))
    for argv, code in ((["bt", "check"], ExitCode.BT), (["bt", "export", "--format", "btcpp"], ExitCode.BT),
                       (["execute"], ExitCode.EXECUTION)):  # fmt: skip
        assert main([*argv, str(path)]) == code
        err = capsys.readouterr().err
        assert f"nests {2 * n + 4} levels deep" in err and f"at most {MAX_JSON_DEPTH}" in err, err
    assert json_depth('{"a": "[[{{", "b": ["\\"]]"]}') == 2  # brackets inside strings, escaped quotes


def test_a_plan_file_too_large_is_refused_before_it_is_read(
    plan_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from bt.checks import check_plan
    from schemas.bt import MAX_PLAN_BYTES
    from specs import load_domain, load_scene

    assert plan_file.stat().st_size < MAX_PLAN_BYTES // 20  # a synthesized plan is far below the bound
    path = tmp_path / "huge.json"
    with path.open("wb") as f:  # a sparse file: large on paper, no time to write
        f.write(plan_file.read_bytes())
        f.truncate(MAX_PLAN_BYTES + 1)
    for argv, code in ((["bt", "check"], ExitCode.BT), (["bt", "export", "--format", "btcpp"], ExitCode.BT),
                       (["execute"], ExitCode.EXECUTION)):  # fmt: skip
        assert main([*argv, str(path)]) == code
        err = capsys.readouterr().err
        assert "is 8.4 MB; a plan file may be at most 8 MiB" in err, err
    check = check_plan(" " * (MAX_PLAN_BYTES + 1), load_domain(), load_scene())
    assert check.plan and "at most 8 MiB" in check.plan[0].message
