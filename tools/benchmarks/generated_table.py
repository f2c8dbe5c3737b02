#!/usr/bin/env python3
"""Full closed loops of the generated scenes: the README's "Scale: generated scenes" table.

    python3 tools/benchmarks/generated_table.py [--hmpc build/tools/hmpc]

For every scenarios/generated/*.yaml, runs `/usr/bin/time -v hmpc plan FILE --quiet --out F` once
(the file's own settings) and prints how the loop ended and in how many steps, its QP solves, the
medians over its steps of the set-up and the search (with the loop's one-off preparation,
totals.prepare_ms, apart), its longest step (step_ms), the process's wall time and peak memory,
the collisions, the least flown clearance and the limit violations, as a Markdown table.
"""

import argparse
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"))
    args = parser.parse_args()
    print("| scene | boxes | end, steps | QP solves | prepare ms (once) | "
          "median set-up / solve ms | worst step ms | wall | peak memory | "
          "sample / segment / path collisions | least flown clearance | limit violations |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        out = os.path.join(work, "result.json")
        for path in sorted(glob.glob(os.path.join("scenarios", "generated", "*.yaml")),
                           key=scene_order):
            done = subprocess.run(["/usr/bin/time", "-v", args.hmpc, "plan", path, "--quiet",
                                   "--out", out], capture_output=True, text=True, check=False)
            if done.returncode not in (0, 1):
                sys.exit(f"{path}: exit {done.returncode}: {done.stderr}")
            wall = re.search(r"Elapsed \(wall clock\) time.*: ([\d:.]+)", done.stderr).group(1)
            seconds = 0.0
            for part in wall.split(":"):  # h:mm:ss or m:ss.ss
                seconds = 60 * seconds + float(part)
            peak_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)",
                                    done.stderr).group(1))
            result = json.load(open(out))
            steps, totals, check = result["steps"], result["totals"], result["verification"]
            if not steps:
                sys.exit(f"{path}: the loop ran no step ({result['status']})")
            setup = statistics.median(s["setup_ms"] for s in steps)
            solve = statistics.median(s["solve_time_ms"] for s in steps)
            status = "reached" if result["status"] == "reached" else result["status"]
            print(f"| {result['scenario']} | {len(result['config']['obstacles'])} | "
                  f"{status}, {len(steps)} | {totals['qp_solves']} | {totals['prepare_ms']:.2f} | "
                  f"{setup:.2f} / {solve:.2f} | {max(s['step_ms'] for s in steps):.2f} | "
                  f"{seconds:.2f} s | {peak_kb / 1024:.0f} MB | {check['sample_collisions']} / "
                  f"{check['segment_collisions']} / {check['path_collisions']} | "
                  f"{check['min_path_clearance']:.2f} m | {check['limit_violations']} |")


def scene_order(path):
    """forest_10, forest_20, ... then city_3x3, city_5x5, ...: by kind, then by size."""
    name = os.path.splitext(os.path.basename(path))[0]
    kind, size = name.split("_")
    return (kind != "forest", int(size.split("x")[0]))


if __name__ == "__main__":
    main()
