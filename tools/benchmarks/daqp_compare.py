#!/usr/bin/env python3
"""`hmpc solve` against DAQP's branch and bound on the same exported MIQPs: the README's table.

    python3 tools/benchmarks/daqp_compare.py --daqp DAQP_MIQP --qps-to-json QPS_TO_JSON
                                             [--hmpc build/tools/hmpc] [--repeats 5]

DAQP is not part of hmpc: DAQP_MIQP is the side-by-side harness (daqp_miqp.c, built against a
DAQP checkout outside this repository) and QPS_TO_JSON its converter from `hmpc export` files.
The instances are exported here: step 0 of every scenario of the suite on its defaults, box.yaml
at horizon 6 with points only, segment-safe and path-safe constraints (each with the progress and
the goal reference), the seed's paper_box, and steps 2 and 4 of the scenes whose steps branch.
For each, `hmpc solve --json --repeat K` and the harness (K repeats) give status, objective, nodes
and median time; the table marks where the two optima differ by more than 1e-6 relative, and the
summary counts the instances DAQP proves optimal and how many of them hmpc proves in no more
nodes and no more time.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

BRANCHING = ["u_shape", "slalom", "city_grid", "trap_dead_end", "trap_overhang", "behind_u_wall"]
BOX_VARIANTS = [
    ("points", ["--segment-safe", "false", "--path-safe", "false"]),
    ("segments", ["--segment-safe", "true", "--path-safe", "false"]),
    ("path", []),
]


def instances(root):
    scenarios = os.path.join(root, "scenarios")
    names = sorted(f[:-5] for f in os.listdir(scenarios) if f.endswith(".yaml"))
    for name in names:
        yield name + " step 0", os.path.join(scenarios, name + ".yaml"), []
    box = os.path.join(scenarios, "box.yaml")
    for reference in ["progress", "goal"]:
        for label, flags in BOX_VARIANTS:
            yield (f"box N=6 {label}, {reference}", box,
                   ["--horizon", "6", "--reference", reference] + flags)
    for name in BRANCHING:
        for step in [2, 4]:
            yield f"{name} step {step}", os.path.join(scenarios, name + ".yaml"), [
                "--step", str(step)]


def run_json(command):
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if not lines:
        raise RuntimeError(f"{' '.join(command)}: no JSON line; {done.stderr.strip()}")
    return json.loads(lines[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"))
    parser.add_argument("--daqp", required=True, help="the daqp_miqp harness")
    parser.add_argument("--qps-to-json", required=True, help="the harness's qps_to_json.py")
    parser.add_argument("--python", default="/usr/bin/python3", help="with numpy, for the converter")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=30.0)
    args = parser.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    print("| instance | binaries | hmpc: status, nodes, ms | DAQP: status, nodes, ms | optima |")
    print("|---|---|---|---|---|")
    proven = no_more_nodes = no_more_time = both = 0
    with tempfile.TemporaryDirectory() as work:
        qps = os.path.join(work, "p.qps")
        dense = os.path.join(work, "p.json")
        for label, scenario, flags in instances(root):
            export = subprocess.run([args.hmpc, "export", scenario, "--out", qps] + flags,
                                    capture_output=True, text=True, check=False)
            if export.returncode != 0:
                print(f"| {label} | export failed: {export.stderr.strip()} | | | |")
                continue
            subprocess.run([args.python, args.qps_to_json, qps, dense], check=True,
                           capture_output=True)
            ours = run_json([args.hmpc, "solve", qps, "--json", "--repeat", str(args.repeats),
                             "--time-limit", str(args.time_limit)])
            theirs = run_json([args.daqp, dense, "--repeats", str(args.repeats),
                               "--time-limit", str(args.time_limit)])
            with open(dense) as f:
                binaries = len(json.load(f)["binaries"])
            ours_ms = ours["time_ms"]
            theirs_ms = theirs["time_us"] / 1e3
            agree = "-"
            if ours["objective"] is not None and theirs["objective"] is not None:
                scale = max(1.0, abs(ours["objective"]))
                agree = "equal" if abs(ours["objective"] - theirs["objective"]) <= 1e-6 * scale \
                    else f"differ ({theirs['objective']:.6g} vs {ours['objective']:.6g})"
                both += 1
            elif ours["objective"] is not None:
                agree = "DAQP has none"
            if theirs["status"] == "optimal":
                proven += 1
                no_more_nodes += ours["status"] == "optimal" and ours["nodes"] <= theirs["nodes"]
                no_more_time += ours["status"] == "optimal" and ours_ms <= theirs_ms
            print(f"| {label} | {binaries} | {ours['status']}, {ours['nodes']}, {ours_ms:.2f} | "
                  f"{theirs['status']}, {theirs['nodes']}, {theirs_ms:.2f} | {agree} |")
    print()
    print(f"DAQP proves {proven} instances optimal; hmpc proves {no_more_nodes} of them in no more "
          f"nodes and {no_more_time} in no more time (median of {args.repeats} solves each).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
