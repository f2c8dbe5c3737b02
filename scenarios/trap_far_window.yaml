name: trap_far_window
description: >
  A trap scene: a wall across the whole workspace with its one window far off the straight line
  from start to target (60 m to the side). Expect: reached on the defaults through the window,
  collision-free, within the limits.
model: r50
sample_time: 1.0
input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}
start: {position: [10, 20, 20]}
goal: {position: [90, 20, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 40]}
obstacles:
  - {name: wall_south, min: [48, -5, -5], max: [52, 78, 45]}
  - {name: wall_north, min: [48, 90, -5], max: [52, 105, 45]}
  - {name: sill, min: [48, 78, -5], max: [52, 90, 14]}
  - {name: lintel, min: [48, 78, 26], max: [52, 90, 45]}
mpc: {horizon: 8, clearance: 1.0, max_steps: 80}
