name: two_boxes_gap
description: >
  Two boxes side by side with a 12 m gap on the straight line between start and target. Tests a
  choice between flying through the gap and around both boxes, with segment-safe constraints.
  Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [10, 50, 20]}
goal: {position: [90, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: south, min: [45, 15, -5], max: [55, 44, 45]}
  - {name: north, min: [45, 56, -5], max: [55, 85, 45]}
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
