name: l_shape
description: >
  The seed's second obstacle shape: an L of two boxes whose inner corner faces the start, so the
  straight line and the greedy face choice lead into a pocket. Tests that branch and bound leaves a
  locally attractive pocket for the optimal side. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [15, 15, 20]}
goal: {position: [85, 85, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: leg_x, min: [35, 55, -5], max: [75, 65, 40]}
  - {name: leg_y, min: [55, 30, -5], max: [65, 65, 40]}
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
