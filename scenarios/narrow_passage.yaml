name: narrow_passage
description: >
  Two long walls leave a single 8 m wide passage offset from the straight line; everything else
  is blocked. Tests a narrow feasible set, where the sampled guide and the MPC must agree on the
  only way through. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [10, 50, 20]}
goal: {position: [90, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 40]}
obstacles:
  - {name: wall_south, min: [45, -5, -5], max: [55, 66, 45]}
  - {name: wall_north, min: [45, 74, -5], max: [55, 105, 45]}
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
