# The seed's Section V query (paper_box.yaml) flown within the R-50 model's limits.
name: paper_box_flyable
description: >
  Salmah et al. (ICA 2013), Section V, made flyable: the seed's start and target states, its box
  [40, 60]^3 and its input bounds of +-30 model units, but with the R-50's default state limits
  (speed, attitude and rates inside the hover linearization's validity, README "Flyable plans"),
  the avoid formulation with the flown path between samples kept outside the box, and a terminal
  cost over a receding horizon of 8 instead of the seed's horizon-4 terminal equality, which no
  flight within the limits can meet (the target is 130 m away). Expect: reached, collision-free,
  no limit exceeded along the flown path.
model: r50
sample_time: 1.0
start:
  state: [5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0]
goal:
  state: [80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0]
  tolerance: 1.0
input:
  lower: [-30, -30, -30, -30]
  upper: [30, 30, 30, 30]
workspace:
  min: [0, 0, 0]
  max: [100, 100, 100]
obstacles:
  - name: box
    min: [40, 40, 40]
    max: [60, 60, 60]
mpc:
  formulation: avoid
  horizon: 8
  terminal: cost
  clearance: 1.0
  max_steps: 80
planner:
  algorithm: rrtconnect
  time_limit: 1.0
  seed: 1
solver:
  warm_start: guide+shift
  node_limit: 100000
  time_limit: 10.0
  gap: 0.0
