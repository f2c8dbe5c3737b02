name: city_grid
description: >
  A 3x3 grid of 16 m buildings 30 m tall with 14 m streets, flown diagonally from one corner to the
  other at 20 m. Tests many boxes at once (nine disjunctions per step) where many face choices
  are equivalent. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [5, 5, 20]}
goal: {position: [95, 95, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: b11, min: [15, 15, -5], max: [31, 31, 30]}
  - {name: b12, min: [15, 45, -5], max: [31, 61, 30]}
  - {name: b13, min: [15, 75, -5], max: [31, 91, 30]}
  - {name: b21, min: [45, 15, -5], max: [61, 31, 30]}
  - {name: b22, min: [45, 45, -5], max: [61, 61, 30]}
  - {name: b23, min: [45, 75, -5], max: [61, 91, 30]}
  - {name: b31, min: [75, 15, -5], max: [91, 31, 30]}
  - {name: b32, min: [75, 45, -5], max: [91, 61, 30]}
  - {name: b33, min: [75, 75, -5], max: [91, 91, 30]}
mpc:
  formulation: avoid
  horizon: 6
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
