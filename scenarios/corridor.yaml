name: corridor
description: >
  A corridor between a floor slab and a ceiling slab, with a block on the floor halfway along.
  The vehicle starts low and must pass the block between it and the ceiling. Tests vertical
  manoeuvring between boxes above and below. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [5, 50, 14]}
goal: {position: [95, 50, 14], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: floor, min: [20, -5, -5], max: [80, 105, 10]}
  - {name: ceiling, min: [20, -5, 30], max: [80, 105, 55]}
  - {name: block, min: [45, -5, 10], max: [55, 105, 20]}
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
