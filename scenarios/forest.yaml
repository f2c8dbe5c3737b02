name: forest
description: >
  Ten tree trunks (6 m square, full height) at fixed scattered positions between start and target.
  Tests ten disjunctions per step with narrow, irregular gaps. Expect: reached, collision-free.
model: r50
sample_time: 1.0
input:   # model units; see README (suite conventions)
  lower: [-1, -1, -1, -1]
  upper: [1, 1, 1, 1]
start: {position: [5, 5, 15]}
goal: {position: [95, 95, 15], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 30]}
obstacles:
  - {name: t1, min: [20, 12, -5], max: [26, 18, 35]}
  - {name: t2, min: [30, 30, -5], max: [36, 36, 35]}
  - {name: t3, min: [14, 40, -5], max: [20, 46, 35]}
  - {name: t4, min: [45, 20, -5], max: [51, 26, 35]}
  - {name: t5, min: [50, 48, -5], max: [56, 54, 35]}
  - {name: t6, min: [38, 62, -5], max: [44, 68, 35]}
  - {name: t7, min: [66, 36, -5], max: [72, 42, 35]}
  - {name: t8, min: [64, 66, -5], max: [70, 72, 35]}
  - {name: t9, min: [80, 55, -5], max: [86, 61, 35]}
  - {name: t10, min: [78, 82, -5], max: [84, 88, 35]}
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
