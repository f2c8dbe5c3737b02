"""Shared set-up of the hmpc Python tests: where the sources and the `hmpc` tool are.

ctest sets HMPC_SOURCE_DIR and HMPC_EXECUTABLE, and PYTHONPATH to the build tree's python/.
"""

import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("HMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXECUTABLE = os.environ.get("HMPC_EXECUTABLE", os.path.join(SOURCE_DIR, "build", "tools", "hmpc"))

# Keys whose values are wall-clock times: the only fields two runs of one query may differ in.
TIME_KEYS = {"created", "time_ms", "guide_time_ms", "solve_time_ms", "setup_ms", "prepare_ms",
             "step_ms", "first_incumbent_ms", "trace"}


def scenario_path(name):
    return os.path.join(SOURCE_DIR, "scenarios", name + ".yaml")


def without_times(value):
    """`value` with every wall-clock field removed, at any depth."""
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items() if k not in TIME_KEYS}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def run_cli(*args, check=True):
    """Runs `hmpc ARGS...`; returns the completed process (text output)."""
    done = subprocess.run([EXECUTABLE, *args], capture_output=True, text=True, check=False)
    if check and done.returncode != 0:
        raise AssertionError(f"hmpc {' '.join(args)} exited {done.returncode}: {done.stderr}")
    return done


def cli_json(tmp_path, *args):
    """Runs an `hmpc` command with `--out FILE` and returns the parsed FILE."""
    out = tmp_path / "out.json"
    run_cli(*args, "--out", str(out))
    return json.loads(out.read_text())


@pytest.fixture
def u_shape():
    return scenario_path("u_shape")
