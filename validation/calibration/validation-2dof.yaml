# The base of the packaged calibration paper-re150 (README, 'Calibrated wake oscillator'):
# scenarios/validation-sweep-base.yaml named as the report names its 2-DOF sweep, so that
# `vivsim calibrate --base benchmarks/calibration/validation-2dof.yaml --runs results/runs`
# reuses the report's own runs (a run is reused when its resolved scenario is the same).
name: validation-2dof
description: validation sweep base, m* = 2.56, Re 150
flow:
  reynolds: 150
structure:
  dof: [x, y]
  mass_ratio: 2.56
  reduced_velocity: 5.0
time:
  end: 200.0
  sample_every: 0.05
output:
  fields_every: 0
  checkpoint_every: 20.0
