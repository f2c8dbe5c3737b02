#!/usr/bin/env python3
"""The suite's README tables: the price of the limits, path points, and cold against warm.

    python3 tools/benchmarks/suite_tables.py limits [--hmpc build/tools/hmpc]
    python3 tools/benchmarks/suite_tables.py points [--hmpc build/tools/hmpc]
    python3 tools/benchmarks/suite_tables.py compare [--hmpc build/tools/hmpc]

`limits` plans every scenario of scenarios/ but paper_box and paper_box_deg (which keep the seed's
formulation) on its defaults and with `--limits none --path-safe false`, and prints per scene and
run: the steps, the closed-loop cost (totals.closed_loop_cost), the median step time (set-up +
search, `setup_ms` + `solve_time_ms`, over the steps) and the largest pitch, roll and speed flown
(verification.max_flown).

`points` plans the same scenes at `--path-points` 5, 6, 8 and 10 and prints per q, against q = 6,
the scenes reached safely (exit 0) and the medians over the scenes of the ratios of step 0's
optimum, of the closed-loop cost and of the median step time, and the median over the scenes of
each one's median set-up.

`compare` runs `hmpc compare FILE --strategies none,guide,shift,guide+shift,optimal` on every
scenario but paper_box_deg and prints per scene: the steps (of the cold loop), each strategy's QP
solves over the loop and none's, guide's and optimal's in the first step, the caps (none against
optimal in the first step; over the loop, none against optimal's first step plus one QP for each
later step), the median step time of none and guide+shift, and whether the optima agree.

Each run once: the counts are exact, the times one run's medians over its steps.
"""

import argparse
import os
import statistics
import tempfile

from hmpc_runs import median_step_ms, run

# The README's order: the seed, the shapes, the multi-obstacle scenes, the traps.
SUITE = ["paper_box", "paper_box_flyable", "box", "l_shape", "u_shape", "two_boxes_gap",
         "wall_window", "slalom", "city_grid", "forest", "corridor", "narrow_passage",
         "behind_u_wall", "trap_cup", "trap_far_window", "trap_dead_end", "trap_overhang"]
STRATEGIES = ["none", "guide", "shift", "guide+shift", "optimal"]


def limits(hmpc, work):
    print("| scenario | without limits: steps | cost | step ms | max pitch / roll / speed | "
          "with limits: steps | cost | step ms | max pitch / roll / speed |")
    print("|---|---|---|---|---|---|---|---|---|")
    out = os.path.join(work, "plan.json")
    for scene in SUITE[1:]:
        cells = []
        for extra in (["--limits", "none", "--path-safe", "false"], []):
            _, result = run(hmpc, "plan", scene, extra, out)
            flown = result["verification"]["max_flown"]
            pitch, roll = flown["attitude_deg"]
            cells.append(f"{len(result['steps'])} | {result['totals']['closed_loop_cost']:,.0f} | "
                         f"{median_step_ms(result['steps']):.2f} | {pitch:.0f}° / {roll:.0f}° / "
                         f"{flown['speed']:.1f} m/s")
        print(f"| {scene} | {cells[0]} | {cells[1]} |")


def points(hmpc, work):
    print("| q | reached, safe | step-0 J vs q = 6 | closed-loop cost vs q = 6 | "
          "step time vs q = 6 | median set-up ms |")
    print("|---|---|---|---|---|---|")
    out = os.path.join(work, "plan.json")
    scenes = SUITE[1:]
    runs = {}
    for q in (5, 6, 8, 10):
        for scene in scenes:
            status, result = run(hmpc, "plan", scene, ["--path-points", str(q)], out)
            runs[q, scene] = (status == 0, result)
    for q in (5, 6, 8, 10):
        ratios = {"J": [], "cost": [], "time": []}
        setups = []
        for scene in scenes:
            result, base = runs[q, scene][1], runs[6, scene][1]
            ratios["J"].append(result["steps"][0]["objective"] / base["steps"][0]["objective"])
            ratios["cost"].append(result["totals"]["closed_loop_cost"] /
                                  base["totals"]["closed_loop_cost"])
            ratios["time"].append(median_step_ms(result["steps"]) / median_step_ms(base["steps"]))
            setups.append(statistics.median(s["setup_ms"] for s in result["steps"]))
        safe = sum(runs[q, scene][0] for scene in scenes)
        change = {k: statistics.median(v) - 1.0 for k, v in ratios.items()}
        print(f"| {q} | {safe} / {len(scenes)} | {100 * change['J']:+.1f}% | "
              f"{100 * change['cost']:+.2f}% | {1 + change['time']:.2f}× | "
              f"{statistics.median(setups):.2f} |")


def compare(hmpc, work):
    print("| scenario | steps | QP solves: none / guide / shift / guide+shift / optimal | "
          "first step: none / guide / optimal | cap: first / loop | "
          "median step ms, none / guide+shift | optima agree |")
    print("|---|---|---|---|---|---|---|")
    out = os.path.join(work, "compare.json")
    for scene in SUITE:
        _, result = run(hmpc, "compare", scene, ["--strategies", ",".join(STRATEGIES)], out)
        by_name = {s["name"]: s for s in result["strategies"]}
        loops = [by_name[name]["totals"]["qp_solves"] for name in STRATEGIES]
        first = {name: by_name[name]["steps"][0]["qp_solves"] for name in STRATEGIES}
        steps = len(by_name["none"]["steps"])
        optimal_loop = first["optimal"] + len(by_name["optimal"]["steps"]) - 1
        print(f"| {scene} | {steps} | {' / '.join(str(n) for n in loops)} | "
              f"{first['none']} / {first['guide']} / {first['optimal']} | "
              f"{first['none'] / first['optimal']:.1f} / {loops[0] / optimal_loop:.1f} | "
              f"{median_step_ms(by_name['none']['steps']):.2f} / "
              f"{median_step_ms(by_name['guide+shift']['steps']):.2f} | "
              f"{'yes' if result['objectives_agree'] else 'no'} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", choices=["limits", "points", "compare"])
    parser.add_argument("--hmpc", default=os.path.join("build", "tools", "hmpc"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        {"limits": limits, "points": points, "compare": compare}[args.table](args.hmpc, work)


if __name__ == "__main__":
    main()
