# Forced transverse oscillation at Re 185, A/D = 0.2, f/f_0 = 1.0 (report section 11;
# Guilmineau & Queutey 2002, vivsim/data/reference.yaml 'forced'): the body's motion is
# prescribed, so no springs and no controller. f_0 = St_0 U / D with their St_0 = 0.195.
name: forced-re185
description: forced transverse oscillation, Re 185, A/D 0.2, f/f_0 1.0, default grid
flow:
  reynolds: 185
structure:
  motion:
    y: {amplitude: 0.2, frequency_ratio: 1.0}
    strouhal: 0.195
    ramp_periods: 3
time:
  end: 150.0
  sample_every: 0.05
output:
  fields_every: 0
  checkpoint_every: 20.0
