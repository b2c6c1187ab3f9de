# The paper's FSI validation sweep ('Validation of the FSI model'): Re 150, m* = 2.56,
# no damping, 2-DOF; `vivsim sweep --ur 3:9 --base scenarios/validation-sweep-base.yaml`
# overrides structure.reduced_velocity.
name: validation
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
