# Plans u_shape and draws it from above: the boxes, the guide, each step's predicted plan and the
# flown trajectory. Run from the repository's root:
#   PYTHONPATH=build/python python3 tools/python/examples/plot_plan.py u_shape.png
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt

import hmpc

result = hmpc.plan("scenarios/u_shape.yaml")
print(result.status, len(result.steps), "steps,",
      result.verification["path_collisions"], "flown-path collisions")

fig, ax = plt.subplots(figsize=(6, 6))
for box in result.config["obstacles"]:
    (x0, y0, _), (x1, y1, _) = box["min"], box["max"]
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="0.75"))
for k, plan in enumerate(result.predicted_positions):  # one (N+1, 3) array per step
    ax.plot(plan[:, 0], plan[:, 1], color="tab:orange", lw=0.8, alpha=0.6,
            label="predicted plans" if k == 0 else None)
guide = result.guide_waypoints
ax.plot(guide[:, 0], guide[:, 1], "g--", label="guide (OMPL)")
flown = result.trajectory  # [t, x, y, z] per executed state
ax.plot(flown[:, 1], flown[:, 2], "b.-", label="executed (hybrid MPC)")
ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]",
       title=f"u_shape: {result.status} in {len(result.steps)} steps")
ax.legend(loc="upper left")
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "u_shape.png", dpi=80)
