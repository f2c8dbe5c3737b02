"""What the benchmark scripts share: one hmpc command on a suite scene, and its step times."""

import json
import os
import statistics
import subprocess
import sys


def run(hmpc, command, scene, extra, out):
    """Runs `hmpc COMMAND scenarios/SCENE.yaml EXTRA --out OUT` (plan with --quiet; compare's
    tables go to the captured output) and returns its exit status (0 or 1) and the JSON it
    wrote; any other status (bad input, a crash) ends the script with its message."""
    quiet = ["--quiet"] if command == "plan" else []
    done = subprocess.run([hmpc, command, os.path.join("scenarios", scene + ".yaml"), *quiet,
                           *extra, "--out", out], capture_output=True, text=True, check=False)
    if done.returncode not in (0, 1):
        sys.exit(f"{scene}: hmpc {command} exit {done.returncode}: {done.stderr}")
    with open(out) as f:
        return done.returncode, json.load(f)


def step_ms(step):
    """A step's time: its set-up and its search (`setup_ms` + `solve_time_ms`)."""
    return step["setup_ms"] + step["solve_time_ms"]


def median_step_ms(steps):
    """The median over the steps of step_ms()."""
    return statistics.median(step_ms(s) for s in steps)
