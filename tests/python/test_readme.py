"""The README's Python: its one-line query and its plotting example run as written."""

import os
import re
import subprocess
import sys

import pytest

import hmpc

from conftest import SOURCE_DIR

README = open(os.path.join(SOURCE_DIR, "README.md")).read()
EXAMPLE = os.path.join(SOURCE_DIR, "tools", "python", "examples", "plot_plan.py")


def test_the_one_line_query_prints_reached():
    line = re.search(r'PYTHONPATH=build/python python3 -c "(.*)"\n', README)
    assert line, "the README's one-line query is gone"
    done = subprocess.run([sys.executable, "-c", line.group(1)], cwd=SOURCE_DIR,
                          capture_output=True, text=True, check=True)
    assert done.stdout == "reached\n"


def test_the_readme_shows_the_example_file():
    assert "```python\n" + open(EXAMPLE).read() + "```\n" in README


def test_the_example_draws_the_plan(tmp_path):
    pytest.importorskip("matplotlib", reason="the example needs python3-matplotlib")
    out = tmp_path / "u_shape.png"
    done = subprocess.run([sys.executable, EXAMPLE, str(out)], cwd=SOURCE_DIR,
                          capture_output=True, text=True, check=True)
    assert re.fullmatch(r"reached \d+ steps, 0 flown-path collisions\n", done.stdout)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_readme_shows_the_cpp_example_that_cmake_export_builds():
    example = open(os.path.join(SOURCE_DIR, "tests", "cmake_export", "main.cc")).read()
    assert "```cpp\n" + example + "```\n" in README


def test_the_format_file_names_every_option_and_every_result_field():
    text = open(os.path.join(SOURCE_DIR, "scenarios", "FORMAT.md")).read()
    for option in hmpc.overridable():
        assert "`--" + option.replace("_", "-") + "`" in text, option
    result = hmpc.plan(os.path.join(SOURCE_DIR, "scenarios", "u_shape.yaml")).json
    fields = set(result) | set(result["steps"][0]) | set(result["guide"])
    fields |= set(result["verification"]) | set(result["totals"])
    fields |= set(result["verification"]["max_flown"])
    missing = sorted(f for f in fields if "`" + f + "`" not in text)
    assert not missing, f"scenarios/FORMAT.md does not name {missing}"


def test_the_format_files_example_scenarios_are_valid(tmp_path):
    from conftest import run_cli

    text = open(os.path.join(SOURCE_DIR, "scenarios", "FORMAT.md")).read()
    examples = re.findall(r"```yaml\n(.*?)```\n", text, flags=re.S)
    assert len(examples) >= 2
    for i, example in enumerate(examples):
        path = tmp_path / f"example_{i}.yaml"
        path.write_text(example)
        check = run_cli("check", str(path), check=False)
        assert check.returncode == 0, f"FORMAT.md's example {i}: {check.stderr}"
