# Published values that vivsim is compared with: the paper's and the literature's.
# Used by `vivsim report` and by the tests; every entry names its source.
paper:
  citation: >-
    S. Ilbeigi, A. Bagherzadeh, A. Sharifi, Applied neural network-based active control for
    vortex-induced vibrations suppression in a two-degree-of-freedom cylinder,
    Physics of Fluids 37, 017150 (2025), doi:10.1063/5.0251228
  fixed_re150: {cd_mean: 1.15, cl_max: 0.23}
  ur5: {x_amplitude: 0.032, y_max: 0.615, f_ratio: 0.919}
  time_step: 0.2
  cells: 43000
  # table 'Controller Parameters' and the plant of its section 'Problem statement'
  gains: {Gamma: 1.5, lambda: 12.0, k_C: 1.5, lambda_D: 0.01, k_SE: 0.01, k_D: 6.0}
  plant: {mass: 1.571, stiffness: 2.48}
  suppression:   # table 'Comparison of Suppression Results' (y_max in m, suppression %)
    free: {y_max: 0.625, y_max_uncertain: 0.769}
    nn-simple: {y_max: 3.10e-3, suppression: 99.5, y_max_uncertain: 1.10e-2, suppression_uncertain: 98.6}
    nn-composite: {y_max: 6.30e-4, suppression: 99.9, y_max_uncertain: 6.30e-3, suppression_uncertain: 99.2}
  cost:          # table 'Comparison of Simulation Cost' (with uncertainty)
    nn-composite: {sse: 0.2406, mse: 0.0005, rmse: 0.0219, mae: 0.0060}
    smc: {sse: 0.5345, mse: 0.0011, rmse: 0.0327, mae: 0.0221}
    difference_percent: {sse: 54.9, mse: 54.5, rmse: 33.0, mae: 72.9}
  # Section 'Evaluation of the FSI Model': free vibration 'reaching a steady level after
  # approximately 80 seconds'.
  free_saturation_time: 80.0
  # Section 'Evaluation of the Controller' (no uncertainty): composite learning 'achieves smooth
  # convergence to zero within 2 seconds', simple learning converges 'after approximately 10 s'.
  convergence_time: {nn-composite: 2.0, nn-simple: 10.0}
  # Same section, figure 'SMC compare': the NN controller gives 'nearly 80% more suppression'.
  smc_comparison: {more_suppression_percent: 80}
verma2022:
  citation: >-
    Verma et al. (2022), three-dimensional / 2-DOF VIV at Re 150, as quoted in the paper's
    table 'Amplitude and Frequency Response for Ur=5'
  ur5: {x_amplitude: 0.027, y_max: 0.608, f_ratio: 0.944}
fixed:
  # Qu, Norberg, Davidson, Peng & Wang (2013), J. Fluids Struct. 39, 347-370 (large domain);
  # St also from Williamson's parallel-shedding fit St = -3.3265/Re + 0.1816 + 1.6e-4 Re.
  citation: >-
    L. Qu, C. Norberg, L. Davidson, S.-H. Peng, F. Wang, Quantitative numerical analysis of flow
    past a circular cylinder at Reynolds number between 50 and 200, J. Fluids Struct. 39 (2013)
    347-370; C.H.K. Williamson, Annu. Rev. Fluid Mech. 28 (1996) 477-539
  re100: {cd_mean: [1.31, 1.35], cl_amplitude: [0.32, 0.34], strouhal: [0.164, 0.165]}
  re150: {cd_mean: [1.30, 1.33], cl_amplitude: [0.50, 0.53], strouhal: [0.1837, 0.1841]}
  re200: {cd_mean: [1.32, 1.36], cl_amplitude: [0.66, 0.70], strouhal: [0.196, 0.197]}
openfoam:
  # shared/reference/openfoam/README.md: pimpleFoam v1912, 43,800 cells, dt 0.008, this machine kind
  re150: {cd_mean: 1.336, cl_amplitude: 0.532, strouhal: 0.1843, wall_s_per_sim_s: 11.6}
  # same README: about 2.1 microseconds per cell and time step on one core; 43,800 cells
  cost: {us_per_cell_step: 2.1, cells: 43800}
  # validation/openfoam/oneDofRe150 (the reference mesh, a `line` constraint: y only),
  # m* = 2.56, Ur 5, zeta 0, t = 10..150; validation/openfoam/one_dof.py (max |y| after the
  # saturation test of vivsim.analysis; f_y/f_n the FFT peak). Measured 2026-12-14.
  one_dof_re150: {ur: 5.0, mass_ratio: 2.56, y_max: 0.5629, f_ratio: 0.9697}
sweep:
  one_dof_m2:
    label: "1-DOF, m/(rho D^2) = 2, Re 150 (Ahn & Kallinderis 2006; Borazjani et al. 2008)"
    citation: >-
      H.T. Ahn, Y. Kallinderis, J. Comput. Phys. 219 (2006) 671-696; I. Borazjani, L. Ge,
      F. Sotiropoulos, J. Comput. Phys. 227 (2008) 7587-7620
    # the two papers' maximum amplitudes (Ahn & Kallinderis; Borazjani et al.): 0.5616,
    # 0.5234, 0.451, 0.371; 0.5286, 0.4894, 0.435, 0.381 at Ur 4-7, as tabulated in the
    # cuIBM validation scripts (Niemeyer group, validate_viv.py, labelled 'maximum
    # amplitude'), checked 2026-12-17; secondhand, the papers were not readable here. Their
    # mass-ratio, Ur and amplitude definitions could not be read either (results/validation/ONE_DOF.md)
    ur: [4.0, 5.0, 6.0, 7.0]
    y_max_low: [0.5286, 0.4894, 0.435, 0.371]
    y_max_high: [0.5616, 0.5234, 0.451, 0.381]
strouhal_fit:
  # Williamson's fit of parallel (not oblique) laminar shedding from a fixed cylinder,
  # St = a / Re + b + c Re, measured for 49 < Re < 178 (outside: an extrapolation).
  # vivsim.body.motion uses it for f_s = St U / D when structure.motion.strouhal is not given.
  citation: >-
    C.H.K. Williamson, Vortex dynamics in the cylinder wake, Annu. Rev. Fluid Mech. 28 (1996)
    477-539
  coefficients: [-3.3265, 0.1816, 1.6e-4]
  reynolds_range: [49.0, 178.0]
fixed_low_re:
  # Mean drag of the fixed cylinder (2D, laminar periodic shedding) at Re 60 and 80, where
  # the `fixed` entry (Qu et al. 2013 at Re 100/150/200) has none. The band spans two
  # published 2D values (checked 2026-12-17, both secondhand: neither paper was readable
  # here): low end, Qu et al. (2013) Table 3, domain H = 160 D (1.377 at Re 60, 1.336 at
  # Re 80), as transcribed and checked against the paper's text in a public digitisation
  # script (flexcompute sa-ai, digitize_dragcrisis_lit.py); high end, Henderson's (1995)
  # Table I fits C_D = C_Dp + C_Df, C_Dp = 1.4114 - 0.2668 Re^0.1648 exp(-3.375e-3 Re),
  # C_Df = 2.5818 Re^-0.4369, evaluated here (1.415 at Re 60, 1.373 at Re 80; another
  # note quotes 'C_D ~ 1.416 at Re = 60' for Henderson). The old +-3 % band read off the
  # drag curves from memory (Henderson; Posdziech & Grundmann 2007) is replaced.
  citation: >-
    L. Qu, C. Norberg, L. Davidson, S.-H. Peng, F. Wang, Quantitative numerical analysis
    of flow past a circular cylinder at Reynolds number between 50 and 200, J. Fluids
    Struct. 39 (2013) 347-370; R.D. Henderson, Details of the drag curve near the onset
    of vortex shedding, Phys. Fluids 7 (1995) 2102-2104
  source: "Qu et al. (2013); Henderson (1995) fit"
  approximate: false
  re60: {cd_mean: [1.377, 1.415]}
  re80: {cd_mean: [1.336, 1.373]}
rotation:
  # A fixed circular cylinder rotating at constant alpha = Omega R / U in uniform 2D laminar
  # flow at Re = 100: the Karman street weakens with alpha and stops at a critical alpha_L.
  # APPROXIMATE, SECONDHAND: the band is as the literature is cited (vivsim issue 30,
  # and the secondary literature on rotating cylinders), not read first-hand here: Kang,
  # Choi & Lee (1999), Phys. Fluids 11, 3312-3321, place alpha_L at Re 100 near 1.9;
  # Stojkovic, Breuer & Durst (2002), Phys. Fluids 14, 3160-3178, confirm the end of the
  # first shedding mode below 2. The point values of mean C_L, C_D and St are compared
  # with vivsim's own OpenFOAM runs instead (validation/openfoam, report section 16).
  kang1999:
    citation: >-
      S. Kang, H. Choi, S. Lee, Laminar flow past a rotating circular cylinder, Phys.
      Fluids 11 (1999) 3312-3321; D. Stojkovic, M. Breuer, F. Durst, Effect of high
      rotation rates on the laminar flow around a circular cylinder, Phys. Fluids 14
      (2002) 3160-3178
    reynolds: 100
    # shedding persists below the band's low end and has stopped at its high end
    shedding_stops: [1.8, 2.0]
    approximate: true
forced:
  # Forced transverse oscillation y(t) = A sin(2 pi f t) of a circular cylinder in uniform
  # 2D laminar flow (no in-line motion), fully developed (after transients).
  guilmineau2002:
    citation: >-
      E. Guilmineau, P. Queutey, A numerical simulation of vortex shedding from an
      oscillating circular cylinder, J. Fluids Struct. 16 (2002) 773-794 (who compare with
      the simulations of X.Y. Lu, C. Dalton, J. Fluids Struct. 10 (1996) 527-549, and the
      experiments of Gu, Chyu & Rockwell 1994)
    reynolds: 185
    amplitude: 0.2            # A / D
    # f_0: the fixed cylinder's shedding frequency, f_0 D / U = St_0; St_0 = 0.195 is
    # taken for it (Williamson's fit, extrapolated to Re 185, gives 0.193)
    strouhal_fixed: 0.195
    definitions: >-
      cd_mean: time-mean drag coefficient F_x / (rho U^2 D / 2); cl_rms: root mean square
      of the lift coefficient about its mean; frequency_ratio: f / f_0
    # APPROXIMATE, AND UNCERTAIN: these bands bracket the values of the paper's table and
    # figures (mean C_D and C_L rms against f / f_0) as recalled, not re-read for this
    # entry, and the spread between it and Lu & Dalton (1996). What is certain is the
    # trend: the mean drag rises with f / f_0 from below the fixed cylinder's (~1.33) at
    # 0.8 to ~1.4-1.5 near 1.1, and C_L rms grows several-fold across the range, with the
    # switch of the vortex-shedding timing (the 'phase jump') near f / f_0 = 1.1. The bands
    # are wide on purpose; a value inside one is consistent, not precise.
    # Checked 2026-12-17: the paper's table could not be read here, and no copy of it was
    # found; the bands stay approximate. Two points were found secondhand, in a public
    # benchmark file that names Guilmineau & Queutey (and Wang et al., Entropy 25 (2023)
    # 432) without saying which of the two they are from: f/f_0 0.8: mean C_D 1.195, C_L rms
    # 0.080; 1.1: mean C_D 1.420, C_L rms 0.897. They lie inside the bands below
    # (`secondhand`, kept for comparison, not used as bands). f_0 = 0.195 is confirmed by
    # a Basilisk test case of the same flow.
    secondhand:
      - {frequency_ratio: 0.8, cd_mean: 1.195, cl_rms: 0.080}
      - {frequency_ratio: 1.1, cd_mean: 1.420, cl_rms: 0.897}
    cases:
      - {frequency_ratio: 0.8, cd_mean: [1.10, 1.35], cl_rms: [0.05, 0.40]}
      - {frequency_ratio: 1.0, cd_mean: [1.25, 1.55], cl_rms: [0.20, 0.65]}
      - {frequency_ratio: 1.1, cd_mean: [1.30, 1.60], cl_rms: [0.35, 1.00]}
      - {frequency_ratio: 1.2, cd_mean: [1.25, 1.60], cl_rms: [0.50, 1.20]}
navier_stokes:
  # vivsim's own Navier-Stokes results that other parts of vivsim are checked against (not
  # literature): results/REPORT.md section 2, table 4 'Amplitude and frequency response for
  # Ur = 5', row 'vivsim paper cylinder, m* = 2.0' (run paper-free: Re 150, m 1.571, K 2.48,
  # 2-DOF, default grid 256 x 176; section generated 2026-12-17 10:29, solver revision
  # d7073e696151b127). The packaged calibration paper-re150 is checked against it at m* 2.0
  # (its `validity`; tests/fluid/test_calibration_auto.py).
  paper_free: {y_max: 0.6172, x_amplitude: 0.03622, f_ratio: 0.9219}
physics_checks:
  # Where `vivsim validate` and `vivsim run` warn that a scenario leaves what vivsim was
  # validated on (vivsim.scenario.physics); warnings never change a result.
  reynolds:
    # Below the onset of vortex shedding the fixed cylinder's wake is steady: the Hopf
    # bifurcation at Re_c ~ 47 (Provansal, Mathis & Boyer 1987; Jackson 1987: 46.2).
    shedding_onset: 47.0
    # Above ~190 the wake becomes three-dimensional (mode A; Williamson 1996, Barkley &
    # Henderson 1996: 188.5), which a 2-D solver or model cannot represent.
    three_dimensional: 190.0
    citation: >-
      M. Provansal, C. Mathis, L. Boyer, Benard-von Karman instability: transient and forced
      regimes, J. Fluid Mech. 182 (1987) 1-22; C.P. Jackson, J. Fluid Mech. 182 (1987)
      23-45; C.H.K. Williamson, Vortex dynamics in the cylinder wake, Annu. Rev. Fluid Mech.
      28 (1996) 477-539; D. Barkley, R.D. Henderson, J. Fluid Mech. 322 (1996) 215-241
  grid:
    # The coarsest grid of vivsim's grid-convergence study of the fixed cylinder at Re 150
    # (results/REPORT.md section 1, table 2: 168 x 116, r_outer 40, against 256 x 176 and
    # 384 x 264: mean C_D, C_L amplitude and St within 0.2 % of the finer grids). Coarser
    # grids were not studied. Another r_outer: n_r scaled by ln(2 r_outer) / ln(80), which
    # keeps the log-polar cells' shape (as the report's outer-radius study does). Above
    # Re 150 both counts scale with sqrt(Re / 150): the wall's boundary layer thins as
    # Re^-1/2 (laminar); below it the study's counts are kept (no coarser grid was studied).
    reynolds: 150.0
    n_theta: 168
    n_r: 116
    r_outer: 40.0
  # A learning loop (sliding surface, estimator, network weights; vivsim.control.learning_loop)
  # whose slowest-decaying oscillatory mode has a damping ratio below this rings after every
  # disturbance (a common rule of thumb for 'poorly damped' closed loops).
  min_damping_ratio: 0.1
  # The suppression of y_max (%) that every case of the paper's reproduction and of the
  # robustness benchmark reaches with composite learning (the robustness issue's target):
  # below it, the sliding-mode family's predicted disturbance rejection
  # (vivsim.control.rejection) says the controller cannot do what it was shown to do.
  min_suppression: 98.0
  # The fixed cylinder's lift amplitude that an actuator limit (controller.max_force) is
  # compared with: the low ends of the C_L amplitude bands of the `fixed` entry above (Qu et
  # al. 2013) at Re 100, 150 and 200, linear in Re between them and held above 200; from 0
  # at the onset of shedding to Re 100 linear, an estimate: near the onset the amplitude
  # grows as sqrt(Re - Re_c), so the line lies below it and a warning is certain.
  lift_amplitude_from: fixed
