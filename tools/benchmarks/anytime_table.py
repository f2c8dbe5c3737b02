#!/usr/bin/env python3
"""The warm start's work and QP budgets over the suite: the README's anytime figures.

    python3 tools/benchmarks/anytime_table.py [--hmpc build/tools/hmpc] [--budgets 1,2,5,20]

Runs `hmpc compare FILE --strategies none,guide,guide+shift --budgets B` on every scenario of
scenarios/ but paper_box_deg (whose seed-as-written flight is outside the model's envelope) and
prints, from the unlimited loops: per scene and strategy, the median QP solves to the first
incumbent and to within 1% of the optimum over the steps that branch, and the median first
incumbent's excess over the step's optimum, as a Markdown table; per strategy, the steps that branch (more than one QP), how many
of them had their first incumbent from the warm start, the median over scenes of each scene's
median QP solves to the first incumbent and to within 1% of the optimum, and the scenes whose
median first incumbent is above the step's optimum; then, per QP budget, the scenes each strategy
reaches without a collision or a limit violation, with in parentheses those within 5% of the
unlimited loop's cost (a cheaper loop counts as within), as a Markdown table, and the scenes
outside.
"""

import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile

STRATEGIES = ["none", "guide", "guide+shift"]


def median(values):
    return statistics.median(values) if values else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"))
    parser.add_argument("--budgets", default="1,2,5,20")
    args = parser.parse_args()
    budgets = [int(b) for b in args.budgets.split(",")]
    scenes = sorted(os.path.basename(f)[:-5] for f in glob.glob("scenarios/*.yaml"))
    scenes = [s for s in scenes if s != "paper_box_deg"]
    results = {}
    with tempfile.TemporaryDirectory() as work:
        for scene in scenes:
            out = os.path.join(work, scene + ".json")
            run = subprocess.run([args.hmpc, "compare", os.path.join("scenarios", scene + ".yaml"),
                                  "--strategies", ",".join(STRATEGIES), "--budgets",
                                  args.budgets, "--out", out],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if not os.path.exists(out):
                sys.exit(f"{scene}: hmpc compare wrote nothing: {run.stderr}")
            with open(out) as f:
                results[scene] = json.load(f)

    print("Per scene, the unlimited loops' steps that branch: the median QP solves to the first")
    print("incumbent and to within 1% of the optimum, and how far the median first incumbent is")
    print("above the optimum (none / guide / guide+shift):")
    print()
    print("| scene | QPs to the first incumbent | QPs to within 1% | first incumbent above the optimum |")
    print("|---|---|---|---|")
    for scene in scenes:
        first, within, above = [], [], []
        for strategy in STRATEGIES:
            run = next(r for r in results[scene]["strategies"] if r["name"] == strategy)
            steps = [s for s in run["steps"] if s["qp_solves"] > 1]
            if not steps:  # every step is one QP
                first.append("-")
                within.append("-")
                above.append("-")
                continue
            first.append(f"{median([s['first_incumbent_qp_solves'] for s in steps]):g}")
            within.append(f"{median([s['qp_solves_to_gap_1pct'] for s in steps]):g}")
            excess = median([s["first_incumbent_objective"] / s["objective"] - 1 for s in steps
                             if s["objective"] > 0])
            above.append(f"{100 * excess:.0f}%")
        print(f"| {scene} | {' / '.join(first)} | {' / '.join(within)} | {' / '.join(above)} |")
    print()
    print(f"{len(scenes)} scenes; the unlimited loops:")
    for strategy in STRATEGIES:
        branching = from_warm = 0
        to_first, to_1pct, above = [], [], []
        for scene in scenes:
            run = next(r for r in results[scene]["strategies"] if r["name"] == strategy)
            steps = [s for s in run["steps"] if s["qp_solves"] > 1]
            branching += len(steps)
            from_warm += sum(1 for s in steps if s["incumbent_from_warm_start"])
            if not steps:
                continue
            to_first.append(median([s["first_incumbent_qp_solves"] for s in steps]))
            to_1pct.append(median([s["qp_solves_to_gap_1pct"] for s in steps]))
            excess = median([s["first_incumbent_objective"] / s["objective"] - 1 for s in steps
                             if s["objective"] > 0])
            if excess > 1e-9:
                above.append(f"{scene} {100 * excess:.1f}%")
        print(f"- {strategy}: {branching} steps branch, {from_warm} with the first incumbent "
              f"from the warm start; QP solves to the first incumbent, median of the scenes' "
              f"medians {median(to_first):g} (range {min(to_first):g}-{max(to_first):g}), to "
              f"within 1% {median(to_1pct):g} (range {min(to_1pct):g}-{max(to_1pct):g}); median "
              f"first incumbent above the optimum: {', '.join(above) or 'none'}")

    print()
    print("| QP budget per step | " + " | ".join(STRATEGIES) + " |")
    print("|---|" + "---|" * len(STRATEGIES))
    outside = []
    for budget in budgets:
        cells = []
        for strategy in STRATEGIES:
            reached = within = 0
            for scene in scenes:
                run = next(b for b in results[scene]["budgets"]
                           if b["qp_limit"] == budget and b["strategy"] == strategy)
                safe = run["collisions"] == 0 and run["limit_violations"] == 0
                if run["status"] == "reached" and safe:
                    reached += 1
                    if run["cost_vs_unlimited"] <= 1.05:
                        within += 1
                    else:
                        outside.append(f"{budget} {strategy} {scene}: "
                                       f"{run['cost_vs_unlimited']:.3f}")
                else:
                    outside.append(f"{budget} {strategy} {scene}: {run['status']}" +
                                   ("" if safe else " (unsafe)"))
            cells.append(f"{reached} ({within})")
        print(f"| {budget} | " + " | ".join(cells) + " |")
    print()
    print("Outside (budget, strategy, scene: cost against the unlimited loop, or the end):")
    for line in outside:
        print("- " + line)


if __name__ == "__main__":
    main()
