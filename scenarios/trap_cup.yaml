name: trap_cup
description: >
  A trap scene: a cup of three walls open toward the start, with the target behind its bottom.
  Toward the goal every stage cost pulls into the cup; the way round is 20 m to either side.
  Expect: reached on the defaults, collision-free, within the limits.
model: r50
sample_time: 1.0
input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}
start: {position: [10, 50, 20]}
goal: {position: [75, 50, 20], tolerance: 1.0}
workspace: {min: [0, 0, 0], max: [100, 100, 40]}
obstacles:
  - {name: bottom, min: [60, 30, -5], max: [62, 70, 45]}
  - {name: left, min: [40, 30, -5], max: [62, 32, 45]}
  - {name: right, min: [40, 68, -5], max: [62, 70, 45]}
mpc: {horizon: 8, clearance: 1.0, max_steps: 60}
