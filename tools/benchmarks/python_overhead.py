#!/usr/bin/env python3
"""The Python package's overhead: hmpc.plan(FILE) against the same query in C++.

    PYTHONPATH=build/python python3 tools/benchmarks/python_overhead.py scenarios/paper_box.yaml

Alternates ROUNDS times between `hmpc bench plan FILE` (load, plan, verify and the result JSON,
timed inside the C++ process) and hmpc.plan(FILE) with every NumPy array of the result made, timed
here, K plans each, after WARMUP untimed ones on each side (first-touch page faults, caches);
prints the medians over all timed plans and the overhead. The machine is shared: the rounds
spread the noise over both sides.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import hmpc


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", help="scenario YAML file")
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"),
                        help="the hmpc executable (default: %(default)s)")
    parser.add_argument("--repeats", type=int, default=11, help="plans per round (default 11)")
    parser.add_argument("--rounds", type=int, default=5, help="rounds (default 5)")
    parser.add_argument("--warmup", type=int, default=2,
                        help="untimed plans per round and side (default 2)")
    args = parser.parse_args()

    cpp_ms, python_ms = [], []
    for _ in range(args.rounds):
        done = subprocess.run([args.hmpc, "bench", "plan", args.file, "--repeats",
                               str(args.warmup + args.repeats), "--json"], capture_output=True,
                              text=True, check=True)
        cpp_ms += json.loads(done.stdout)["times_ms"][args.warmup:]
        for _ in range(args.warmup):
            hmpc.plan(args.file)
        for _ in range(args.repeats):
            start = time.perf_counter()
            result = hmpc.plan(args.file)
            result.trajectory, result.states, result.inputs, result.predicted_positions
            python_ms.append(1e3 * (time.perf_counter() - start))
    cpp, python = statistics.median(cpp_ms), statistics.median(python_ms)
    print(f"{args.file}: {result.status}; median over {len(cpp_ms)} plans each: "
          f"C++ {cpp:.2f} ms, Python {python:.2f} ms; overhead {100 * (python / cpp - 1):+.1f}%")


if __name__ == "__main__":
    sys.exit(main())
