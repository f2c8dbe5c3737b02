name: trap_dead_end
description: >
  A trap scene: a corridor 8 m wide along the straight line from the start, closed at its far
  end, with the target beyond the closing wall. Expect: reached on the defaults round the
  corridor, collision-free, within the limits.
model: r50
sample_time: 1.0
input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}
start: {position: [10, 50, 20]}
goal: {position: [88, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 40]}
obstacles:
  - {name: wall_a, min: [25, 44, -5], max: [75, 46, 45]}
  - {name: wall_b, min: [25, 54, -5], max: [75, 56, 45]}
  - {name: end, min: [75, 44, -5], max: [77, 56, 45]}
mpc: {horizon: 8, clearance: 1.0, max_steps: 80}
