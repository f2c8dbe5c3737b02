name: wall_window
description: >
  A wall across the whole workspace built from four boxes around a 14 m square window, away from
  the straight line. Tests that the only opening is found and both segments through it stay
  outside all four boxes. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [10, 85, 10]}
goal: {position: [90, 80, 40], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: below, min: [48, -5, -5], max: [52, 105, 18]}
  - {name: above, min: [48, -5, 32], max: [52, 105, 55]}
  - {name: left, min: [48, -5, 18], max: [52, 43, 32]}
  - {name: right, min: [48, 57, 18], max: [52, 105, 32]}
mpc:
  formulation: avoid
  horizon: 8
  terminal: cost
  segment_safe: true
  clearance: 0.5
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
