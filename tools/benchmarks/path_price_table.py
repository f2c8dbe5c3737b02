#!/usr/bin/env python3
"""The price of the flown path's safety over the suite: the README's path-safe table.

    python3 tools/benchmarks/path_price_table.py [--hmpc build/tools/hmpc] [--repeats 3]

Plans every avoid scenario of scenarios/ (paper_box and paper_box_deg keep the seed's
formulation) twice, `hmpc plan FILE` (path-safe, the default) and `hmpc plan FILE --path-safe
false` (chord-only), REPEATS times each (the plans are the same every time; the times are the
medians over the runs), and prints per scene: step 0's optimum, the loop's QP solves, the median
step time (set-up + search, `setup_ms` + `solve_time_ms`) with their ratio, the path-safe plan's
largest chord deviation (`max_chord_deviation`) and the chord-only plan's flown-path collisions
and samples over a limit, as a Markdown table; then the ranges of the first step's and the
loop's cost increase, the loops' step counts, the step-time ratio (with its median) and the
ranges of the scenes' median set-up and search times.
"""

import argparse
import glob
import os
import statistics
import tempfile

from hmpc_runs import run, step_ms

SKIPPED = {"paper_box", "paper_box_deg"}


def median_over_runs(runs, per_step):
    """The median over the runs of each run's median per step of per_step(step)."""
    return statistics.median(statistics.median(per_step(s) for s in r["steps"]) for r in runs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"))
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    scenes = sorted(os.path.basename(f)[:-5] for f in glob.glob("scenarios/*.yaml"))
    scenes = [s for s in scenes if s not in SKIPPED]
    print("| scenario | step-0 J: chord-only / path-safe | QP solves: chord / path | median step "
          "ms: chord / path (ratio) | chord deviation covered | chord-only: path collisions, "
          "samples over a limit |")
    print("|---|---|---|---|---|---|")
    first_rise, loop_rise, extra_steps, ratios = [], [], [], []
    setup = {"chord": [], "path": []}
    search = {"chord": [], "path": []}
    with tempfile.TemporaryDirectory() as work:
        for scene in scenes:
            runs = {"chord": [], "path": []}
            for r in range(args.repeats):
                runs["path"].append(run(args.hmpc, "plan", scene, [],
                                        os.path.join(work, f"{scene}_path{r}.json"))[1])
                runs["chord"].append(run(args.hmpc, "plan", scene, ["--path-safe", "false"],
                                         os.path.join(work, f"{scene}_chord{r}.json"))[1])
            path, chord = runs["path"][0], runs["chord"][0]
            j_chord, j_path = chord["steps"][0]["objective"], path["steps"][0]["objective"]
            ms_chord, ms_path = (median_over_runs(runs[n], step_ms) for n in ("chord", "path"))
            first_rise.append(j_path / j_chord - 1)
            loop_rise.append(path["totals"]["closed_loop_cost"] /
                             chord["totals"]["closed_loop_cost"] - 1)
            extra_steps.append(len(path["steps"]) - len(chord["steps"]))
            ratios.append(ms_path / ms_chord)
            for name in ("chord", "path"):
                setup[name].append(median_over_runs(runs[name], lambda s: s["setup_ms"]))
                search[name].append(median_over_runs(runs[name], lambda s: s["solve_time_ms"]))
            check = chord["verification"]
            print(f"| {scene} | {j_chord:.0f} / {j_path:.0f} ({100 * first_rise[-1]:+.0f}%) | "
                  f"{chord['totals']['qp_solves']} / {path['totals']['qp_solves']} | "
                  f"{ms_chord:.2f} / {ms_path:.2f} ({ratios[-1]:.1f}) | "
                  f"{path['verification']['max_chord_deviation']:.2f} m | "
                  f"{check['path_collisions']}, {check['limit_violations']} |")
    print()
    print(f"step-0 J +{100 * min(first_rise):.0f}% to +{100 * max(first_rise):.0f}%; closed-loop "
          f"cost {100 * min(loop_rise):+.1f}% to {100 * max(loop_rise):+.1f}%; steps "
          f"{min(extra_steps):+d} to {max(extra_steps):+d}; step time {min(ratios):.1f}-"
          f"{max(ratios):.1f} times (median {statistics.median(ratios):.1f}); median set-up "
          f"{min(setup['path']):.2f}-{max(setup['path']):.2f} against "
          f"{min(setup['chord']):.2f}-{max(setup['chord']):.2f} ms, search "
          f"{min(search['path']):.2f}-{max(search['path']):.2f} against "
          f"{min(search['chord']):.2f}-{max(search['chord']):.2f} ms")


if __name__ == "__main__":
    main()
