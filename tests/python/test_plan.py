"""hmpc.plan(): the same answers as `hmpc plan`, and the NumPy views of them."""

import numpy as np
import pytest

import hmpc
from conftest import cli_json, run_cli, scenario_path, without_times


@pytest.mark.parametrize("name", ["paper_box", "u_shape", "two_boxes_gap"])
def test_plan_gives_the_result_file_of_the_cli(tmp_path, name):
    path = scenario_path(name)
    expected = cli_json(tmp_path, "plan", path, "--quiet")
    result = hmpc.plan(path)
    # Field for field, number for number (the same code, seeded OMPL); only timings differ.
    assert without_times(result.json) == without_times(expected)
    assert result.status == expected["status"] == "reached"
    assert result.reached


def test_overrides_are_the_command_line_options(tmp_path, u_shape):
    expected = cli_json(tmp_path, "plan", u_shape, "--quiet", "--horizon", "6", "--warm-start",
                        "none", "--limits", "model")
    result = hmpc.plan(u_shape, horizon=6, warm_start="none", limits="model")
    assert without_times(result.json) == without_times(expected)
    assert result.config["mpc"]["horizon"] == 6
    assert result.config["overrides"] == {"--horizon": "6", "--warm-start": "none", "--limits": "model"}


def test_arrays_have_the_shapes_and_values_of_the_result(u_shape):
    result = hmpc.plan(u_shape)
    steps = len(result.steps)
    nx = len(result.config["state_names"])
    nu = len(result.config["input_names"])
    assert steps > 0

    assert result.trajectory.shape == (steps + 1, 4)
    assert result.states.shape == (steps + 1, nx)
    assert result.inputs.shape == (steps, nu)
    assert result.guide_waypoints.shape == (len(result.guide["waypoints"]), 3)
    for array in (result.trajectory, result.states, result.inputs, result.guide_waypoints):
        assert array.dtype == np.float64
        assert not array.flags.writeable  # views of the result, not scratch space
    assert len(result.predicted_positions) == steps
    for step, predicted in zip(result.steps, result.predicted_positions):
        assert predicted.dtype == np.float64
        assert predicted.shape == (len(step["predicted_positions"]), 3)
        assert predicted.shape[0] >= 2

    # The arrays say what the JSON says, and agree with each other through the model.
    np.testing.assert_array_equal(result.inputs, [s["input"] for s in result.steps])
    np.testing.assert_array_equal(result.states[:-1], [s["state"] for s in result.steps])
    _, _, C = hmpc.model("r50", ts=result.config["sample_time"])
    np.testing.assert_allclose(result.states @ C.T, result.trajectory[:, 1:], atol=1e-9)
    np.testing.assert_allclose(np.diff(result.trajectory[:, 0]), result.config["sample_time"])
    # Each step's plan starts where the vehicle is.
    for k, predicted in enumerate(result.predicted_positions):
        np.testing.assert_allclose(predicted[0], result.trajectory[k, 1:], atol=1e-9)
    # Cached: the same object every time.
    assert result.trajectory is result.trajectory


def test_result_fields_are_the_json_keys(u_shape):
    result = hmpc.plan(u_shape)
    for key in result.json:
        assert hasattr(result, key)
    assert set(result.json) <= set(dir(result))
    with pytest.raises(AttributeError, match="no field 'statuss'"):
        result.statuss  # noqa: B018 (the attribute access is the test)
    assert repr(result).startswith("hmpc.Result('u_shape', status='reached'")


def test_scenario_objects_plan_like_paths(u_shape):
    scenario = hmpc.load_scenario(u_shape)
    assert scenario.name == "u_shape"
    assert scenario.file == u_shape
    assert scenario.config()["mpc"]["horizon"] == 8
    shorter = scenario.with_overrides(horizon=6)
    assert shorter.config()["mpc"]["horizon"] == 6
    assert scenario.config()["mpc"]["horizon"] == 8  # the original is unchanged
    assert without_times(hmpc.plan(shorter).json) == without_times(
        hmpc.plan(u_shape, horizon=6).json)


def test_on_step_sees_every_step_in_order(u_shape):
    seen = []
    result = hmpc.plan(u_shape, on_step=seen.append)
    assert [s["k"] for s in seen] == [s["k"] for s in result.steps]
    assert [s["objective"] for s in seen] == [s["objective"] for s in result.steps]
    assert seen[0]["state"] == result.steps[0]["state"]


def test_the_main_job_of_the_readme():
    # README: python3 -c "import hmpc; print(hmpc.plan('scenarios/paper_box.yaml').status)"
    assert hmpc.plan(scenario_path("paper_box")).status == "reached"
    assert run_cli("plan", scenario_path("paper_box"), "--quiet").returncode == 0
