# `make run`: the paper's cylinder (Re 150, m = 1.571 kg, K = 2.48 N/m, Ur = 5, 2-DOF, no
# damping) on the Navier-Stokes solver, on a coarse grid (128 x 88 cells, r_outer 20 D,
# about a quarter of the default's cells) and shorter times than the paper's 200 s, so
# that it finishes in a few minutes on 2 cores: free vibration grows and saturates, then
# composite-learning NN control switches on at t = 90 s and the paper's uncertainty at
# t = 95 s, and the vibration is suppressed. For the paper's own numbers run
# scenarios/paper-nn-composite-uncertain.yaml (default grid, 200 s).
name: ns-demo
description: Navier-Stokes, coarse grid, paper cylinder, NN composite learning with uncertainty
flow:
  reynolds: 150
fluid:
  model: navier-stokes
  grid: {n_theta: 128, n_r: 88, r_outer: 20}
structure:
  dof: [x, y]
  mass: 1.571
  stiffness: 2.48
controller:
  kind: nn-composite
  start: 90.0
uncertainty:
  start: 95.0
time:
  end: 160.0
  sample_every: 0.05
output:
  fields_every: 5.0
  checkpoint_every: 40.0
