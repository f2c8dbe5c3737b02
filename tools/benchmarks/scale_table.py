#!/usr/bin/env python3
"""MPC steps at scale: the README's scale tables.

    python3 tools/benchmarks/scale_table.py [--hmpc build/tools/hmpc] [--repeats 3]
    python3 tools/benchmarks/scale_table.py --time-limits 0.5,0.1,0.05

For forest_10/40/80 and city_3x3/8x8 (scenarios/generated/) at horizons 6, 10 and 20, runs
`hmpc plan FILE --max-steps 1 --horizon N` REPEATS times under /usr/bin/time and prints step 0's
status, nodes and QP solves (the same every run), the medians of the loop's one-off preparation
(totals.prepare_ms: the part of the problem that no x0 moves, built once before the first step),
of the step's set-up and of its branch and bound, the set-up's share of the step (set-up plus
branch and bound), and the process's peak memory (the largest of the runs), as a Markdown
table. With --time-limits, runs six steps of forest_40, forest_80 and city_8x8 at horizon 20
under each solver.time_limit and prints the longest step (its step_ms: guide samples,
set-up, hint and search) against the limit.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

SCENES = ["forest_10", "forest_40", "forest_80", "city_3x3", "city_8x8"]
HORIZONS = [6, 10, 20]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--time-limits", default="", help="comma-separated seconds")
    args = parser.parse_args()
    if args.time_limits:
        return time_limits(args.hmpc, [float(t) for t in args.time_limits.split(",")])
    print("| scene | N | status | nodes | QP solves | prepare ms (once) | set-up ms | B&B ms | "
          "set-up share | peak memory |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        out = os.path.join(work, "result.json")
        for scene in SCENES:
            for horizon in HORIZONS:
                prepare, setup, search, peaks = [], [], [], []
                for _ in range(args.repeats):
                    done = subprocess.run(
                        ["/usr/bin/time", "-f", "%M", args.hmpc, "plan",
                         os.path.join("scenarios", "generated", scene + ".yaml"), "--quiet",
                         "--max-steps", "1", "--horizon", str(horizon), "--out", out],
                        capture_output=True, text=True, check=False)
                    if done.returncode not in (0, 1):
                        sys.exit(f"{scene} N={horizon}: exit {done.returncode}: {done.stderr}")
                    peaks.append(int(done.stderr.strip().splitlines()[-1]))
                    result = json.load(open(out))
                    step = result["steps"][0]
                    prepare.append(result["totals"]["prepare_ms"])
                    setup.append(step["setup_ms"])
                    search.append(step["solve_time_ms"])
                s, b = statistics.median(setup), statistics.median(search)
                print(f"| {scene} | {horizon} | {step['status']} | {step['nodes']} | "
                      f"{step['qp_solves']} | {statistics.median(prepare):.2f} | {s:.2f} | "
                      f"{b:.2f} | {100 * s / (s + b):.0f}% | "
                      f"{max(peaks) / 1024:.0f} MB |")


def time_limits(hmpc, limits):
    print("| scene | N | time limit | steps | statuses | longest step (step_ms) | "
          "over the limit |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        out = os.path.join(work, "result.json")
        for scene in ["forest_40", "forest_80", "city_8x8"]:
            for limit in limits:
                subprocess.run([hmpc, "plan", os.path.join("scenarios", "generated", scene + ".yaml"),
                                "--quiet", "--max-steps", "6", "--horizon", "20", "--time-limit",
                                str(limit), "--out", out], capture_output=True, check=False)
                steps = json.load(open(out))["steps"]
                longest = max(s["step_ms"] for s in steps)
                statuses = ", ".join(sorted({s["status"] for s in steps}))
                print(f"| {scene} | 20 | {1e3 * limit:.0f} ms | {len(steps)} | {statuses} | "
                      f"{longest:.1f} ms | {max(0.0, longest - 1e3 * limit):.1f} ms |")


if __name__ == "__main__":
    main()
