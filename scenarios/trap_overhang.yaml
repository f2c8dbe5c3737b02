name: trap_overhang
description: >
  A trap scene: the target lies under a wide overhang (a slab 40 m by 60 m, 2 m thick), with the
  start straight above it. Toward the goal every stage cost pulls down onto the slab; the way is
  out past its edge, down and back in under it. Expect: reached on the defaults, collision-free,
  within the limits.
model: r50
sample_time: 1.0
input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}
start: {position: [65, 50, 45]}
goal: {position: [65, 50, 10], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: slab, min: [40, 20, 30], max: [90, 80, 32]}
mpc: {horizon: 8, clearance: 1.0, max_steps: 80}
