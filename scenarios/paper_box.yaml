# The seed's Section V query (Salmah et al., ICA 2013), as measured in DESIGN.md, seed notes.
name: paper_box
description: >
  Salmah et al. (ICA 2013), Section V: the Yamaha R-50 from the start state to the target state
  printed there, past one box [40, 60]^3, with the seed's formulation (PWA trap -> MLD), horizon 4,
  terminal equality and all weights 1. Inputs are limited to +-30 in the model's own units, the
  literal numbers of the seed (DESIGN.md, seed note 1: read as degrees the horizon-4 problem is
  infeasible, see paper_box_deg.yaml). The workspace [-200, 300]^3 is wide because the optimal
  horizon-4 plan swings far outside [0, 100]^3 (DESIGN.md, seed note 2).
model: r50
sample_time: 1.0
start:
  state: [5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0]
goal:
  state: [80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0]
  tolerance: 1.0
input:
  lower: [-30, -30, -30, -30]
  upper: [30, 30, 30, 30]
workspace:
  min: [-200, -200, -200]
  max: [300, 300, 300]
# The seed limits the inputs only: its plan pitches and rolls through hundreds of degrees, far
# outside the hover linearization (README, "Flyable plans"); paper_box_flyable.yaml is the same
# query within the model's limits.
limits: none
obstacles:
  - name: box
    min: [40, 40, 40]
    max: [60, 60, 60]
mpc:
  formulation: paper
  horizon: 4
  terminal: equality
  weights: {state: 1, input: 1, delta: 1, aux: 1, terminal: 1}
  segment_safe: false   # the seed constrains the samples only (DESIGN.md, seed note 3)
  clearance: 0.0
  max_steps: 50
planner:
  algorithm: rrtconnect
  time_limit: 1.0
  seed: 1
solver:
  warm_start: guide
  node_limit: 100000
  time_limit: 10.0
  gap: 0.0
