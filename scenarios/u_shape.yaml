name: u_shape
description: >
  The seed's third obstacle shape: a U of three boxes open toward the start, the target behind its
  base. The pull of the goal leads into the U; the vehicle must go around an arm or over it, as
  the guide does. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [10, 50, 20]}
goal: {position: [90, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: base, min: [60, 30, -5], max: [68, 70, 40]}
  - {name: arm_low, min: [35, 22, -5], max: [68, 30, 40]}
  - {name: arm_high, min: [35, 70, -5], max: [68, 78, 40]}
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
