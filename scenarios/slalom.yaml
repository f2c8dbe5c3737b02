name: slalom
description: >
  Four posts alternating across the corridor from start to target. Tests a long chain of
  alternating face choices over the horizon, where the shifted previous solution is a good warm
  start. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [5, 50, 20]}
goal: {position: [95, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 40]}
obstacles:
  - {name: post1, min: [20, 35, -5], max: [26, 70, 45]}
  - {name: post2, min: [40, 30, -5], max: [46, 65, 45]}
  - {name: post3, min: [60, 35, -5], max: [66, 70, 45]}
  - {name: post4, min: [80, 30, -5], max: [86, 65, 45]}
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
