# The accuracy-cost study (issue 7) as it is meant to run: merged OVER config/config.yaml
#   snakemake accuracy_cost --configfile config/accuracy.yaml
# so the reference is one scene of the default config (its scene_defaults and analysis
# window): H = 0.012 m (the lowest layer of the default grid), mu = 0.4, a 30-degree wedge at
# R_i = 0.016 m, f_o = 0.1 s-1 sheared 4 s (0.4 turns), averaged over 1-4 s (60 snapshots),
# but with dt = t_c,min / 20 (the default runs t_c,min / 11). Against the paper: about 1/40 of
# its particles (wedge 1/3, layer 1/3 of H = 0.037 m), 10x its rate at the same strain, dt
# 2.3x larger than its 5e-6 s (t_c,min / 45).
# Estimated cost on 2 cores (2 jobs of 1 thread at ~3e6 particle-steps/s each): reference
# ~10 min, the whole study ~60-70 min (dt40, fo0.05, wedge60, kn400 ~20 min each; the cheap
# ends ~5 min; analysis-only points seconds).
# The reference is pinned here (scene_defaults' geometry, shear and dt, and the analysis window of
# the default config as it was when the study was made), so the study does not move when
# config/config.yaml's default profile is changed to settings chosen FROM this study.
scene_defaults:
  geometry: {R_i: 0.016, R_s: 0.085, R_o: 0.110, wedge_angle_deg: 30.0}
  shear: {f_o: 0.1, duration: 4.0, snapshot_interval: 0.05, energy_interval: 0.01, checkpoint_interval: 1.0}
  preparation: {max_time: 0.6, dt_factor: 1.0, skin: 0.35}  # skin: at most 0.38 in the 30-degree wedge at R_i = 0.016 m
  numerics: {dt: 2.0e-5}
analysis:
  t_start: 1.0
  t_end: 4.0
  dr: 0.0025
  dz: 0.0028
accuracy_cost:
  reference:
    fill_height: 0.012
    mu: 0.4
    dt_fraction: 20
  knobs:
    dt_fraction: [10, 11, 40]          # t_c,min/10 is the stability limit; /11 is the default's
    f_o: [0.05, 0.2, 0.4]              # s-1; duration and window scale as 1/f_o (same strain)
    wedge_angle_deg: [15.0, 60.0]      # 15 degrees needs R_i ~ 0.031 m (raised automatically)
    k_n: [25.0, 400.0]                 # N m-1 (reference 100); dt ~ 1/sqrt(k_n)
    t_start: [0.25, 0.5]               # s; window length kept (60 snapshots)
    window_snapshots: [10, 20, 40]     # from t_start = 1 s
    bin_size: [0.0015, 0.004]          # m (reference dr = 2.5 mm, dz = 2.8 mm)
  # Combined points acc_combo<name> (several knobs at once, applied in the order of
  # ringshear_workflow/study_knobs.py ORDER; a shortened window also cuts the run at its end).
  # Chosen from the one-knob table (reports/accuracy/accuracy.md) to reach 1/10 of the
  # reference's cost with R_c within 2 mm and |tau|/p within 10 % (the issue's goal).
  combinations:
    wedge:  {dt_fraction: 11, f_o: 0.2, window_snapshots: 20, wedge_angle_deg: 15.0}
    short:  {dt_fraction: 11, f_o: 0.2, t_start: 0.5, window_snapshots: 20, wedge_angle_deg: 15.0}
    fast:   {dt_fraction: 11, f_o: 0.4, window_snapshots: 20, wedge_angle_deg: 15.0}
    slow:   {dt_fraction: 11, t_start: 0.25, window_snapshots: 16, wedge_angle_deg: 15.0}
    soft:   {dt_fraction: 11, t_start: 0.25, window_snapshots: 20, wedge_angle_deg: 15.0, k_n: 50.0}
  compare:
    gamma_dot_fraction: 0.5
    interior_margin: 0.006
    noise_sigmas: 2.0
    cheap_cost_ratio: 0.8
    tol_R_c: 0.002
    tol_W: 0.002
    tol_tau_over_p: 0.1
    tol_nu: 0.01
    tol_C: 0.2
