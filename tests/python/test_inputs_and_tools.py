"""Bad input raises what the CLI reports; compare, export_step, solve_file and model give the
CLI's answers."""

import json
import os
import shutil

import numpy as np
import pytest

import hmpc
from conftest import SOURCE_DIR, cli_json, run_cli, scenario_path, without_times

BOX = {
    "name": "one_box",
    "model": "r50",
    "sample_time": 1.0,
    "input": {"lower": [-1, -1, -1, -1], "upper": [1, 1, 1, 1]},
    "start": {"position": [10, 10, 20]},
    "goal": {"position": [90, 90, 20]},
    "workspace": {"min": [0, 0, 0], "max": [100, 100, 50]},
    "obstacles": [{"min": [40, 40, -5], "max": [60, 60, 40]}],
    "mpc": {"horizon": 6, "max_steps": 30},
}


def test_a_bad_file_raises_the_message_of_the_cli(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = open(scenario_path("u_shape")).read().replace("horizon: 8", "horizon: -3")
    assert "horizon: -3" in text
    bad.write_text(text)
    with pytest.raises(hmpc.ScenarioError) as raised:
        hmpc.load_scenario(bad)
    error = raised.value
    assert isinstance(error, ValueError)
    assert error.file == str(bad)
    assert error.key == "mpc.horizon"
    assert error.line == text.splitlines().index("  horizon: -3") + 1
    assert "-3" in error.rule
    check = run_cli("check", str(bad), check=False)
    assert check.returncode == 2
    assert str(error) in check.stderr


def test_a_missing_file_names_the_file(tmp_path):
    with pytest.raises(hmpc.ScenarioError) as raised:
        hmpc.plan(tmp_path / "nowhere.yaml")
    assert raised.value.file == str(tmp_path / "nowhere.yaml")
    assert raised.value.line == 0


def test_a_dict_is_validated_like_a_file():
    scenario = hmpc.Scenario.from_dict(BOX)
    assert scenario.name == "one_box"
    assert scenario.config()["mpc"]["horizon"] == 6
    result = hmpc.plan(scenario)
    assert result.reached
    assert result.verification["path_collisions"] == 0

    wrong = json.loads(json.dumps(BOX))
    wrong["obstacles"][0]["max"] = [30, 60, 40]  # max below min on x
    with pytest.raises(hmpc.ScenarioError) as raised:
        hmpc.Scenario.from_dict(wrong, name="my_scene")
    assert raised.value.file == "my_scene"
    assert raised.value.key.startswith("obstacles[0]")

    typo = dict(BOX, horizn=6)
    with pytest.raises(hmpc.ScenarioError, match="unknown key") as raised:
        hmpc.Scenario.from_dict(typo)
    assert raised.value.key == "horizn"
    with pytest.raises(hmpc.ScenarioError):
        hmpc.Scenario.from_dict(dict(BOX, sample_time=float("nan")))
    with pytest.raises(TypeError):
        hmpc.Scenario.from_dict([BOX])


def test_bad_overrides_raise_the_option_and_the_rule(u_shape):
    with pytest.raises(hmpc.ScenarioError) as raised:
        hmpc.plan(u_shape, horizon=0)
    assert raised.value.key == "--horizon"
    assert raised.value.file == ""
    with pytest.raises(hmpc.ScenarioError, match="not an overridable key"):
        hmpc.plan(u_shape, horizon_steps=8)
    with pytest.raises(hmpc.ScenarioError) as raised:
        hmpc.plan(u_shape, warm_start="lukewarm")
    assert raised.value.key == "--warm-start"
    with pytest.raises(TypeError):
        hmpc.plan(u_shape, horizon=[8])
    with pytest.raises(TypeError):
        hmpc.plan(42)
    assert "warm_start" in hmpc.overridable()
    assert "planner_time_limit" in hmpc.overridable()


def test_compare_gives_the_comparison_file_of_the_cli(tmp_path):
    path = scenario_path("two_boxes_gap")
    expected = cli_json(tmp_path, "compare", path, "--strategies", "none,guide+shift",
                        "--budgets", "2")
    comparison = hmpc.compare(path, strategies=["none", "guide+shift"], budgets=[2])
    assert without_times(comparison) == without_times(expected)
    assert comparison["objectives_agree"]
    assert [s["name"] for s in comparison["strategies"]] == ["none", "guide+shift"]
    assert [b["qp_limit"] for b in comparison["budgets"]] == [2, 2]
    with pytest.raises(ValueError, match="unknown strategy"):
        hmpc.compare(path, strategies=["tepid"])
    with pytest.raises(ValueError, match="budget"):
        hmpc.compare(path, strategies=["none"], budgets=[0])
    with pytest.raises(ValueError, match="at least one"):
        hmpc.compare(path, strategies=[])
    with pytest.raises(TypeError, match="warm_start"):
        hmpc.compare(path, strategies=["none"], warm_start="guide")


def test_export_step_and_solve_file_give_the_cli_files_and_lines(tmp_path, u_shape):
    ours = tmp_path / "ours.qps"
    cli = tmp_path / "cli.qps"
    info = hmpc.export_step(u_shape, 2, ours)
    run_cli("export", u_shape, "--step", "2", "--out", str(cli))
    assert ours.read_bytes() == cli.read_bytes()
    assert info["step"] == 2 and info["binaries"] > 0
    assert info["variables"] > info["binaries"] and info["rows"] > 0

    solved = hmpc.solve_file(ours)
    line = json.loads(run_cli("solve", str(ours), "--json").stdout)
    assert without_times(solved) == without_times(line)
    assert set(solved) == set(line)
    assert solved["status"] == "optimal"
    # The step's optimum is the one the closed loop proved at step 2.
    planned = hmpc.plan(u_shape).steps[2]["objective"]
    assert solved["objective"] == pytest.approx(planned, rel=1e-6, abs=1e-6)

    limited = hmpc.solve_file(ours, node_limit=1)
    assert limited["nodes"] <= 1 and limited["status"] != "optimal"


def test_export_and_solve_reject_bad_arguments(tmp_path, u_shape):
    with pytest.raises(OSError):
        hmpc.export_step(u_shape, 0, tmp_path / "no_such_dir" / "p.qps")
    with pytest.raises(ValueError, match="must be >= 0"):
        hmpc.export_step(u_shape, -1, tmp_path / "p.qps")
    assert not (tmp_path / "p.qps").exists()
    garbage = tmp_path / "garbage.qps"
    garbage.write_text("NAME x\nROWS\n N obj\nCOLUMNS\n    x obj one\n")
    with pytest.raises(ValueError):
        hmpc.solve_file(garbage)
    with pytest.raises(ValueError):
        hmpc.solve_file(tmp_path / "absent.qps")
    with pytest.raises(ValueError, match="node_limit"):
        hmpc.solve_file(garbage, node_limit=0)


def test_model_gives_the_matrices_of_the_cli():
    Ad, Bd, C = hmpc.model("r50", ts=0.5)
    assert Ad.shape == (14, 14) and Bd.shape == (14, 4) and C.shape == (3, 14)
    assert Ad.dtype == Bd.dtype == C.dtype == np.float64
    cli = json.loads(run_cli("model", "--ts", "0.5", "--json").stdout)
    np.testing.assert_array_equal(Ad, cli["Ad"])
    np.testing.assert_array_equal(Bd, cli["Bd"])
    np.testing.assert_array_equal(C, cli["C"])
    with pytest.raises(ValueError):
        hmpc.model("no_such_model")
    with pytest.raises(ValueError):
        hmpc.model("r50", ts=-1.0)


def test_a_model_file_is_read_too(tmp_path):
    source = tmp_path / "r50.json"
    shutil.copy(os.path.join(SOURCE_DIR, "mpc", "models", "r50.json"), source)
    Ad, _, _ = hmpc.model(source, ts=1.0)
    np.testing.assert_array_equal(Ad, hmpc.model("r50", ts=1.0)[0])
