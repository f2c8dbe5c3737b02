name: behind_u_wall
description: >
  The target sits inside a U-shaped wall whose opening faces away from the start: the vehicle must
  fly around the whole U and enter from behind. Tests deadlock avoidance: the goal reference
  alone pulls into the wall; the default progress reference follows the guide around it.
  Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [10, 50, 20]}
goal: {position: [60, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 40]}
obstacles:
  - {name: back, min: [40, 25, -5], max: [46, 75, 45]}
  - {name: side_south, min: [40, 25, -5], max: [80, 31, 45]}
  - {name: side_north, min: [40, 69, -5], max: [80, 75, 45]}
mpc:
  formulation: avoid
  horizon: 8
  terminal: cost
  segment_safe: true
  clearance: 1.0
  max_steps: 60
planner:
  algorithm: rrtconnect
  time_limit: 1.0
  seed: 1
solver:
  warm_start: guide+shift
  node_limit: 100000
  time_limit: 10.0
  gap: 0.0
