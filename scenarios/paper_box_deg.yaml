# paper_box.yaml with the input limits read as degrees (DESIGN.md, seed note 1).
name: paper_box_deg
description: >
  Salmah et al. (ICA 2013), Section V, as paper_box.yaml but with the inputs limited to +-30
  degrees (+-0.5236 rad in the model's units). Expected: infeasible at the first MPC step. With a
  terminal equality at horizon 4 the R-50 needs max|u| >= 1.358 to reach the target state exactly
  (DESIGN.md, seed note 1), so the planner must report the query as infeasible, clearly, and must
  not crash or hang.
model: r50
sample_time: 1.0
start:
  state: [5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0]
goal:
  state: [80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0]
  tolerance: 1.0
input:
  lower_deg: [-30, -30, -30, -30]
  upper_deg: [30, 30, 30, 30]
workspace:
  min: [-200, -200, -200]
  max: [300, 300, 300]
# The seed limits the inputs only: its plan pitches and rolls through hundreds of degrees, far
# outside the hover linearization (README, "Flyable plans"); paper_box_flyable.yaml is the same
# query within the model's limits.
limits: none
obstacles:
  - name: box
    min: [40, 40, 40]
    max: [60, 60, 60]
mpc:
  formulation: paper
  horizon: 4
  terminal: equality
  weights: {state: 1, input: 1, delta: 1, aux: 1, terminal: 1}
  segment_safe: false   # the seed constrains the samples only (DESIGN.md, seed note 3)
  clearance: 0.0
  max_steps: 50
planner:
  algorithm: rrtconnect
  time_limit: 1.0
  seed: 1
solver:
  warm_start: guide
  node_limit: 100000
  time_limit: 10.0
  gap: 0.0
