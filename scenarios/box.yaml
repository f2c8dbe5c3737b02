name: box
description: >
  The seed's first obstacle shape: one box squarely between start and target on the straight
  line, in the avoid formulation with segment-safe constraints (no corner cutting). Tests the
  simplest disjunction: which face to pass, with a hover start and goal. Expect: reached,
  collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [10, 10, 20]}
goal: {position: [90, 90, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: block, min: [40, 40, -5], max: [60, 60, 40]}
mpc:
  formulation: avoid
  horizon: 8
  terminal: cost
  segment_safe: true
  clearance: 1.0
  max_steps: 40
planner:
  algorithm: rrtconnect
  time_limit: 1.0
  seed: 1
solver:
  warm_start: guide+shift
  node_limit: 100000
  time_limit: 10.0
  gap: 0.0
