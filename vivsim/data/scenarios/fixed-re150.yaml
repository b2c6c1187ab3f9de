# Fixed cylinder at Re = 150 (SPEC report section 1): mean Cd, Cl amplitude, St.
name: fixed-re150
description: fixed cylinder, Re 150, default grid
flow:
  reynolds: 150
structure:
  dof: []
time:
  end: 200.0
  sample_every: 0.05
output:
  fields_every: 1.0
  checkpoint_every: 20.0
